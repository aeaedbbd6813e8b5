"""Torch datasets over cached arrays, and a shuffling sampler that depends only on (seed, epoch)."""
from __future__ import annotations

from typing import Callable

import numpy as np
import torch
from torch.utils.data import Dataset, Sampler

from cogmap.data.generate import from_storage


class ArrayDataset(Dataset):
    """Item i of every array, as float32 tensors (images stored as uint8 are scaled to [0, 1]
    here, per item, so the whole data set never sits in memory as float32)."""

    def __init__(self, arrays: dict[str, np.ndarray]):
        lengths = {len(a) for a in arrays.values()}
        if len(lengths) != 1:
            raise ValueError(f"arrays of different lengths: { {k: len(v) for k, v in arrays.items()} }")
        self.arrays = arrays
        self.length = lengths.pop()

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return {k: torch.as_tensor(from_storage(v[i])) for k, v in self.arrays.items()}


class RenderedDataset(ArrayDataset):
    """An ArrayDataset whose `obs` are drawn per item from its `positions` by `sense` (positions
    (N, 2) -> frames (N, *shape) float32): the paper-scale map data set would hold 1.2 GB as
    uint8, while drawing a sequence's 101 maps takes under a millisecond."""

    def __init__(self, arrays: dict[str, np.ndarray], sense: Callable[[np.ndarray], np.ndarray]):
        super().__init__(arrays)
        self.sense = sense

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        item = super().__getitem__(i)
        item["obs"] = torch.from_numpy(np.ascontiguousarray(self.sense(self.arrays["positions"][i]),
                                                            dtype=np.float32))
        return item


class EpochShuffle(Sampler[int]):
    """A fresh permutation each epoch drawn from (seed, epoch) alone, so a run resumed from a
    checkpoint sees the same batches as one that was never interrupted. Lightning calls
    ``set_epoch`` at the start of every epoch."""

    def __init__(self, n: int, seed: int):
        self.n, self.seed, self.epoch = n, seed, 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return self.n

    def __iter__(self):
        return iter(np.random.default_rng([self.seed, self.epoch]).permutation(self.n).tolist())
