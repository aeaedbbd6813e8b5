"""Learning the external map (Section 4): Enc^map, Dec^map and the motion generator Gen^m train
on map prediction through the frozen shared LSTM, plus the correspondence loss (Eq. 5)."""
from __future__ import annotations

import functools

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from cogmap.config.checks import check_number
from cogmap.measures.alignment import sheet_alignment
from cogmap.measures.probe import cross_probe, fit_probe, flat, split_probe
from cogmap.method import Ablation, Diagnostic, Method, as_dataclass
from cogmap.method.pairs import can_dead_reckon, pair_arrival_error, state_from_pair
from cogmap.models import sample_keep_mask
from cogmap.stages.base import Stage
from cogmap.stages.held_out import Gathered
from cogmap.stages.images import log_comparison
from cogmap.stages.losses import prediction_loss, state_loss
from cogmap.stages.map_diagnostics import (MapDiagnostics, motion_r2, motion_position_r2,
                                           square_moves)
from cogmap.stages.prediction import gather_states, state_arrays, states_of

LOSSES = ("loss", "pred_loss", "corr_loss", "consistency_loss", "goal_loss", "pair_loss",
          "path_loss", "key_loss")


def consistency_loss(net: nn.Module, features: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
    """L_cons (ours): the state of each walk frame seen alone, LSTM(Enc(x_{t+1}), 0), against
    a target state h (B, T, H) there (MapStage.teacher, or the walk's own state there, the state
    that predicts x_{t+1}), summed over steps as L_pred is. The target is not moved: only the
    encoder learns, so that a single map image (navigation's goal) lands where the target puts
    that place, away from the correspondence places as well as at them. It reads no position
    and no true motion. features: (B, T, F) of x_1 .. x_T."""
    alone = net.lstm.held_state(features.flatten(0, 1), 1)[0]
    return state_loss(alone.unflatten(0, features.shape[:2]), h.detach())


def goal_loss(net: nn.Module, features: torch.Tensor, target: torch.Tensor, feed_steps: int,
              settle_steps: int) -> torch.Tensor:
    """L_goal (ours): walk frames read as navigation reads its goal, each frame's features
    (N, F) held feed_steps steps from the zero state, then run on settle_steps steps in the
    dark, against a target state (N, H) there (MapStage.dead_reckoned: where dead reckoning
    from the nearest correspondence place puts the frame), summed over the frames as L_pred
    sums over steps. The target is not moved: only the encoder learns, so that a goal's map
    frame on its own gives the state a pair's dead reckoning would, with no pair read at test
    time. It reads no position and no true motion."""
    held = net.lstm.run_on(net.lstm.held_state(features, feed_steps), settle_steps)
    return state_loss(held[None], target[None].detach())


def path_loss(net: nn.Module, h: torch.Tensor, motions: torch.Tensor, start) -> torch.Tensor:
    """L_path (ours): the walk's states h (B, T, H), which saw its map frames, against the
    states the same walk reaches in the dark from the same start: path integration alone, by
    the LSTM that learnt it from vision, along the same motions (B, T, M). Summed over steps
    as L_pred is. The dark walk is the target, not moved: a map frame should move the state
    as a place's vision would, along vision's sheet, not off it. It reads no position and no
    true motion."""
    with torch.no_grad():
        dark, _ = net.walk_lstm(h.new_zeros(*h.shape[:2], net.lstm.feature_size), motions, start)
    return state_loss(h, dark)


DISTANCE_BINS = (0.0, 2.0, 4.0, 6.0, 8.0, np.inf)


def by_distance(distance: np.ndarray, errors: dict[str, np.ndarray]) -> dict:
    """Mean errors binned by distance (room units): {from, to, count, <name>: means}."""
    out = {"from": [], "to": [], "count": [], **{name: [] for name in errors}}
    for lo, hi in zip(DISTANCE_BINS[:-1], DISTANCE_BINS[1:]):
        inside = (distance >= lo) & (distance < hi)
        if inside.any():
            out["from"].append(lo)
            out["to"].append(None if np.isinf(hi) else hi)
            out["count"].append(int(inside.sum()))
            for name, error in errors.items():
                out[name].append(float(error[inside].mean()))
    return out


class MapStage(Stage):
    def __init__(self, net: nn.Module, method: Method, trainable: list[str], prob_mask: float,
                 lr: float, lr_schedule: str = "constant", reference_prob_mask: float = 0.99,
                 ablation: Ablation = Ablation(), diagnostic: Diagnostic = Diagnostic(),
                 seed: int = 0):
        """method: the choices of the paper and ours (cogmap.method.Method: L_corr's places
        and weight, where walks start, L_pair, L_cons, L_path, how the goal error reads the
        goal). ablation (Figures 8 (b), 9): with correspondence false the stage is told nothing
        of where map and vision agree, whatever the method says (Method.told_nothing), and no
        correspondence places are recorded; reset_lstm re-initialises the shared LSTM and trains
        it with the map parts. diagnostic: research probes, not the method: motion_source
        'walk' drives the LSTM with the walk's own displacements instead of Gen^m's;
        unit_motion scales Gen^m's motions to unit length (as the robot's are);
        map_diagnostics: the final evaluation also measures how Gen^m's motions were learnt
        (cogmap.stages.map_diagnostics), at five more runs of the network on each held-out walk.
        reference_prob_mask: the held-out vision walks' mask, for the cross-modal probe."""
        method = as_dataclass(Method, method, "stage.module.method")
        ablation = as_dataclass(Ablation, ablation, "stage.module.ablation")
        diagnostic = as_dataclass(Diagnostic, diagnostic, "stage.module.diagnostic")
        reset = ["lstm"] if ablation.reset_lstm else []
        super().__init__(net, [*trainable, *reset], lr, reset=reset, seed=seed,
                         lr_schedule=lr_schedule)
        for key, value in (("prob_mask", prob_mask), ("reference_prob_mask", reference_prob_mask)):
            check_number(key, value, 0, 1)
        self.correspondence = ablation.correspondence
        self.method = method if self.correspondence else method.told_nothing()
        self.diagnostic = diagnostic
        self.prob_mask = prob_mask
        self.reference_prob_mask = reference_prob_mask
        self.val_motions: list[tuple[np.ndarray, np.ndarray]] = []
        self.corr_positions = np.zeros((0, 2), np.float32)   # the room's, once set up on it

    def setup(self, stage: str) -> None:
        datamodule = self.trainer.datamodule
        pairs = datamodule.correspondence(self.method.corr_grid)
        self.corr_positions = pairs["positions"]
        self.read_anchors(datamodule.room)
        self.register_buffer("corr_vision", torch.as_tensor(pairs["vision"]), persistent=False)
        self.register_buffer("corr_map", torch.as_tensor(pairs["map"]), persistent=False)
        # the goal error's places: the validation stream's for the per-epoch curve, the test
        # stream's for the final figure
        self.goals = {split: datamodule.goal_places(split)
                      for split in ("val", "test")}

    def told_places(self) -> np.ndarray:
        """The places (K, 2) where the stage was told that map and vision agree (none without
        correspondence)."""
        return self.corr_positions if self.correspondence else self.corr_positions[:0]

    def read_anchors(self, room) -> None:
        """The correspondence places (L_corr's) as vision and map frames: what L_pair walks
        between, and what walk_start 'from_pair' and L_cons's teachers read from."""
        self.register_correspondence(room, "anchor", self.method.corr_grid)

    def corr_pairs(self, step: int, split: str = "train") -> tuple[torch.Tensor, torch.Tensor]:
        """The correspondence pairs (vision, map) L_corr reads at this step: all of them, or
        corr_batch of them drawn from (seed, split, step) alone, as the masks are."""
        count = len(self.corr_map)
        if self.method.corr_batch is None or self.method.corr_batch >= count:
            return self.corr_vision, self.corr_map
        generator = self.mask_generator(step, split)
        chosen = torch.randperm(count, generator=generator)[:self.method.corr_batch].to(self.corr_map.device)
        return self.corr_vision[chosen], self.corr_map[chosen]

    def forward(self, batch: dict, generator: torch.Generator, motion_source: str | None = None,
                motions_leaf: bool = False, corr: tuple | None = None) -> dict:
        """motion_source (default: the stage's): 'gen' (the method: Gen^m's motions), or for
        analysis 'zero' (no motion) and 'walk' (the walk's own displacements) in their place.
        motions_leaf: Gen^m's motions are cut from Gen^m and returned as a leaf that requires
        grad, to take the loss's gradient with respect to them. corr: the correspondence pairs
        (default: those of held-out step 0)."""
        obs = batch["obs"]                                     # (B, T+1, 3, 64, 64)
        B, T = obs.shape[0], obs.shape[1] - 1
        corr_vision, corr_map = corr if corr is not None else self.corr_pairs(0, "eval")
        # One encoder call for the walk's frames and the correspondence maps, so that batch
        # normalisation treats them alike (separately, four nearly identical maps would be
        # normalised against each other only).
        f = self.net.encode("map", torch.cat([obs.flatten(0, 1), corr_map]))
        f_seq, f_corr = f[:B * (T + 1)].view(B, T + 1, -1), f[B * (T + 1):]
        # Gen^m sees every frame unmasked, f_1..f_{T+1}; its motions replace the robot's.
        motions = self.generate_motions(f_seq, obs)
        if motions_leaf:
            motions = motions.detach().requires_grad_(True)
        keep = batch.get("keep")   # a mask chosen for analysis, else one drawn as in training
        if keep is None:
            keep = sample_keep_mask(B, T, self.prob_mask, generator=generator).to(obs.device)
        source = motion_source or self.diagnostic.motion_source
        if source == "gen":
            driving = motions
        elif source == "zero":
            driving = torch.zeros_like(motions)
        else:  # "walk"
            driving = batch["motions"].to(motions.dtype)
        start = self.start_state(batch)
        out = self.net.predict_from_features("map", f_seq[:, :T] * keep[..., None].to(f.dtype),
                                             driving, start)
        h, pred = out["h"], out["pred"]
        h_map, _ = self.net.lstm.one_step_state(f_corr)
        h_vision, _ = self.net.state_of("vision", corr_vision)
        l_pred = prediction_loss(pred, obs[:, 1:])
        l_corr = F.mse_loss(h_map, h_vision)
        loss = l_pred + self.method.corr_weight * l_corr
        out = {"pred": pred, "h": h, "motions": motions, "keep": keep, "pred_loss": l_pred,
               "corr_loss": l_corr}
        own_loss = getattr(self.net.motion_generator, "own_loss", None)
        if own_loss is not None and self.training:
            # Gen^m's own loss (KeypointMotionGenerator's L_key) teaches its score alone, which
            # no other loss reaches: its weight is only Adam's scale, and 1 will do
            out["key_loss"] = own_loss(obs.flatten(0, 1))
            loss = loss + out["key_loss"]
        method = self.method
        # (dead reckoning from the pairs, read once for L_cons's teacher and L_goal's target)
        teaches = method.consistency_weight and method.consistency_target != "walk"
        reckoned = self.dead_reckoned(obs[:, 1:]) if teaches or method.goal_weight else None
        if method.consistency_weight:
            target = h if method.consistency_target == "walk" else self.teacher(reckoned)
            out["consistency_loss"] = consistency_loss(self.net, f_seq[:, 1:], target)
            loss = loss + method.consistency_weight * out["consistency_loss"]
        if method.goal_weight:
            # (drawn after the mask: the mask is the same with L_goal as without)
            chosen = torch.randperm(B * T, generator=generator)[:method.goal_batch].to(obs.device)
            out["goal_loss"] = goal_loss(self.net, f_seq[:, 1:].flatten(0, 1)[chosen],
                                         reckoned.flatten(0, 1)[chosen],
                                         method.goal_feed_steps, method.goal_settle_steps)
            loss = loss + method.goal_weight * out["goal_loss"]
        if method.path_weight:
            out["path_loss"] = path_loss(self.net, h, driving, start)
            loss = loss + method.path_weight * out["path_loss"]
        return {**out, "loss": loss}

    @torch.no_grad()
    def start_state(self, batch: dict):
        """The LSTM's state before a walk's first step: zero (None, the paper's); with walk_start
        'from_pair', where its first frame is read from the nearest correspondence place."""
        if self.method.walk_start == "from_pair":
            return state_from_pair(self.net, "map", batch["obs"][:, 0], self.anchor_vision,
                                   self.anchor_map)
        return None

    @torch.no_grad()
    def dead_reckoned(self, frames: torch.Tensor) -> torch.Tensor:
        """h (B, T, H) where dead reckoning from the nearest correspondence place puts each of
        the map frames (B, T, C, H, W): no position is read, the pairs are the only link."""
        h, _ = state_from_pair(self.net, "map", frames.flatten(0, 1), self.anchor_vision,
                               self.anchor_map)
        return h.unflatten(0, frames.shape[:2])

    @torch.no_grad()
    def teacher(self, reckoned: torch.Tensor) -> torch.Tensor:
        """L_cons's target h (B, T, H) for map frames whose dead-reckoned states (B, T, H) are
        `reckoned` (dead_reckoned), read from the correspondence places alone: 'from_pair',
        that state; 'vision_from_pair', the one-step state of the vision frame that state
        predicts, the state a vision frame seen once gives there, as navigation's start is."""
        if self.method.consistency_target == "from_pair":
            return reckoned
        seen = self.net.decode("vision", reckoned.flatten(0, 1))
        return self.net.state_of("vision", seen)[0].unflatten(0, reckoned.shape[:2])

    def generate_motions(self, f_seq: torch.Tensor, frames: torch.Tensor) -> torch.Tensor:
        """Gen^m's motions for a walk: its unmasked features (B, T + 1, F) and frames."""
        motions = self.net.generate_motions(f_seq, frames)
        if self.diagnostic.unit_motion:
            motions = motions / motions.norm(dim=-1, keepdim=True).clamp_min(1e-6)
        return motions

    def training_step(self, batch, batch_idx):
        # (the pairs from the mask generator's "corr" stream: drawing them leaves the masks alone)
        out = self(batch, self.mask_generator(self.global_step),
                   corr=self.corr_pairs(self.global_step, "corr"))
        if self.method.pair_weight:
            out["pair_loss"] = self.pair_loss(self.global_step)
            out["loss"] = out["loss"] + self.method.pair_weight * out["pair_loss"]
        self.log_losses("train", {k: out[k] for k in LOSSES if k in out}, len(batch["obs"]))
        return out["loss"]

    def pair_loss(self, step: int = 0) -> torch.Tensor:
        """L_pair (ours): Gen^m's motion from one correspondence place's map frame to another's,
        cut into steps no longer than a unit and integrated by the frozen LSTM from the first
        place's vision state, should arrive where the second place's vision state, run on as
        long, stands. The LSTM learnt from vision how a motion moves its state, so this tells
        Gen^m which way and how far on the map is which way and how far in the room, from the
        pairs alone (no position is read). The motions are Gen^m's in eval mode, as it moves
        along walks. With pair_batch, the step's draw of the pairs."""
        pairs = self.pair_indices(len(self.anchor_map), self.method.pair_batch, step, "pair")
        return pair_arrival_error(self.net, "map", self.anchor_vision, self.anchor_map, 1.0, pairs)

    def validation_step(self, batch, batch_idx):
        out = self(batch, self.mask_generator(batch_idx, "val"))
        self.log_losses("val", {k: out[k] for k in LOSSES if k in out}, len(batch["obs"]))
        self.collect_val_states(out["h"], batch["positions"][:, 1:])
        self.val_motions.append((out["motions"].detach().float().cpu().numpy(),
                                 square_moves(batch).detach().float().cpu().numpy()))
        if batch_idx == 0 and self.logger is not None:
            log_comparison(self.logger, "predictions/map", batch["obs"][0, 1:], out["pred"][0],
                           self.current_epoch)

    def on_validation_epoch_end(self) -> None:
        """Besides the probe: are Gen^m's motions the walk's (up to a linear change of axes), and
        does a one-step map state mean the place its vision means? Both have to come before
        map states can line up with vision states along whole walks."""
        super().on_validation_epoch_end()
        if self.val_motions:
            generated = np.concatenate([g for g, _ in self.val_motions]).reshape(-1, 2)
            actual = np.concatenate([a for _, a in self.val_motions]).reshape(-1, 2)
            self.log("val/motion_r2", motion_r2(generated, actual))
            self.val_motions.clear()
        self.log("val/goal_error", self.goal_alignment("val")["goal_error"])

    @torch.no_grad()
    def goal_alignment(self, split: str = "test", probe=None) -> dict[str, float]:
        """The split's goal places p (none of them a correspondence place) read, as navigation
        reads its goal, from the map frame's own state h = LSTM(Enc(x_p), 0) (the frame held
        method's goal_feed_steps steps, then run on goal_settle_steps steps), and from dead
        reckoning from the nearest correspondence place (cogmap.method.pairs.state_from_pair): each read out by `probe`, one fitted on vision states (the
        report's: on vision's walks; None: on vision's one-step states at these places). Their
        mean errors, and each route's error by the goal's distance to the nearest place the
        stage was told of (dead reckoning where `can_dead_reckon`)."""
        places = self.goals[split]
        as_tensor = functools.partial(torch.as_tensor, device=self.device)
        frames = as_tensor(places["map"])
        numpy = lambda h: h.float().cpu().numpy()
        if probe is None:
            probe = fit_probe(numpy(self.net.state_of("vision", as_tensor(places["vision"]))[0]),
                              places["positions"])
        feed, settle = self.method.goal_feed_steps, self.method.goal_settle_steps
        own = numpy(self.net.settled_state("map", frames, feed, settle))
        error = lambda h: np.linalg.norm(probe.predict(h) - places["positions"], axis=1)
        out = {"goal_error": float(error(own).mean()), "goal_feed_steps": feed,
               "goal_settle_steps": settle}
        if not len(self.told_places()) or not can_dead_reckon(self.net, len(self.anchor_map)):
            return out
        reckoned = numpy(state_from_pair(self.net, "map", frames, self.anchor_vision,
                                         self.anchor_map)[0])
        out["goal_error_from_pair"] = float(error(reckoned).mean())
        if split == "test":
            distance = np.linalg.norm(places["positions"][:, None] - self.told_places()[None],
                                      axis=-1).min(axis=1)
            out["goal_error_by_distance"] = by_distance(distance, {
                "own_state": error(own), "from_pair": error(reckoned)})
        return out

    def configure_callbacks(self):
        # (the trainer of the final evaluation gets it too; only its test hooks do anything)
        return [MapDiagnostics()] if self.diagnostic.map_diagnostics else []

    # The final evaluation: the reference vision walks (dataloader 0), then the map walks.
    def on_test_epoch_start(self) -> None:
        self.check_reference()
        self.vision = Gathered(self.mask_generator(1, "eval"))
        self.walks = Gathered(self.mask_generator(0, "eval"))

    def test_step(self, batch, batch_idx, dataloader_idx=0):
        if dataloader_idx == self.REFERENCE:
            gather_states(self.net, "vision", batch, self.reference_prob_mask, self.vision)
            return
        out = self(batch, self.walks.generator)
        self.walks.add(h=out["h"], motions=out["motions"], actual_motions=square_moves(batch),
                       keep=out["keep"], positions=batch["positions"][:, 1:])
        self.walks.add_loss(out["pred_loss"], len(batch["obs"]))
        self.walks.corr_loss = out["corr_loss"].item()   # the same pairs for every batch
        self.walks.show(batch["obs"][0, 1:], out["pred"][0])

    def results(self) -> tuple[dict, dict]:
        """Map states probed on their own, and read out with the probe fitted on vision states
        (the cross-modal alignment that the correspondence loss should bring); with
        diagnostics, MapDiagnostics' figures too."""
        walks, vision = self.walks, states_of(self.vision)
        states = {"h": walks.cat("h"), "positions": walks.cat("positions"),
                  "motions": walks.cat("motions"), "keep": walks.cat("keep"),
                  "actual": walks.example[0], "predicted": walks.example[1]}
        own, cross = (split_probe(states["h"], states["positions"]),
                      cross_probe(vision["h"], vision["positions"], states["h"], states["positions"]))
        steps = states["h"].shape[1]
        generated = flat(states["motions"])
        figures = {
            **self.goal_alignment("test", fit_probe(flat(vision["h"]), flat(vision["positions"]))),
            "corr_places": len(self.told_places()),
            "motion_r2": motion_r2(generated, flat(walks.cat("actual_motions"))),
            "motion_position_r2": motion_position_r2(generated, flat(states["positions"])),
            "pred_loss": walks.mean_loss(), "pred_mse": walks.mean_loss() / steps,
            "corr_loss": walks.corr_loss, "probe_r2": own["r2"], "probe_error": own["error"],
            "cross_modal_r2": cross["r2"], "cross_modal_error": cross["error"],
            **sheet_alignment(vision["h"], vision["positions"], states["h"], states["positions"]),
            "vision_probe_error": split_probe(vision["h"], vision["positions"])["error"]}
        arrays = {**state_arrays("map", states), **state_arrays("vision", vision),
                  "corr_positions": self.told_places()}
        for callback in self.trainer.callbacks:
            if isinstance(callback, MapDiagnostics):
                figures.update(callback.figures)
        return figures, arrays

