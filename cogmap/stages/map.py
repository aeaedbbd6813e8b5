"""Learning the external map (Section 4): Enc^map, Dec^map and the motion generator Gen^m train
on map prediction through the frozen shared LSTM, plus the correspondence loss (Eq. 5)."""
from __future__ import annotations

import functools

import numpy as np
import torch
import torch.nn.functional as F
from sklearn.linear_model import LinearRegression
from torch import nn

from cogmap.measures.alignment import sheet_alignment
from cogmap.measures.probe import cross_probe, fit_probe, flat, split_probe
from cogmap.models import sample_keep_mask
from cogmap.stages.base import Stage, check_at_least, check_choice, check_number
from cogmap.stages.held_out import Gathered
from cogmap.stages.images import log_comparison
from cogmap.stages.losses import prediction_loss, state_loss
from cogmap.stages.map_diagnostics import (MapDiagnostics, motion_r2, motion_position_r2,
                                           square_moves)
from cogmap.stages.prediction import gather_states, state_arrays, states_of

MOTION_SOURCES = ("gen", "zero", "walk")
CONSISTENCY_TARGETS = ("walk", "from_pair", "vision_from_pair")
WALK_STARTS = ("zero", "from_pair")
LOSSES = ("loss", "pred_loss", "corr_loss", "consistency_loss", "pair_loss", "path_loss")


def consistency_loss(net: nn.Module, features: torch.Tensor, h: torch.Tensor,
                     feed_steps: int = 1) -> torch.Tensor:
    """L_cons (ours): the state of each walk frame seen alone, LSTM(Enc(x_{t+1}), 0) (held for
    `feed_steps` steps with zero motion, as navigation reads its goal), against the state h_t
    the walk reached there (the state that predicts x_{t+1}), summed over steps as L_pred is.
    The walk's states are the target, not moved: only the encoder learns, so that a single map
    image (navigation's goal) lands where path integration along the map put that place, away
    from the correspondence places as well as at them. It reads no position and no true
    motion. features: (B, T, F) of x_1 .. x_T; h: (B, T, H)."""
    alone = net.lstm.held_state(features.flatten(0, 1), feed_steps)[0]
    return state_loss(alone.unflatten(0, features.shape[:2]), h.detach())


