"""What every training stage shares: which parts of the network train, which stay frozen, the
optimizer, deterministic masks, and the hooks that log what a stage learnt."""
from __future__ import annotations

import dataclasses
import inspect

import lightning as L
import numpy as np
import torch
from omegaconf import DictConfig, ListConfig, OmegaConf
from torch import nn
from torch.nn.utils import get_total_norm

from cogmap.config.checks import check_choice, check_number
from cogmap.data.modules import correspondence_places
from cogmap.errors import CogmapError
from cogmap.measures.probe import split_probe
from cogmap.method.pairs import ordered_pairs


def parts(net: nn.Module) -> dict[str, nn.Module]:
    """The separately trainable parts of the network: lstm, encoders.<m>, decoders.<m>,
    motion_generator, navigator."""
    out = {}
    for name, child in net.named_children():
        if isinstance(child, nn.ModuleDict):
            out.update({f"{name}.{key}": module for key, module in child.items()})
        else:
            out[name] = child
    return out


def reinitialise(module: nn.Module) -> None:
    for sub in module.modules():
        if sub is not module and hasattr(sub, "reset_parameters"):
            sub.reset_parameters()
    if hasattr(module, "reset_parameters"):
        module.reset_parameters()


def same_in_both_modes(module: nn.Module) -> bool:
    """Does `module` compute the same function in train and in eval mode (no batch norm, no
    dropout anywhere in it)?"""
    for sub in module.modules():
        if isinstance(sub, (nn.modules.batchnorm._NormBase, nn.modules.dropout._DropoutNd)):
            return False
        if isinstance(sub, nn.RNNBase) and sub.dropout > 0:
            return False
    return True


LR_SCHEDULES = ("constant", "cosine")


