"""Does an internal state remember where it is? The swap test.

Each held-out walk runs with its inputs up to step `start`; then every walk's LSTM state is
swapped with the next walk's, and both the swapped and the own state run `steps` masked steps
(no feature, the walk's own motions). A linear probe of place, fitted on the unswapped states,
reads both. Under path integration the swapped state keeps meaning the other walk's place moved
by this walk's motions, so the offset between the two read-outs survives (ratio near 1). A state
that forgets is pulled to the same place as the own state whatever it started from (near 0).
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from cogmap.measures.probe import fit_probe, flat


@torch.no_grad()
def state_memory(lstm: nn.Module, features: torch.Tensor, motions: torch.Tensor,
                 positions: np.ndarray, start: int | None = None, steps: int = 8) -> float | None:
    """features (B, T, F): encoded inputs, read at steps < start; motions (B, T, M): what drives
    the LSTM; positions (B, T, 2): the place each h_t stands for (that of x_{t+1}).

    Returns mean |read(swapped) - read(own)| after `steps` masked steps over the same at the
    first of them, or None when there are fewer than 2 walks or 2 steps to measure."""
    B, T = motions.shape[:2]
    start = T // 2 if start is None else start
    steps = min(steps, T - start)
    if B < 2 or steps < 2 or start < 1:
        return None
    h_before, state = lstm(features[:, :start], motions[:, :start])
    masked = features.new_zeros(B, steps, features.shape[-1])
    driving = motions[:, start:start + steps]
    h_own, _ = lstm(masked, driving, state)
    other = torch.roll(torch.arange(B, device=motions.device), 1)
    h_swapped, _ = lstm(masked, driving, (state[0][other], state[1][other]))
    own = torch.cat([h_before, h_own], dim=1).float().cpu().numpy()
    probe = fit_probe(own, np.asarray(positions)[:, :start + steps])

    def read(h: torch.Tensor) -> np.ndarray:
        return probe.predict(flat(h.float().cpu().numpy())).reshape(B, steps, -1)

    offset = np.linalg.norm(read(h_swapped) - read(h_own), axis=-1).mean(axis=0)
    return float(offset[-1] / max(offset[0], 1e-9))
