"""Several modalities' walks at once, for learning them simultaneously (footnote 1 of Section
3.3): each batch is {modality: that modality's batch}, one batch of each per step."""
from __future__ import annotations

from pathlib import Path

import lightning as L
from hydra.utils import instantiate
from lightning.pytorch.utilities import CombinedLoader

from cogmap.sim import Room


class JointDataModule(L.LightningDataModule):
    def __init__(self, room: Room, parts: dict, senses: dict, data_dir: str | Path = "data",
                 steps: int = 100, seed: int = 0, batch_size: int = 10, num_workers: int = 0):
        """parts: {modality: its data module's config}, senses: {modality: its sense's config}
        (conf/modalities/<m>.yaml), each part built with the same room, cache, sequence length,
        seed and batch size."""
        super().__init__()
        self.room = room
        # partial first: the Room object itself cannot be merged into a config
        self.parts = {m: instantiate(node, _partial_=True)(
                          room=room, modality=m, sense=instantiate(senses[m]), data_dir=data_dir,
                          steps=steps, seed=seed, batch_size=batch_size, num_workers=num_workers)
                      for m, node in parts.items()}

    def prepare_data(self) -> None:
        for part in self.parts.values():
            part.prepare_data()

    def setup(self, stage: str | None = None) -> None:
        for part in self.parts.values():
            part.setup(stage)

    def train_dataloader(self) -> CombinedLoader:
        return CombinedLoader({m: p.train_dataloader() for m, p in self.parts.items()},
                              mode="min_size")

    def val_dataloader(self) -> CombinedLoader:
        return CombinedLoader({m: p.val_dataloader() for m, p in self.parts.items()},
                              mode="min_size")

    def test_dataloader(self) -> list:
        """The final evaluation's: every test walk of each modality, one loader each."""
        return [p.held_out_dataloader("test") for p in self.parts.values()]
