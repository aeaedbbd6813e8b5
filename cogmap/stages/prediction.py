"""Predictive learning of a sensory modality (Sections 3.1, 3.3): the pretrain stage (vision,
training the shared LSTM) and the extend stage (hearing or touch, LSTM frozen)."""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from cogmap.config.checks import check_number
from cogmap.errors import CogmapError
from cogmap.measures.probe import split_probe
from cogmap.models import sample_keep_mask
from cogmap.sim.walk import ABSORBED
from cogmap.stages.base import Stage
from cogmap.stages.held_out import Gathered, gather_memory_inputs, walk_memory
from cogmap.stages.images import log_comparison
from cogmap.stages.losses import prediction_loss


def predict_batch(net: nn.Module, modality: str, batch: dict, prob_mask: float,
                  generator: torch.Generator, encode_all: bool = False) -> tuple[dict, torch.Tensor]:
    """Masked prediction of x_{t+1} from x_t and m_t over a batch of sequences. A batch that
    carries its own `keep` (B, T) is masked by it (analysis of chosen masks), else the mask is
    drawn with prob_mask from `generator`."""
    obs, motions = batch["obs"], batch["motions"]
    keep = batch.get("keep")
    if keep is None:
        keep = sample_keep_mask(motions.shape[0], motions.shape[1], prob_mask,
                                generator=generator).to(motions.device)
    out = net.predict(modality, obs, motions, keep, encode_all=encode_all)
    return {**out, "keep": keep}, prediction_loss(out["pred"], obs[:, 1:])


def gather_states(net: nn.Module, modality: str, batch: dict, prob_mask: float,
                  gathered: Gathered) -> None:
    """Internal states h_t of a batch of held-out sequences, masked as in training (Section 3.3:
    "the input masking is applied not only during training but also during analysis"). h_t is
    the state that predicts x_{t+1}, so it is paired with the position p_{t+1}."""
    out, loss = predict_batch(net, modality, batch, prob_mask, gathered.generator)
    gathered.add(h=out["h"], keep=out["keep"], positions=batch["positions"][:, 1:])
    gathered.add_loss(loss, len(batch["obs"]))
    gathered.show(batch["obs"][0, 1:], out["pred"][0])


def states_of(gathered: Gathered) -> dict[str, np.ndarray]:
    """What gather_states gathered: h (N, T, H), positions (N, T, 2), keep (N, T) (which steps
    saw their input), actual and predicted (T, *shape) of the first sequence, and the mean
    prediction loss."""
    return {"h": gathered.cat("h"), "positions": gathered.cat("positions"),
            "keep": gathered.cat("keep"), "actual": gathered.example[0],
            "predicted": gathered.example[1], "pred_loss": gathered.mean_loss()}


@torch.no_grad()
def held_out_states(net: nn.Module, modality: str, loader, prob_mask: float,
                    generator: torch.Generator, device) -> dict[str, np.ndarray]:
    """states_of every sequence of `loader`, outside a trainer (the analyses' h_t: the stages'
    own definition)."""
    was_training = net.training
    net.eval()
    gathered = Gathered(generator)
    for batch in loader:
        gather_states(net, modality, {k: v.to(device) for k, v in batch.items()}, prob_mask,
                      gathered)
    net.train(was_training)
    return states_of(gathered)


def state_arrays(modality: str, states: dict) -> dict[str, np.ndarray]:
    """What states.npz keeps of held-out states, under the modality's prefix."""
    return {f"{modality}_{k}": v for k, v in states.items()
            if k in ("h", "positions", "keep", "actual", "predicted", "motions")}


