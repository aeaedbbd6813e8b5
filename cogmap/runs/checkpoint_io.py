"""How Lightning writes a stage's checkpoints (trainer.plugins, conf/trainer/cpu.yaml).

Lightning's own writer stages a checkpoint in the system's temporary folder and copies it over
the old one: a full disk, or a kill, during the copy leaves a truncated last.ckpt, which the next
run refuses and cannot get past. This one writes the checkpoint whole beside its place and
renames it into it (cogmap.runs.io): a checkpoint is the new one or still the previous one, and a
full disk is one line naming the file and what it needed."""
from __future__ import annotations

from typing import Any

from lightning.pytorch.plugins.io import TorchCheckpointIO

from cogmap.runs.io import save_torch


class AtomicCheckpointIO(TorchCheckpointIO):
    def save_checkpoint(self, checkpoint: dict[str, Any], path, storage_options: Any = None) -> None:
        if storage_options is not None:  # (as Lightning's own writer refuses them)
            raise TypeError(f"{type(self).__name__} takes no storage_options")
        save_torch(path, checkpoint)
