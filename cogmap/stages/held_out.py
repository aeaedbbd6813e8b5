"""The bookkeeping of the final evaluation. Lightning's test loop hands a stage its held-out walks
batch by batch; what the stage's figures need is gathered here, and the figures are computed once
every walk has been read."""
from __future__ import annotations

from collections import defaultdict

import numpy as np
import torch
from torch import nn

from cogmap.measures.memory import state_memory


class Gathered:
    """One pass over held-out walks: its mask generator, consumed batch after batch as the walks
    come (two passes that start from the same stream mask the same walks alike), the arrays each
    batch adds, the per-batch losses, and the first walk's actual and predicted inputs."""

    def __init__(self, generator: torch.Generator | None = None):
        self.generator = generator
        self.arrays: dict[str, list[np.ndarray]] = defaultdict(list)
        self.tensors: dict[str, list[torch.Tensor]] = defaultdict(list)
        self.losses: list[float] = []   # each batch's mean loss times its walks
        self.total, self.walks = 0.0, 0
        self.example: tuple[np.ndarray, np.ndarray] | None = None

    def add(self, **values: torch.Tensor) -> None:
        for key, value in values.items():
            self.arrays[key].append(value.detach().cpu().numpy())

    def keep(self, **values: torch.Tensor) -> None:
        """Tensors kept as they are (on their device), for measures that run the network on them."""
        for key, value in values.items():
            self.tensors[key].append(value.detach())

    def show(self, actual: torch.Tensor, predicted: torch.Tensor) -> None:
        if self.example is None:
            self.example = (actual.cpu().numpy(), predicted.cpu().numpy())

    def cat(self, key: str) -> np.ndarray:
        return np.concatenate(self.arrays[key])

    def cat_tensors(self, key: str) -> torch.Tensor:
        return torch.cat(self.tensors[key])

    def add_loss(self, loss: torch.Tensor, walks: int) -> None:
        self.losses.append(loss.item() * walks)
        self.total += self.losses[-1]
        self.walks += walks

    def mean_loss(self) -> float:
        return float(np.sum(self.losses) / self.walks)


def gather_memory_inputs(net: nn.Module, modality: str, batch: dict, gathered: Gathered,
                         motions_from=None) -> None:
    """What the swap test (cogmap.measures.memory) reads of a batch of walks: the encoded frames
    x_1 .. x_T, the motions (the walk's, or motions_from(features of x_1 .. x_{T+1}): the map
    stage's Gen^m) and the places the states stand for."""
    obs = batch["obs"]
    f = net.encode(modality, obs.flatten(0, 1)).view(*obs.shape[:2], -1)
    T = obs.shape[1] - 1
    gathered.keep(features=f[:, :T],
                  motions=batch["motions"] if motions_from is None else motions_from(f))
    gathered.add(memory_positions=batch["positions"][:, 1:].float())


def walk_memory(net: nn.Module, gathered: Gathered) -> float | None:
    """The swap test on every walk gathered by gather_memory_inputs: does a state keep an offset
    in place over masked steps?"""
    features = gathered.cat_tensors("features")
    return state_memory(net.lstm, features, gathered.cat_tensors("motions").to(features.dtype),
                        gathered.cat("memory_positions"))
