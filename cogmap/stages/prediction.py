"""Predictive learning of a sensory modality (Sections 3.1, 3.3): the pretrain stage (vision,
training the shared LSTM) and the extend stage (hearing or touch, LSTM frozen)."""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from cogmap.measures.memory import state_memory
from cogmap.measures.probe import split_probe
from cogmap.models import sample_keep_mask
from cogmap.stages.base import Stage
from cogmap.stages.images import log_comparison
from cogmap.stages.losses import prediction_loss


def predict_batch(net: nn.Module, modality: str, batch: dict, prob_mask: float,
                  generator: torch.Generator, encode_all: bool = False) -> tuple[dict, torch.Tensor]:
    """Masked prediction of x_{t+1} from x_t and m_t over a batch of sequences."""
    obs, motions = batch["obs"], batch["motions"]
    keep = sample_keep_mask(motions.shape[0], motions.shape[1], prob_mask,
                            generator=generator).to(motions.device)
    out = net.predict(modality, obs, motions, keep, encode_all=encode_all)
    return {**out, "keep": keep}, prediction_loss(out["pred"], obs[:, 1:])


@torch.no_grad()
def held_out_states(net: nn.Module, modality: str, loader, prob_mask: float,
                    generator: torch.Generator, device) -> dict[str, np.ndarray]:
    """Internal states h_t on held-out sequences, masked as in training (Section 3.3: "the
    input masking is applied not only during training but also during analysis"). h_t is the
    state that predicts x_{t+1}, so it is paired with the position p_{t+1}.

    Returns h (N, T, H), positions (N, T, 2), keep (N, T) (which steps saw their input),
    actual and predicted (T, *shape) of the first sequence, and the mean prediction loss."""
    was_training = net.training
    net.eval()
    states, positions, keeps, losses, example = [], [], [], [], None
    for batch in loader:
        batch = {k: v.to(device) for k, v in batch.items()}
        out, loss = predict_batch(net, modality, batch, prob_mask, generator)
        states.append(out["h"].cpu().numpy())
        keeps.append(out["keep"].cpu().numpy())
        positions.append(batch["positions"][:, 1:].cpu().numpy())
        losses.append(loss.item() * len(batch["obs"]))
        if example is None:
            example = (batch["obs"][0, 1:].cpu().numpy(), out["pred"][0].cpu().numpy())
    net.train(was_training)
    h = np.concatenate(states)
    return {"h": h, "positions": np.concatenate(positions), "keep": np.concatenate(keeps),
            "actual": example[0], "predicted": example[1],
            "pred_loss": float(np.sum(losses) / len(h))}


@torch.no_grad()
def walk_memory(net: nn.Module, modality: str, loader, device, motions_from=None) -> float | None:
    """The swap test (cogmap.measures.memory) on held-out walks: does a state keep an offset
    in place over masked steps? Features are the encoded frames x_1 .. x_T; the motions are the
    walk's, or motions_from(features of x_1 .. x_{T+1}) (the map stage's Gen^m)."""
    features, motions, positions = [], [], []
    for batch in loader:
        batch = {k: v.to(device) for k, v in batch.items()}
        obs = batch["obs"]
        f = net.encode(modality, obs.flatten(0, 1)).view(*obs.shape[:2], -1)
        T = obs.shape[1] - 1
        motions.append(batch["motions"] if motions_from is None else motions_from(f))
        features.append(f[:, :T])
        positions.append(batch["positions"][:, 1:].float().cpu().numpy())
    return state_memory(net.lstm, torch.cat(features), torch.cat(motions).to(features[0].dtype),
                        np.concatenate(positions))


def state_arrays(modality: str, states: dict) -> dict[str, np.ndarray]:
    """What states.npz keeps of held-out states, under the modality's prefix."""
    return {f"{modality}_{k}": v for k, v in states.items()
            if k in ("h", "positions", "keep", "actual", "predicted", "motions")}


class PredictionStage(Stage):
    def __init__(self, net: nn.Module, modality: str, trainable: list[str], prob_mask: float,
                 lr: float, reset: list[str] = (), seed: int = 0, encode_all: bool = False):
        super().__init__(net, trainable, lr, reset, seed)
        self.modality = modality
        self.prob_mask = prob_mask
        self.encode_all = encode_all

    def training_step(self, batch, batch_idx):
        out, loss = predict_batch(self.net, self.modality, batch, self.prob_mask,
                                  self.mask_generator(self.global_step), self.encode_all)
        steps = batch["motions"].shape[1]
        self.log_losses("train", {"loss": loss, "mse": loss / steps}, len(batch["obs"]))
        return loss

    def validation_step(self, batch, batch_idx):
        out, loss = predict_batch(self.net, self.modality, batch, self.prob_mask,
                                  self.mask_generator(batch_idx, "val"))
        steps = batch["motions"].shape[1]
        self.log_losses("val", {"loss": loss, "mse": loss / steps}, len(batch["obs"]))
        self.collect_val_states(out["h"], batch["positions"][:, 1:])
        if batch_idx == 0 and self.logger is not None:
            log_comparison(self.logger, f"predictions/{self.modality}", batch["obs"][0, 1:],
                           out["pred"][0], self.current_epoch)

    def evaluate(self, datamodule) -> tuple[dict, dict]:
        """Metrics on the held-out sequences, and the states behind them."""
        return held_out_figures(self, self.modality, datamodule, self.prob_mask,
                                self.mask_generator(0, "eval"))


def held_out_figures(stage: Stage, modality: str, datamodule, prob_mask: float,
                     generator: torch.Generator) -> tuple[dict, dict]:
    """A modality's figures on its held-out sequences (prediction loss, position probe, the
    swap test of state memory), and the states behind them under the modality's prefix."""
    states = held_out_states(stage.net, modality, datamodule.val_dataloader(), prob_mask,
                             generator, stage.device)
    probe = split_probe(states["h"], states["positions"])
    steps = states["h"].shape[1]
    metrics = {"pred_loss": states["pred_loss"], "pred_mse": states["pred_loss"] / steps,
               "probe_r2": probe["r2"], "probe_error": probe["error"]}
    was_training = stage.training
    stage.eval()
    memory = walk_memory(stage.net, modality, datamodule.val_dataloader(), stage.device)
    stage.train(was_training)
    if memory is not None:
        metrics["state_memory"] = memory
    return metrics, state_arrays(modality, states)
