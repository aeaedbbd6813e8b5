"""Learning the external map (Section 4): Enc^map, Dec^map and the motion generator Gen^m train
on map prediction through the frozen shared LSTM, plus the correspondence loss (Eq. 5)."""
from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from cogmap.analysis.probe import cross_probe, split_probe
from cogmap.models import sample_keep_mask
from cogmap.stages.base import Stage
from cogmap.stages.images import log_comparison
from cogmap.stages.losses import prediction_loss
from cogmap.stages.prediction import held_out_states, state_arrays


class MapStage(Stage):
    def __init__(self, net: nn.Module, trainable: list[str], prob_mask: float, lr: float,
                 corr_weight: float = 1.0, reset_lstm: bool = False,
                 reference_prob_mask: float = 0.99, seed: int = 0):
        trainable = [*trainable, "lstm"] if reset_lstm else list(trainable)
        super().__init__(net, trainable, lr, reset=["lstm"] if reset_lstm else [], seed=seed)
        self.prob_mask = prob_mask
        self.corr_weight = corr_weight
        self.reference_prob_mask = reference_prob_mask

    def setup(self, stage: str) -> None:
        pairs = self.trainer.datamodule.correspondence()
        self.register_buffer("corr_vision", torch.as_tensor(pairs["vision"]), persistent=False)
        self.register_buffer("corr_map", torch.as_tensor(pairs["map"]), persistent=False)

    def forward(self, batch: dict, generator: torch.Generator) -> dict:
        obs = batch["obs"]                                     # (B, T+1, 3, 64, 64)
        B, T = obs.shape[0], obs.shape[1] - 1
        # One encoder call for the walk's frames and the four correspondence maps, so that
        # batch normalisation treats them alike (separately, four nearly identical maps would be
        # normalised against each other only).
        f = self.net.encode("map", torch.cat([obs.flatten(0, 1), self.corr_map]))
        f_seq, f_corr = f[:B * (T + 1)].view(B, T + 1, -1), f[B * (T + 1):]
        # Gen^m sees every frame unmasked, f_1..f_{T+1}; its motions replace the robot's.
        motions = self.net.motion_generator(f_seq)
        keep = sample_keep_mask(B, T, self.prob_mask, generator=generator).to(obs.device)
        out = self.net.predict_from_features("map", f_seq[:, :T] * keep[..., None].to(f.dtype),
                                             motions)
        h, pred = out["h"], out["pred"]
        h_map, _ = self.net.lstm.one_step_state(f_corr)
        h_vision, _ = self.net.state_of("vision", self.corr_vision)
        l_pred = prediction_loss(pred, obs[:, 1:])
        l_corr = F.mse_loss(h_map, h_vision)
        return {"pred": pred, "h": h, "motions": motions, "keep": keep, "pred_loss": l_pred,
                "corr_loss": l_corr, "loss": l_pred + self.corr_weight * l_corr}

    def training_step(self, batch, batch_idx):
        out = self(batch, self.mask_generator(self.global_step))
        self.log_losses("train", {k: out[k] for k in ("loss", "pred_loss", "corr_loss")},
                        len(batch["obs"]))
        return out["loss"]

    def validation_step(self, batch, batch_idx):
        out = self(batch, self.mask_generator(batch_idx, "val"))
        self.log_losses("val", {k: out[k] for k in ("loss", "pred_loss", "corr_loss")},
                        len(batch["obs"]))
        self.collect_val_states(out["h"], batch["positions"][:, 1:])
        if batch_idx == 0 and self.logger is not None:
            log_comparison(self.logger, "predictions/map", batch["obs"][0, 1:], out["pred"][0],
                           self.current_epoch)

    @torch.no_grad()
    def map_states(self, loader) -> dict[str, np.ndarray]:
        was_training = self.training
        self.eval()
        generator = self.mask_generator(0, "eval")
        h, p, m, keep, losses, example = [], [], [], [], [], None
        for batch in loader:
            batch = {k: v.to(self.device) for k, v in batch.items()}
            out = self(batch, generator)
            h.append(out["h"].cpu().numpy())
            m.append(out["motions"].cpu().numpy())
            keep.append(out["keep"].cpu().numpy())
            p.append(batch["positions"][:, 1:].cpu().numpy())
            losses.append(out["pred_loss"].item() * len(batch["obs"]))
            corr = out["corr_loss"].item()
            if example is None:
                example = (batch["obs"][0, 1:].cpu().numpy(), out["pred"][0].cpu().numpy())
        self.train(was_training)
        h = np.concatenate(h)
        return {"h": h, "positions": np.concatenate(p), "motions": np.concatenate(m),
                "keep": np.concatenate(keep), "actual": example[0], "predicted": example[1],
                "pred_loss": float(np.sum(losses) / len(h)), "corr_loss": corr}

    def evaluate(self, datamodule, reference) -> tuple[dict, dict]:
        """Map states probed on their own, and read out with the probe fitted on vision states
        (the cross-modal alignment that the correspondence loss should bring)."""
        states = self.map_states(datamodule.val_dataloader())
        vision = held_out_states(self.net, "vision", reference.val_dataloader(),
                                 self.reference_prob_mask, self.mask_generator(1, "eval"),
                                 self.device)
        own, cross = (split_probe(states["h"], states["positions"]),
                      cross_probe(vision["h"], vision["positions"], states["h"], states["positions"]))
        steps = states["h"].shape[1]
        metrics = {"pred_loss": states["pred_loss"], "pred_mse": states["pred_loss"] / steps,
                   "corr_loss": states["corr_loss"], "probe_r2": own["r2"],
                   "probe_error": own["error"], "cross_modal_r2": cross["r2"],
                   "cross_modal_error": cross["error"],
                   "vision_probe_error": split_probe(vision["h"], vision["positions"])["error"]}
        return metrics, {**state_arrays("map", states), **state_arrays("vision", vision)}
