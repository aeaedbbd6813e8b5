"""Several modalities' walks at once, for learning them simultaneously (footnote 1 of Section
3.3): each batch is {modality: that modality's batch}, one batch of each per step."""
from __future__ import annotations

import lightning as L
from lightning.pytorch.utilities import CombinedLoader


class JointDataModule(L.LightningDataModule):
    def __init__(self, parts: dict[str, L.LightningDataModule]):
        """parts: {modality: its data module}, each built as that modality's own stage would
        build it (cogmap/stages/data.py): the same room, cache, sequence length, seed and batch
        size."""
        super().__init__()
        self.parts = dict(parts)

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