class Stage(L.LightningModule):
    """A stage trains the parts named in `trainable` and freezes every other part of `net`.

    Frozen means frozen: no gradient and not given to the optimizer. A frozen part whose function
    depends on the mode (batch norm) is kept in eval mode, so that its running statistics do not
    move (Lightning puts the whole module in train mode at every epoch; `train` below puts such
    parts back). One that computes the same in both modes (the shared LSTM) follows the
    trainer's mode instead: gradients still flow through it to the parts that train, and cuDNN
    refuses an RNN's backward pass in eval mode."""

    def __init__(self, net: nn.Module, trainable: list[str], lr: float, reset: list[str] = (),
                 seed: int = 0, lr_schedule: str = "constant"):
        """lr_schedule: 'constant' (the paper's Adam at lr throughout) or 'cosine' (from lr down
        to 0 over the stage's training steps, stepped every batch)."""
        super().__init__()
        self.keep_hyperparameters(inspect.currentframe())
        check_choice("lr_schedule", lr_schedule, LR_SCHEDULES)
        check_number("lr", lr, 0, 1, lo_open=True)   # Adam's steps are about lr long: > 1 diverges
        self.net = net
        self.lr = lr
        self.lr_schedule = lr_schedule
        self.seed = seed
        available = parts(net)
        for name in [*trainable, *reset]:
            if name not in available:
                raise CogmapError(f"stage.module.trainable: unknown part '{name}' "
                                  f"(parts: {', '.join(available)})")
        for name in reset:
            reinitialise(available[name])
        self.val_states: list[tuple[np.ndarray, np.ndarray]] = []
        self.trainable = list(trainable)
        self.frozen = [name for name in available if name not in self.trainable]
        for name, module in available.items():
            module.requires_grad_(name in self.trainable)
        self.train()

    def keep_hyperparameters(self, frame) -> None:
        """The arguments of the stage's own constructor as self.hparams, and so in the
        checkpoint. The network is kept out (its weights are the state dict). A checkpoint is
        read back with weights_only=True, which refuses OmegaConf's containers and dataclasses:
        Hydra hands lists and dicts over as the first, the method as the second, so they are
        kept as plain ones."""
        self.save_hyperparameters(ignore=["net"], frame=frame, logger=False)
        own = inspect.signature(type(self).__init__).parameters   # not what it passes on to Stage
        for hparams in (self.hparams, self._hparams_initial):
            for key in [k for k in hparams if k not in own]:
                del hparams[key]
            for key, value in hparams.items():
                if isinstance(value, (DictConfig, ListConfig)):
                    hparams[key] = OmegaConf.to_container(value, resolve=True)
                elif dataclasses.is_dataclass(value):   # the method and its kin
                    hparams[key] = dataclasses.asdict(value)

    def register_correspondence(self, room, prefix: str, corr_grid: int | None = None) -> None:
        """Buffers {prefix}_vision and {prefix}_map: the correspondence places (the room's, the
        paper's four pairs; an n x n grid with corr_grid n) as the robot's vision and the
        external map render them."""
        places = correspondence_places(room, corr_grid)
        for sense, render in (("vision", room.vision), ("map", room.external_map)):
            self.register_buffer(f"{prefix}_{sense}", torch.as_tensor(
                render(places), device=self.device), persistent=False)

    def pair_indices(self, places: int, count: int | None, step: int = 0, split: str = "gain"):
        """The ordered pairs (i, j) of the correspondence places that L_pair or the pairs'
        gain walk between: all of them, or `count` of them drawn from (seed, split, step)
        alone (for the gain, one fixed draw)."""
        return ordered_pairs(places, count, self.mask_generator(step, split))

    def train(self, mode: bool = True):
        super().train(mode)
        available = parts(self.net)
        for name in self.frozen:
            if not same_in_both_modes(available[name]):
                available[name].eval()
        return self

    def trainable_parameters(self) -> list[nn.Parameter]:
        return [p for p in self.parameters() if p.requires_grad]

    def configure_optimizers(self):
        if self.lr_schedule == "constant":
            return torch.optim.Adam(self.trainable_parameters(), lr=self.lr)
        steps = max(1, int(self.trainer.estimated_stepping_batches))
        optimizer = torch.optim.Adam(self.trainable_parameters(), lr=self.lr)
        scheduler = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=steps)
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": scheduler, "interval": "step"}}

    def mask_generator(self, step: int, split: str = "train") -> torch.Generator:
        """Masks drawn from (seed, split, step) alone: a resumed run masks exactly as an
        uninterrupted one, and held-out analysis always sees the same masks."""
        offset = {"train": 0, "val": 1, "eval": 2, "corr": 3, "pair": 4, "gain": 5}[split]
        return torch.Generator().manual_seed(self.seed * 1_000_003 + offset * 100_003 + step)

    def log_losses(self, split: str, losses: dict[str, torch.Tensor], batch_size: int) -> None:
        for name, value in losses.items():
            if not torch.isfinite(value):
                raise FloatingPointError(
                    f"non-finite {split}/{name} = {value.item()} at step {self.global_step} "
                    f"(epoch {self.current_epoch})")
            self.log(f"{split}/{name}", value, prog_bar=name == "loss", batch_size=batch_size,
                     on_step=split == "train", on_epoch=True)

    def non_finite_tensor(self, trained_only: bool = False) -> str | None:
        """The first parameter or buffer of the network that holds NaN or infinity (of the
        parameters, only those that train, with trained_only: frozen ones cannot change)."""
        params = [(n, p) for n, p in self.net.named_parameters()
                  if p.requires_grad or not trained_only]
        for name, tensor in [*params, *self.net.named_buffers()]:
            if tensor.is_floating_point() and not torch.isfinite(tensor).all():
                return name
        return None

    def on_train_start(self) -> None:
        # What can change in training (the parts that train, and every buffer), gathered once:
        # walking the modules at every step cost more than the check itself.
        self._changing = [p for p in self.net.parameters() if p.requires_grad] + [
            b for b in self.net.buffers() if b.is_floating_point()]

    def on_train_batch_end(self, outputs, batch, batch_idx) -> None:
        # A loss can stay finite while the weights run off (e.g. a batch-norm buffer): stop at
        # the step where anything stops being a number, before a checkpoint can keep it. One
        # fused norm over them is finite unless one of them holds NaN or infinity (or is too
        # large to square); only then are they looked at one by one, for which.
        changing = getattr(self, "_changing", None)
        if changing and torch.isfinite(get_total_norm(changing, foreach=True)):
            return
        bad = self.non_finite_tensor(trained_only=True)  # only what can change
        if bad:
            raise FloatingPointError(f"non-finite values in {bad} after step {self.global_step} "
                                     f"(epoch {self.current_epoch})")

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        bad = self.non_finite_tensor()
        if bad:  # never written: the checkpoint on disk stays the last finite one
            raise FloatingPointError(f"non-finite values in {bad} at step {self.global_step} "
                                     f"(epoch {self.current_epoch}); checkpoint not saved")

    def collect_val_states(self, h: torch.Tensor, positions: torch.Tensor) -> None:
        # float(): under mixed precision h may be bf16/fp16, which numpy cannot hold
        self.val_states.append((h.detach().float().cpu().numpy(),
                                positions.detach().float().cpu().numpy()))

    def on_validation_epoch_end(self) -> None:
        """The position probe on this epoch's validation states, so TensorBoard shows the map
        forming during training (the final figure is computed again at the end)."""
        if len(self.val_states) and sum(len(h) for h, _ in self.val_states) >= 2:
            h = np.concatenate([h for h, _ in self.val_states])
            p = np.concatenate([p for _, p in self.val_states])
            probe = split_probe(h, p)
            self.log("val/probe_error", probe["error"])
            self.log("val/probe_r2", probe["r2"])
        self.val_states.clear()

    # The final evaluation runs in the trainer's test loop, over the datamodule's test_dataloader
    # (every held-out walk): test_step gathers what the figures need, and `results`, called
    # once the loop has ended, returns them: the figures (metrics.json) and the held-out arrays
    # (states.npz).
    REFERENCE = 0   # the dataloader_idx of the reference walks, where a stage has them

    def results(self) -> tuple[dict, dict]:
        """The final evaluation's figures and held-out arrays, from what its test loop gathered."""
        raise NotImplementedError(f"{type(self).__name__} has no final evaluation")

    def check_reference(self) -> None:
        """Stages whose figures read held-out vision walks too get them as the first test
        dataloader (the datamodule's reference), their own walks as the second."""
        if len(self.trainer.num_test_batches) != 2:
            raise CogmapError(f"{type(self).__name__}'s evaluation reads held-out vision walks "
                              f"besides its own: its datamodule needs a reference (stage.reference)")
