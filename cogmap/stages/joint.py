"""Footnote 1 of Section 3.3: vision, hearing and touch learnt *simultaneously* by one shared
LSTM, instead of vision first and the others on the frozen LSTM. Each step's loss is the sum of
the modalities' prediction losses (Eq. 4), each on a batch of its own walks, each masked in
training as the pretrain stage masks vision (one rate, or the method's rates in stretches with
two maskings pulled together)."""
from __future__ import annotations

import torch
from torch import nn

from cogmap.config.checks import check_number
from cogmap.errors import CogmapError
from cogmap.stages.base import Stage
from cogmap.stages.held_out import Gathered, gather_memory_inputs
from cogmap.stages.prediction import (checked_training_masks, gather_states, modality_figures,
                                      predict_batch, state_pull, training_keep)


class JointPredictionStage(Stage):
    def __init__(self, net: nn.Module, modalities: list[str], trainable: list[str],
                 prob_mask: float, lr: float, encode_all: dict[str, bool] | None = None,
                 seed: int = 0, lr_schedule: str = "constant",
                 train_masks: list[float] | None = None, mask_stretch: float | None = None,
                 align_weight: float | None = None):
        """train_masks, mask_stretch, align_weight: as PredictionStage's, for every modality."""
        # the shared LSTM (as `trainable` says) and each modality's encoder and decoder
        own = [f"{part}.{m}" for m in modalities for part in ("encoders", "decoders")]
        super().__init__(net, [*trainable, *(p for p in own if p not in trainable)], lr,
                         seed=seed, lr_schedule=lr_schedule)
        check_number("prob_mask", prob_mask, 0, 1)
        self.modalities = list(modalities)
        self.prob_mask = prob_mask
        self.encode_all = dict(encode_all or {})
        self.train_masks, self.mask_stretch, self.align_weight = checked_training_masks(
            train_masks, mask_stretch, align_weight)

    def losses(self, batch: dict, generator: torch.Generator) -> tuple[dict, dict]:
        """Each modality's output and loss, the masks drawn in the modalities' order."""
        outs, losses = {}, {}
        for m in self.modalities:
            outs[m], losses[m] = predict_batch(self.net, m, batch[m], self.prob_mask, generator,
                                               self.encode_all.get(m, False))
        return outs, losses

    def training_losses(self, batch: dict, generator: torch.Generator) -> dict:
        """Each modality's training loss: under its training mask, and with align_weight the
        mean of two maskings' losses plus their states' pull."""
        losses = {}
        for m in self.modalities:
            out, losses[m] = self.masked_prediction(m, batch[m], generator)
            if self.align_weight:   # a second masking, drawn alike
                other, other_loss = self.masked_prediction(m, batch[m], generator)
                losses[m] = (losses[m] + other_loss) / 2 + \
                    self.align_weight * state_pull(out["h"], other["h"])
        return losses

    def masked_prediction(self, modality: str, batch: dict, generator: torch.Generator):
        return predict_batch(self.net, modality,
                             training_keep(batch, self.train_masks, self.mask_stretch, generator),
                             self.prob_mask, generator, self.encode_all.get(modality, False))

    def training_step(self, batch, batch_idx):
        losses = self.training_losses(batch, self.mask_generator(self.global_step))
        loss = sum(losses.values())
        self.log_losses("train", {"loss": loss, **{f"loss_{m}": v for m, v in losses.items()}},
                        len(batch[self.modalities[0]]["obs"]))
        return loss

    def validation_step(self, batch, batch_idx):
        outs, losses = self.losses(batch, self.mask_generator(batch_idx, "val"))
        self.log_losses("val", {"loss": sum(losses.values()),
                                **{f"loss_{m}": v for m, v in losses.items()}},
                        len(batch[self.modalities[0]]["obs"]))
        first = self.modalities[0]  # the per-epoch probe curve is the first modality's
        self.collect_val_states(outs[first]["h"], batch[first]["positions"][:, 1:])

    # The final evaluation: each modality's held-out walks, one test dataloader per modality.
    def on_test_epoch_start(self) -> None:
        if list(self.trainer.datamodule.parts) != self.modalities:
            raise CogmapError(f"stage.module.modalities {self.modalities} are not the "
                              f"datamodule's parts {list(self.trainer.datamodule.parts)}")
        self.held_out = {m: (Gathered(self.mask_generator(i, "eval")), Gathered())
                         for i, m in enumerate(self.modalities)}

    def test_step(self, batch, batch_idx, dataloader_idx=0):
        m = self.modalities[dataloader_idx]
        states, memory = self.held_out[m]
        gather_states(self.net, m, batch, self.prob_mask, states)
        gather_memory_inputs(self.net, m, batch, memory)

    def results(self) -> tuple[dict, dict]:
        """Each modality's figures on its held-out walks, as a stage that learnt it alone
        reports them, under the modality's prefix (the first modality's also unprefixed)."""
        figures, arrays = {}, {}
        for i, m in enumerate(self.modalities):
            mine, states = modality_figures(self.net, m, *self.held_out[m])
            figures.update({f"{m}_{k}": v for k, v in mine.items()})
            if i == 0:
                figures.update(mine)
            arrays.update(states)
        return figures, arrays