def modality_figures(net: nn.Module, modality: str, states: Gathered,
                     memory: Gathered) -> tuple[dict, dict]:
    """A modality's figures on its held-out sequences (prediction loss, position probe, the
    swap test of state memory), and the states behind them under the modality's prefix."""
    found = states_of(states)
    probe = split_probe(found["h"], found["positions"])
    steps = found["h"].shape[1]
    metrics = {"pred_loss": found["pred_loss"], "pred_mse": found["pred_loss"] / steps,
               "probe_r2": probe["r2"], "probe_error": probe["error"]}
    remembered = walk_memory(net, memory)
    if remembered is not None:
        metrics["state_memory"] = remembered
    return metrics, state_arrays(modality, found)


def drawn_rates(rates: list[float], n: int, steps: int, mean_stretch: float,
                generator: torch.Generator) -> torch.Tensor:
    """A mask rate for each of n sequences, (n,), or each of their steps, (n, steps): each sequence's own from
    `rates` (mean_stretch 0), or each stretch's, a new stretch beginning at each step with the
    chance 1 / mean_stretch. The stretches' ends fall at random, not every so many steps, so
    that the LSTM cannot count its way to the step where it must be on the dark sheet again."""
    if not mean_stretch:
        return torch.tensor(rates)[torch.randint(len(rates), (n,), generator=generator)]
    begins = torch.rand(n, steps, generator=generator) < 1.0 / mean_stretch
    begins[:, 0] = True
    stretch = begins.long().cumsum(1) - 1
    which = torch.randint(len(rates), (n, steps), generator=generator)
    return torch.tensor(rates)[which.gather(1, stretch)]


def training_keep(batch: dict, rates: list[float], mean_stretch: float,
                  generator: torch.Generator) -> dict:
    """The batch with a training mask `keep` (B, T) drawn at the rates drawn_rates gives each
    stretch (rates None: the batch as it is, masked at the stage's prob_mask when predicted)."""
    if not rates:
        return batch
    n, steps = batch["motions"].shape[:2]
    keep = sample_keep_mask(n, steps, drawn_rates(rates, n, steps, mean_stretch, generator),
                            generator)
    return {**batch, "keep": keep.to(batch["motions"].device)}


def checked_training_masks(train_masks: list[float] | None, mask_stretch: float | None,
                           align_weight: float | None) -> tuple[list[float] | None, float, float]:
    """A prediction stage's training masks, range-checked: (the rates or None, the mean stretch
    (0: one rate a sequence), the pull's weight (0: none))."""
    for rate in train_masks or ():
        check_number("train_masks", rate, 0, 1)
    check_number("mask_stretch", mask_stretch, 0)
    if 0 < (mask_stretch or 0) < 1:
        raise CogmapError(f"stage.module.mask_stretch={mask_stretch}: 0 (one rate a sequence) "
                          "or a mean stretch of at least one step")
    check_number("align_weight", align_weight, 0)
    return (list(train_masks) if train_masks else None, float(mask_stretch or 0),
            float(align_weight or 0))


def state_pull(h: torch.Tensor, other: torch.Tensor) -> torch.Tensor:
    """Two runs' states h_t (B, T, H) of the same walks: their squared distance, a step's mean."""
    return (h - other).pow(2).sum(-1).mean()


