"""Whether the map holds however the robot moves and however often it sees: one vision probe
(the report's, run.position_probe()) reading a modality's states along walks of every shipped
walk model (conf/walk/), each at several mask rates, and how its error drifts over a walk.

The walks are the test split's own streams, one per walk model and modality
(cogmap.data.generate.rng_for): walks that no stage trained on and no choice has seen. They start
where the modality's training walks start (touch's on a bump)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch
from omegaconf import OmegaConf

from cogmap.api.inputs import sensed
from cogmap.api.probe import PositionProbe, position_probe
from cogmap.api.walks import keep_mask, mask_rate
from cogmap.config.walks import shipped_walk, single_walk_names
from cogmap.data import generate
from cogmap.data.generate import CHUNK
from cogmap.errors import CogmapError

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun

RATES = (0.0, 0.5, 0.9, 0.99)   # the share of steps whose input is hidden
DRIFT_AT = (1, 10)              # the steps the drift is read at, besides the walk's last
WALKS = 50                      # walks per walk model and modality, at most


def walk_generalisation(run: LoadedRun, modality: str = "vision", walks=None, rates=RATES,
                        n: int | None = None, steps: int | None = None,
                        probe: PositionProbe | None = None) -> dict:
    """For each walk model (names of conf/walk/; None: every shipped one but their mixture) and
    mask rate: the
    vision probe's mean error (room units) on the modality's states along n walks (None: as many
    as the run's test split holds, at most WALKS) of `steps` steps (the run's data.steps), and
    its mean error at steps 1 and 10 and the last (the drift).
    A walk model the run's room cannot take (wall_following in a walled room) is given with
    the reason instead. probe: the vision probe to read with (None: run.position_probe()).
    Returns {"modality", "n", "steps", "trained_mask", "rows": [...]}."""
    probe = probe or position_probe(run)
    steps = int(steps or run.config.data.steps)
    n = int(n or min(WALKS, run.config.data.n_test))
    start = OmegaConf.select(run.config, f"modalities.{modality}.datamodule.start",
                             default="uniform")
    rows = []
    for name in single_walk_names() if walks is None else list(walks):
        rng = generate.rng_for(run.config.data.seed, f"walks:{name}:{modality}", "test")
        try:
            drawn = generate.walks(run.room, n, steps, rng, start, shipped_walk(name))
        except CogmapError as err:
            rows.append({"walk": name, "unavailable": str(err)})
            continue
        step = float(np.linalg.norm(drawn["motions"], axis=-1).mean())
        features = walk_features(run, modality, drawn["positions"])
        motions = torch.as_tensor(drawn["motions"])
        for i, rate in enumerate(rates):
            keep = keep_mask(run, modality, float(rate), tuple(motions.shape[:2]), seed=i)
            h, _ = run.net.walk_lstm(features * keep.unsqueeze(-1).to(features.dtype), motions)
            error = np.linalg.norm(probe.read(h.numpy()) - drawn["positions"][:, 1:], axis=-1)
            by_step = error.mean(axis=0)
            rows.append({"walk": name, "mask": float(rate), "mean_step": step,
                         "error": float(error.mean()),
                         **{f"error_step_{s}": float(by_step[s - 1]) for s in DRIFT_AT
                            if s <= len(by_step)},
                         "error_last_step": float(by_step[-1])})
    return {"modality": modality, "n": n, "steps": steps,
            "trained_mask": mask_rate(run, modality), "rows": rows}


@torch.no_grad()
def walk_features(run: LoadedRun, modality: str, positions: np.ndarray) -> torch.Tensor:
    """Enc(x_t) of every frame that walks (N, T + 1, 2) give as inputs, x_0 .. x_(T-1):
    (N, T, F). Encoded once for every mask rate; in eval mode a frame's features are its own
    up to the order of the encoder's sums, which the frames beside it in the batch change in the
    last bits: walk_states' h_t, within those bits, is the LSTM over these, masked."""
    parts = []
    for lo in range(0, len(positions), CHUNK):
        frames = sensed(run, modality, positions[lo:lo + CHUNK, :-1])
        parts.append(run.net.encode(modality, frames.flatten(0, 1)).unflatten(0, frames.shape[:2]))
    return torch.cat(parts)