def path_loss(net: nn.Module, h: torch.Tensor, motions: torch.Tensor, start) -> torch.Tensor:
    """L_path (ours): the walk's states h (B, T, H), which saw its map frames, against the
    states the same walk reaches in the dark from the same start: path integration alone, by
    the LSTM that learnt it from vision, along the same motions (B, T, M). Summed over steps
    as L_pred is. The dark walk is the target, not moved: a map frame should move the state
    as a place's vision would, along vision's sheet, not off it. It reads no position and no
    true motion."""
    with torch.no_grad():
        dark, _ = net.lstm(h.new_zeros(*h.shape[:2], net.lstm.feature_size), motions, start)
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
    def __init__(self, net: nn.Module, trainable: list[str], prob_mask: float, lr: float,
                 corr_weight: float = 1.0, reset_lstm: bool = False,
                 reference_prob_mask: float = 0.99, goal_places: int = 400, seed: int = 0,
                 motion_source: str = "gen", unit_motion: bool = False,
                 corr_grid: int | None = None, corr_batch: int | None = None,
                 diagnostics: bool = False, lr_schedule: str = "constant",
                 consistency_weight: float = 0.0, corr_scale: float = 1.0,
                 pair_weight: float = 0.0, consistency_feed_steps: int = 1,
                 walk_start: str = "zero", pair_gain: bool = False, path_weight: float = 0.0,
                 pair_batch: int | None = None, constant_lr_parts: list[str] = (),
                 correspondence: bool = True, consistency_target: str = "walk",
                 goal_feed_steps: int = 1, goal_settle_steps: int = 0):
        """correspondence False (Figure 8 (b)): the stage is told nothing of where map and vision
        agree, whatever the other arguments say: no L_corr, no L_pair, no pairs' gain, walks from
        the zero state, L_cons toward the walk's own states, and no correspondence places
        recorded. corr_grid n puts L_corr on an n x n
        grid of places instead of the paper's 4 pairs; corr_batch k: each step's L_corr reads k of
        the pairs, drawn anew every step (None: all). motion_source and unit_motion are research
        probes, not the method: 'walk' drives the LSTM with the walk's own displacements instead of
        Gen^m's; unit_motion scales Gen^m's motions to unit length (as the robot's are).
        diagnostics: the final evaluation also measures how Gen^m's motions were learnt
        (cogmap.stages.map_diagnostics), at five more runs of the network on each held-out walk.
        consistency_weight: the weight of L_cons, which pulls the one-step state of each walk frame
        (its frame held consistency_feed_steps steps) onto the state the walk reached there
        (`consistency_loss`; 0: the paper's losses only). walk_start: the LSTM's state before a
        walk's first step, 'zero' (the paper's) or 'from_pair': where the walk's first map frame is
        read from the nearest correspondence place (CogMap.state_from_pair), so that the walk runs
        on vision's sheet from its first step. corr_scale multiplies L_corr's weight
        (corr_weight): the paper's weight leaves four pairs a loss hundreds of times smaller than
        L_pred's. pair_weight: the weight of L_pair (`pair_loss`; 0: none). pair_gain: Gen^m's
        motions, wherever they move the LSTM (walks, their start, L_pair), scaled by the gain at
        which walks between the pairs arrive best (CogMap.pair_gain), read again before every step
        from the pairs alone (False: Gen^m's motions as they are). path_weight: the weight of L_path
        (`path_loss`; 0: none). pair_batch k: L_pair walks k of the ordered pairs of places, drawn
        anew every step, and the gain is read on k drawn once (None: every pair).
        consistency_target: what L_cons pulls each walk frame's state onto: 'walk', the state
        the walk reached there; 'from_pair', where dead reckoning from the nearest
        correspondence place puts that frame (CogMap.state_from_pair); 'vision_from_pair', the
        one-step state of the vision frame predicted there (`teacher`): teachers that need no
        position, so that the frame's own state, the goal's at test time, lands there.
        goal_feed_steps, goal_settle_steps: the goal's map frame held goal_feed_steps steps, then
        run on goal_settle_steps steps without input, as navigation forms its goal state, for
        the goal error (1 and 0: the paper's one-step state)."""
        super().__init__(net, [*trainable, "lstm"] if reset_lstm else list(trainable), lr,
                         reset=["lstm"] if reset_lstm else [], seed=seed, lr_schedule=lr_schedule,
                         constant_lr_parts=constant_lr_parts)
        check_choice("motion_source", motion_source, MOTION_SOURCES)
        for key, value, hi in (("prob_mask", prob_mask, 1), ("reference_prob_mask",
                                                             reference_prob_mask, 1),
                               ("corr_weight", corr_weight, None), ("corr_scale", corr_scale, None),
                               ("consistency_weight", consistency_weight, None),
                               ("pair_weight", pair_weight, None), ("path_weight", path_weight, None)):
            check_number(key, value, 0, hi)
        check_at_least("corr_grid", corr_grid, 2)
        check_at_least("goal_places", goal_places, 2)
        check_at_least("corr_batch", corr_batch, 1)
        check_at_least("pair_batch", pair_batch, 1)
        check_choice("walk_start", walk_start, WALK_STARTS)
        check_choice("consistency_target", consistency_target, CONSISTENCY_TARGETS)
        check_at_least("consistency_feed_steps", consistency_feed_steps, 1)
        self.consistency_target = consistency_target
        check_at_least("goal_feed_steps", goal_feed_steps, 1)
        check_at_least("goal_settle_steps", goal_settle_steps, 0)
        self.goal_feed_steps, self.goal_settle_steps = goal_feed_steps, goal_settle_steps
        self.correspondence = bool(correspondence)
        if not self.correspondence:
            corr_weight, pair_weight, pair_gain, walk_start = 0.0, 0.0, False, "zero"
            self.consistency_target = "walk"   # a teacher read from the pairs is theirs too
        self.walk_start = walk_start
        self.prob_mask = prob_mask
        self.corr_weight = corr_weight
        self.consistency_weight = consistency_weight
        self.consistency_feed_steps = consistency_feed_steps
        self.corr_scale = corr_scale
        self.pair_weight = pair_weight
        self.pair_gain = pair_gain
        self.pair_batch = pair_batch
        self.gain = 1.0
        self.path_weight = path_weight
        self.reference_prob_mask = reference_prob_mask
        self.goal_places = goal_places
        self.motion_source = motion_source
        self.unit_motion = unit_motion
        self.corr_grid = corr_grid
        self.corr_batch = corr_batch
        self.diagnostics = diagnostics
        self.val_motions: list[tuple[np.ndarray, np.ndarray]] = []
        self.corr_positions = np.zeros((0, 2), np.float32)   # the room's, once set up on it

    def setup(self, stage: str) -> None:
        datamodule = self.trainer.datamodule
        pairs = datamodule.correspondence(self.corr_grid)
        self.corr_positions = pairs["positions"]
        self.read_anchors(datamodule.room)
        self.register_buffer("corr_vision", torch.as_tensor(pairs["vision"]), persistent=False)
        self.register_buffer("corr_map", torch.as_tensor(pairs["map"]), persistent=False)
        # the goal error's places: the validation stream's for the per-epoch curve, the test
        # stream's for the final figure
        self.goals = {split: datamodule.goal_places(self.goal_places, split)
                      for split in ("val", "test")}

    def told_places(self) -> np.ndarray:
        """The places (K, 2) where the stage was told that map and vision agree (none without
        correspondence)."""
        return self.corr_positions if self.correspondence else self.corr_positions[:0]

    def read_anchors(self, room) -> None:
        """The correspondence places (L_corr's) as vision and map frames: where anchored walks
        start, what L_pair walks between, and what walk_start 'from_pair' reads from; with
        pair_gain, Gen^m's scale read from them."""
        self.register_correspondence(room, "anchor", self.corr_grid)
        self.read_gain()

    def corr_pairs(self, step: int, split: str = "train") -> tuple[torch.Tensor, torch.Tensor]:
        """The correspondence pairs (vision, map) L_corr reads at this step: all of them, or
        corr_batch of them drawn from (seed, split, step) alone, as the masks are."""
        count = len(self.corr_map)
        if self.corr_batch is None or self.corr_batch >= count:
            return self.corr_vision, self.corr_map
        generator = self.mask_generator(step, split)
        chosen = torch.randperm(count, generator=generator)[:self.corr_batch].to(self.corr_map.device)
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
        source = motion_source or self.motion_source
        if source == "gen":
            driving = self.gain * motions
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
        loss = l_pred + self.corr_weight * self.corr_scale * l_corr
        out = {"pred": pred, "h": h, "motions": motions, "keep": keep, "pred_loss": l_pred,
               "corr_loss": l_corr}
        if self.consistency_weight:
            target = h if self.consistency_target == "walk" else self.teacher(obs[:, 1:])
            out["consistency_loss"] = consistency_loss(self.net, f_seq[:, 1:], target,
                                                        self.consistency_feed_steps)
            loss = loss + self.consistency_weight * out["consistency_loss"]
        if self.path_weight:
            out["path_loss"] = path_loss(self.net, h, driving, start)
            loss = loss + self.path_weight * out["path_loss"]
        return {**out, "loss": loss}

    @torch.no_grad()
    def start_state(self, batch: dict):
        """The LSTM's state before a walk's first step: zero (the paper's); with walk_start
        'from_pair', its first frame read from the nearest correspondence place; or for a walk
        that starts at a correspondence place (its `anchor`), the one-step vision state there,
        so that the pair grounds the whole walk the frozen LSTM integrates from it. None: zero."""
        if self.walk_start == "from_pair":
            return self.net.state_from_pair("map", batch["obs"][:, 0], self.anchor_vision,
                                            self.anchor_map, self.gain)
        anchor = batch.get("anchor")
        if anchor is None or not (anchor >= 0).any():
            return None
        anchor = anchor.view(-1)
        h, c = self.net.state_of("vision", self.anchor_vision[anchor.clamp_min(0)])
        given = (anchor >= 0)[:, None].to(h.dtype)
        return h * given, c * given

    @torch.no_grad()
    def dead_reckoned(self, frames: torch.Tensor) -> torch.Tensor:
        """h (B, T, H) where dead reckoning from the nearest correspondence place puts each of
        the map frames (B, T, C, H, W): no position is read, the pairs are the only link."""
        h, _ = self.net.state_from_pair("map", frames.flatten(0, 1), self.anchor_vision,
                                        self.anchor_map, self.gain)
        return h.unflatten(0, frames.shape[:2])

    @torch.no_grad()
    def teacher(self, frames: torch.Tensor) -> torch.Tensor:
        """L_cons's target h (B, T, H) for the map frames (B, T, C, H, W), read from the
        correspondence places alone: 'from_pair', the state dead reckoning puts there;
        'vision_from_pair', the one-step state of the vision frame that state predicts, the
        state a vision frame seen once gives there, as navigation's start is."""
        reckoned = self.dead_reckoned(frames)
        if self.consistency_target == "from_pair":
            return reckoned
        seen = self.net.decode("vision", reckoned.flatten(0, 1))
        return self.net.state_of("vision", seen)[0].unflatten(0, reckoned.shape[:2])

    def generate_motions(self, f_seq: torch.Tensor, frames: torch.Tensor) -> torch.Tensor:
        """Gen^m's motions for a walk: its unmasked features (B, T + 1, F) and frames."""
        motions = self.net.generate_motions(f_seq, frames)
        if self.unit_motion:
            motions = motions / motions.norm(dim=-1, keepdim=True).clamp_min(1e-6)
        return motions

    def read_gain(self) -> None:
        """With pair_gain, Gen^m's scale read from the pairs as it now stands."""
        if self.pair_gain:
            pairs = self.pair_indices(len(self.anchor_map), self.pair_batch)
            self.gain = self.net.pair_gain("map", self.anchor_vision, self.anchor_map, pairs=pairs)

    def on_train_batch_start(self, batch, batch_idx) -> None:
        self.read_gain()

    def on_validation_epoch_start(self) -> None:
        self.read_gain()

    def training_step(self, batch, batch_idx):
        # (the pairs from the mask generator's "corr" stream: drawing them leaves the masks alone)
        out = self(batch, self.mask_generator(self.global_step),
                   corr=self.corr_pairs(self.global_step, "corr"))
        if self.pair_weight:
            out["pair_loss"] = self.pair_loss(self.global_step)
            out["loss"] = out["loss"] + self.pair_weight * out["pair_loss"]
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
        pairs = self.pair_indices(len(self.anchor_map), self.pair_batch, step, "pair")
        return self.net.pair_arrival_error("map", self.anchor_vision, self.anchor_map, self.gain,
                                           pairs)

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
        goal_feed_steps steps, then run on goal_settle_steps steps), and from dead reckoning from the nearest correspondence place
        (CogMap.state_from_pair): each read out by `probe`, one fitted on vision states (the
        report's: on vision's walks; None: on vision's one-step states at these places). Their
        mean errors, and each route's error by the goal's distance to the nearest place the
        stage was told of."""
        places = self.goals[split]
        as_tensor = functools.partial(torch.as_tensor, device=self.device)
        frames = as_tensor(places["map"])
        numpy = lambda h: h.float().cpu().numpy()
        if probe is None:
            probe = fit_probe(numpy(self.net.state_of("vision", as_tensor(places["vision"]))[0]),
                              places["positions"])
        own = numpy(self.net.settled_state("map", frames, self.goal_feed_steps,
                                           self.goal_settle_steps))
        error = lambda h: np.linalg.norm(probe.predict(h) - places["positions"], axis=1)
        out = {"goal_error": float(error(own).mean()), "goal_feed_steps": self.goal_feed_steps,
               "goal_settle_steps": self.goal_settle_steps}
        if not len(self.told_places()):
            return out
        reckoned = numpy(self.net.state_from_pair("map", frames, self.anchor_vision,
                                                  self.anchor_map, self.gain)[0])
        out["goal_error_from_pair"] = float(error(reckoned).mean())
        if split == "test":
            distance = np.linalg.norm(places["positions"][:, None] - self.told_places()[None],
                                      axis=-1).min(axis=1)
            out["goal_error_by_distance"] = by_distance(distance, {
                "own_state": error(own), "from_pair": error(reckoned)})
        return out

    def configure_callbacks(self):
        # (the trainer of the final evaluation gets it too; only its test hooks do anything)
        return [MapDiagnostics()] if self.diagnostics else []

    # The final evaluation: the reference vision walks (dataloader 0), then the map walks.
    def on_test_epoch_start(self) -> None:
        self.check_reference()
        self.read_gain()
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
            "pair_gain": self.gain,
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