class PredictionStage(Stage):
    def __init__(self, net: nn.Module, modality: str, trainable: list[str], prob_mask: float,
                 lr: float, reset: list[str] = (), seed: int = 0, encode_all: bool = False,
                 lr_schedule: str = "constant", train_masks: list[float] | None = None,
                 shown_at_walls: float = 0.0, mask_stretch: float | None = None,
                 align_weight: float | None = None):
        """train_masks: the rates each training sequence's mask rate is drawn from, uniformly
        (None: prob_mask for every one, the paper's); validation and the final figures keep
        prob_mask. shown_at_walls: in training, the share of the frames right after a wall took
        part of a commanded step (walks sent into the walls, room.walk_into_walls) that are shown
        whatever the mask: the robot that bumps into a wall looks where it is, so that pressing
        against walls in the dark need not blur its place code (0: the mask alone).
        mask_stretch: with train_masks, the mean length of a stretch of a sequence at one rate
        (None or 0: one rate for the whole sequence), so that states formed while seeing must
        carry on in the dark and the other way round (drawn_rates). align_weight: each training
        batch predicted twice, under two masks drawn alike, and the two runs' states h_t pulled
        together with this weight (their squared distance, a step's mean): the states a walk
        passes through, whatever of it was seen, are one code of place, read by one probe
        (0: one run, the paper's)."""
        super().__init__(net, trainable, lr, reset, seed, lr_schedule)
        check_number("prob_mask", prob_mask, 0, 1)
        check_number("shown_at_walls", shown_at_walls, 0, 1)
        self.train_masks, self.mask_stretch, self.align_weight = checked_training_masks(
            train_masks, mask_stretch, align_weight)
        self.shown_at_walls = shown_at_walls
        self.modality = modality
        self.prob_mask = prob_mask
        self.encode_all = encode_all

    def training_step(self, batch, batch_idx):
        generator = self.mask_generator(self.global_step)
        out, loss = self.masked_prediction(batch, generator)
        steps = batch["motions"].shape[1]
        logged = {"loss": loss, "mse": loss / steps}
        if self.align_weight:
            # the same walks under a second mask: one state whatever was seen
            other, other_loss = self.masked_prediction(batch, generator)
            align = state_pull(out["h"], other["h"])
            logged.update(align=align, mse=(loss + other_loss) / (2 * steps))
            loss = (loss + other_loss) / 2 + self.align_weight * align
            logged["loss"] = loss
        self.log_losses("train", logged, len(batch["obs"]))
        return loss

    def masked_prediction(self, batch: dict, generator: torch.Generator):
        """predict_batch under a training mask: drawn at the rates train_masks gives each
        stretch (else at prob_mask), frames after a push into a wall shown as shown_at_walls says."""
        batch = training_keep(batch, self.train_masks, self.mask_stretch, generator)
        if self.shown_at_walls:
            batch = {**batch, "keep": self.shown_after_walls(batch, generator)}
        return predict_batch(self.net, self.modality, batch, self.prob_mask, generator,
                             self.encode_all)

    def shown_after_walls(self, batch: dict, generator: torch.Generator) -> torch.Tensor:
        """The batch's mask (its own, else drawn at prob_mask) with the frame after each step a
        wall took part of shown at the rate shown_at_walls: keep (B, T)."""
        motions = batch["motions"]
        keep = batch.get("keep")
        if keep is None:
            keep = sample_keep_mask(*motions.shape[:2], self.prob_mask, generator).to(motions.device)
        moved = batch["positions"].diff(dim=1)
        pressed = (moved - motions).norm(dim=-1) > ABSORBED * motions.norm(dim=-1)
        shown = torch.rand(pressed.shape, generator=generator).to(pressed.device) < self.shown_at_walls
        keep = keep.clone()
        keep[:, 1:] |= (pressed & shown)[:, :-1]
        return keep

    def validation_step(self, batch, batch_idx):
        out, loss = predict_batch(self.net, self.modality, batch, self.prob_mask,
                                  self.mask_generator(batch_idx, "val"))
        steps = batch["motions"].shape[1]
        self.log_losses("val", {"loss": loss, "mse": loss / steps}, len(batch["obs"]))
        self.collect_val_states(out["h"], batch["positions"][:, 1:])
        if batch_idx == 0 and self.logger is not None:
            log_comparison(self.logger, f"predictions/{self.modality}", batch["obs"][0, 1:],
                           out["pred"][0], self.current_epoch)

    def on_test_epoch_start(self) -> None:
        self.states, self.memory = Gathered(self.mask_generator(0, "eval")), Gathered()

    def test_step(self, batch, batch_idx, dataloader_idx=0):
        gather_states(self.net, self.modality, batch, self.prob_mask, self.states)
        gather_memory_inputs(self.net, self.modality, batch, self.memory)

    def results(self) -> tuple[dict, dict]:
        return modality_figures(self.net, self.modality, self.states, self.memory)
