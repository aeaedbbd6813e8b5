"""Navigation by reading the map (Section 5): Gen^nav learns, by internal simulation alone, the
motions that take the shared LSTM's state from the start (vision) to the goal (map). The test
then executes those motions with the robot in the simulated room."""
from __future__ import annotations

import numpy as np
import torch
from torch import nn
from torch.utils.data import default_collate

from cogmap.config.checks import check_at_least
from cogmap.measures.navigation import navigation_baselines, standard_error
from cogmap.measures.probe import fit_probe, split_probe
from cogmap.measures.steering import probe_steering
from cogmap.method import Ablation, Diagnostic, Method, as_dataclass
from cogmap.method.pairs import pair_gain, state_from_pair
from cogmap.stages.base import Stage
from cogmap.stages.held_out import Gathered
from cogmap.stages.losses import state_loss
from cogmap.stages.prediction import gather_states, states_of
from cogmap.stages.room_test import RoomTest
from cogmap.stages.route_trials import RouteTrials




class NavigateStage(Stage):
    def __init__(self, net: nn.Module, method: Method, trainable: list[str], steps: int,
                 lr: float, lr_schedule: str = "constant", room_test: RoomTest = RoomTest(),
                 ablation: Ablation = Ablation(), diagnostic: Diagnostic = Diagnostic(),
                 seed: int = 0):
        """steps: T_nav. method: how the goal map becomes the goal state (cogmap.method.Method):
        goal_route 'held', the goal map frame seen goal_feed_steps steps (1: the paper's
        one-step state), or 'from_pair', read from the nearest of the correspondence places
        (corr_grid's: the room's four pairs, or an n x n grid) as a walk in the dark along
        Gen^m's motion from there (cogmap.method.pairs.state_from_pair), that motion scaled by
        the gain at which walks between the pairs arrive best with pair_gain (read on
        pair_batch of the ordered pairs, one fixed draw; None: every pair); then run on
        goal_settle_steps steps without input (`settle`). ablation: with correspondence false
        (Figure 8 (b), the map stage told nothing of the places) no goal is read from them
        (Method.told_nothing). diagnostic.goal_source 'vision' is a probe, not the method: the
        goal state from the robot's own vision at the goal instead of the map, which takes the
        map stage out of the picture. room_test: the controllers the test sets beside Gen^nav
        (cogmap.stages.room_test)."""
        method = as_dataclass(Method, method, "stage.module.method")
        ablation = as_dataclass(Ablation, ablation, "stage.module.ablation")
        diagnostic = as_dataclass(Diagnostic, diagnostic, "stage.module.diagnostic")
        room_test = as_dataclass(RoomTest, room_test, "stage.module.room_test")
        super().__init__(net, trainable, lr, seed=seed, lr_schedule=lr_schedule)
        check_at_least("steps", steps, 1)
        self.method = method if ablation.correspondence else method.told_nothing()
        self.goal_source = diagnostic.goal_source
        self.room_test = room_test
        self.steps = steps
        self.gain = 1.0

    def setup(self, stage: str) -> None:
        self.read_pairs(self.trainer.datamodule.room)
        if stage == "fit":
            self.read_endpoints(self.trainer.datamodule)

    def read_pairs(self, room) -> None:
        """The correspondence places as vision and map frames (goal_route 'from_pair')."""
        self.register_correspondence(room, "pair", self.method.corr_grid)
        if self.method.pair_gain and self.method.goal_route == "from_pair":
            pairs = self.pair_indices(len(self.pair_map), self.method.pair_batch)
            self.gain = pair_gain(self.net, "map", self.pair_vision, self.pair_map, pairs=pairs)

    def goal_input(self, batch: dict) -> torch.Tensor:
        """What the goal state is computed from: the batch's goal map, or the robot's vision
        rendered at the goal (a few frames per batch: cheaper than storing them)."""
        if self.goal_source == "map":
            return batch["goal_map"]
        room = self.trainer.datamodule.room
        goal = room.vision(batch["goal"].cpu().numpy())
        return torch.as_tensor(goal, device=batch["goal"].device)

    def forward(self, start_vision: torch.Tensor, goal_input: torch.Tensor,
                navigator: nn.Module | None = None) -> dict:
        """Internal simulation (Eqs. 6, 7 and Figure 10): vision only at step 0, then the
        LSTM runs on masked (zero) features and the generated motions (of Gen^nav, or of
        `navigator` for analysis)."""
        return self.simulate(*self.endpoint_states(start_vision, goal_input), navigator)

    @torch.no_grad()   # start and goal states come from frozen parts
    def endpoint_states(self, start_vision: torch.Tensor, goal_input: torch.Tensor):
        """The start state (h, c) and the goal state h_goal of each pair."""
        return self.start_state(start_vision), self.goal_state(goal_input)

    def simulate(self, start, goal: torch.Tensor, navigator: nn.Module | None = None) -> dict:
        """The internal simulation from start (h, c) toward goal h_goal, and L_nav."""
        out = self.net.navigate(goal, start, self.steps, navigator)
        return {**out, "start_h": start[0], "goal_h": goal, "loss": state_loss(out["h"], goal)}

    def start_state(self, start_vision: torch.Tensor):
        """The state (h, c) the internal simulation starts from: the start's vision frames seen
        start_feed_steps steps (zero motion, from zeros), then run on start_settle_steps steps
        without input; the paper's is the one-step state (Eq. 5, feed 1, settle 0)."""
        return self.net.settled("vision", start_vision, self.method.start_feed_steps,
                                self.method.start_settle_steps)

    def goal_state(self, goal_input: torch.Tensor) -> torch.Tensor:
        """h_goal (N, H) from the goal's map frames (or vision frames, goal_source 'vision')."""
        return self.settle(self.place_state(goal_input))

    def place_state(self, goal_input: torch.Tensor):
        """The state (h, c) that the goal's frames evoke, before it settles: where the goal
        state comes from, and where a walk imagined from the goal's place starts."""
        if self.dead_reckons_goal():
            return state_from_pair(self.net, "map", goal_input, self.pair_vision, self.pair_map,
                                   self.gain)
        return self.net.held_state(self.goal_source, goal_input, self.method.goal_feed_steps)

    def settle(self, state) -> torch.Tensor:
        """The goal state h_goal. The paper's is the one-step state (Eq. 5), fresh from an
        input, while the states it is compared with have run on without input for up to T_nav
        steps: states that differ from it in more than place. Run on for goal_settle_steps
        masked steps with zero motion (the place stays, the rest settles as the simulation's
        states do), the goal is compared like with like. A goal dead-reckoned from a pair has
        run on in the dark already: it is not run on again."""
        if self.dead_reckons_goal():
            return state[0]
        return self.net.lstm.run_on(state, self.method.goal_settle_steps)

    def dead_reckons_goal(self) -> bool:
        """Whether the goal state is dead-reckoned from a correspondence place (goal_route
        'from_pair', the goal read from its map frame)."""
        return self.method.goal_route == "from_pair" and self.goal_source == "map"

    def read_endpoints(self, data) -> None:
        """Buffers {split}_start_h, {split}_start_c and {split}_goal_h: endpoint_states of
        every training and validation pair, computed once as the stage is set up to fit. They
        come from frozen parts (those with batch norm in eval mode), so a pair's are the same at
        every epoch; the steps read them by the pair's index. (A buffer goes to the device with
        the module.)"""
        for split in ("train", "val"):
            dataset = data.dataset(split)
            self.keep_endpoints(split, [dataset[i] for i in range(len(dataset))])

    def keep_endpoints(self, split: str, items: list[dict]) -> None:
        """The buffers of read_endpoints for one split, given as its items in index order."""
        (h, c), goal = self.split_endpoints(items)
        for name, value in (("start_h", h), ("start_c", c), ("goal_h", goal)):
            self.register_buffer(f"{split}_{name}", value, persistent=False)

    def split_endpoints(self, items: list[dict], chunk: int = 250):
        """endpoint_states of pairs given as a dataset's items, in chunks (the frames of a whole
        split at once would be a large tensor at the paper's sizes)."""
        starts, goals = [], []
        for first in range(0, len(items), chunk):
            batch = {k: v.to(self.device)
                     for k, v in default_collate(items[first:first + chunk]).items()}
            start, goal = self.endpoint_states(batch["start_vision"], self.goal_input(batch))
            starts.append(start)
            goals.append(goal)
        return ((torch.cat([s[0] for s in starts]), torch.cat([s[1] for s in starts])),
                torch.cat(goals))

    def simulate_pairs(self, batch: dict, split: str) -> dict:
        """The internal simulation of a training or validation batch, from its pairs' states
        read as the stage was set up (read_endpoints)."""
        index = batch["index"].to(self.device)
        start = (getattr(self, f"{split}_start_h")[index], getattr(self, f"{split}_start_c")[index])
        return self.simulate(start, getattr(self, f"{split}_goal_h")[index])

    def training_step(self, batch, batch_idx):
        out = self.simulate_pairs(batch, "train")
        self.log_losses("train", {"loss": out["loss"]}, len(batch["start"]))
        return out["loss"]

    def validation_step(self, batch, batch_idx):
        out = self.simulate_pairs(batch, "val")
        self.log_losses("val", {"loss": out["loss"]}, len(batch["start"]))
        # and the test's own measure, per epoch: the motions executed in the room, the final
        # distance to the goal in room units
        path = execute(self.trainer.datamodule.room, batch["start"].float().cpu().numpy(),
                       out["motions"].detach().float().cpu().numpy())
        error = np.linalg.norm(path[:, -1] - batch["goal"].float().cpu().numpy(), axis=1)
        self.log("val/error", float(error.mean()), batch_size=len(error))

    # The final evaluation: the reference vision walks (dataloader 0), then the held-out pairs,
    # each navigated by the trained Gen^nav and by the probe-steered reference controller.
    def on_test_epoch_start(self) -> None:
        self.check_reference()
        self.vision = Gathered(self.mask_generator(1, "eval"))
        self.trained, self.steered, self.steering = Gathered(), Gathered(), None

    def test_step(self, batch, batch_idx, dataloader_idx=0):
        if dataloader_idx == self.REFERENCE:
            gather_states(self.net, "vision", batch, self.room_test.reference_prob_mask,
                          self.vision)
            return
        if self.steering is None:  # every reference walk has been read
            self.steering = self.steering_by_probe(states_of(self.vision))
        self.trial(batch, None, self.trained)
        self.trial(batch, self.steering, self.steered)

    def trial(self, batch: dict, navigator: nn.Module | None, gathered: Gathered) -> None:
        """Internal simulation on a batch of pairs: states, motions, starts, goals, L_nav."""
        out = self(batch["start_vision"], self.goal_input(batch), navigator)
        gathered.add(h=out["h"], motions=out["motions"], start=batch["start"], goal=batch["goal"],
                     start_h=out["start_h"], goal_h=out["goal_h"])
        gathered.add_loss(out["loss"], len(batch["start"]))

    def steering_by_probe(self, vision: dict[str, np.ndarray]) -> nn.Module:
        """A Gen^nav that steers by the vision probe (fitted on held-out vision walks, masked as
        in pretraining), to set beside the trained one."""
        probe = fit_probe(vision["h"], vision["positions"])
        return probe_steering(probe.coef_, self.room_test.steering_gain).to(self.device)

    def results(self) -> tuple[dict, dict]:
        """The paper's test: the robot starts at the start in the room and executes the
        generated motions (the walls stop it); the error is its final distance to the goal. Then
        L_nav and error in the room of the probe-steered reference controller."""
        room = self.trainer.datamodule.room
        run = {k: self.trained.cat(k)
               for k in ("h", "motions", "start", "goal", "start_h", "goal_h")}
        path = execute(room, run["start"], run["motions"])
        error = np.linalg.norm(path[:, -1] - run["goal"], axis=1)
        probe = split_probe(run["h"], path[:, 1:])
        steered = execute(room, self.steered.cat("start"), self.steered.cat("motions"))
        steered_error = np.linalg.norm(steered[:, -1] - self.steered.cat("goal"), axis=1)
        figures = {
            "nav_loss": self.trained.total / self.trained.walks,
            "n_pairs": len(error), "error_mean": float(error.mean()),
            "error_std": float(error.std()), "error_sem": standard_error(error),
            "error_median": float(np.median(error)),
            "start_distance_mean": float(np.linalg.norm(run["start"] - run["goal"], axis=1).mean()),
            **{f"within_{r}": float((error <= r).mean()) for r in (1, 2, 3)},
            "probe_r2": probe["r2"], "probe_error": probe["error"], "pair_gain": self.gain,
            **navigation_baselines(room, run["start"], run["goal"], self.steps),
            "steered_nav_loss": self.steered.total / self.steered.walks,
            "steered_error_mean": float(steered_error.mean()),
            "steered_error_std": float(steered_error.std())}
        arrays = {"nav_h": run["h"], "nav_path": path, "nav_goal": run["goal"],
                  "nav_motions": run["motions"], "nav_error": error, "nav_start_h": run["start_h"],
                  "nav_goal_h": run["goal_h"]}
        if len(room.inner_segments) and self.goal_source == "map":
            planners = {"route": "drawing",
                        **({"imagined_route": "imagined"} if self.room_test.imagined_route else {})}
            for name, planner in planners.items():
                routed = self.along_routes(room, path, run["goal"], planner)
                error = np.linalg.norm(routed["path"][:, -1] - run["goal"], axis=1)
                figures.update({f"{name}_error_mean": float(error.mean()),
                                f"{name}_error_std": float(error.std()),
                                f"{name}_error_sem": standard_error(error)})
                arrays.update({f"nav_{name}_path": routed["path"],
                               f"nav_{name}_waypoints": routed["waypoints"]})
        return figures, arrays

    def along_routes(self, room, path: np.ndarray, goal: np.ndarray,
                     planner: str = "drawing") -> dict[str, np.ndarray]:
        """The test pairs navigated along a route (RouteTrials): path (N, T + 1, 2), the path
        of Gen^nav's legs, and waypoints (N, K, 2), each pair's padded with NaN. The route read
        off the map's drawing (planner 'drawing') only where a pair's straight line meets a
        wall, elsewhere the one-leg trial (a comparison that reads the true positions); the route
        planned by internal simulation ('imagined') on every pair, the planner telling for
        itself where the way is straight."""
        trials = RouteTrials(self, room, self.room_test.route_clearance, planner)
        routed, waypoints = path.copy(), [goal[i:i + 1] for i in range(len(goal))]
        every = np.ones(len(goal), bool) if planner == "imagined" else \
            ~room.in_sight(path[:, 0], goal)
        for i in np.flatnonzero(every):
            trial = trials.trial(path[i, 0], room.external_map(goal[i:i + 1])[0])
            routed[i], waypoints[i] = trial["path"], trial["waypoints"]
        padded = np.full((len(goal), max(map(len, waypoints)), 2), np.nan, np.float32)
        for i, w in enumerate(waypoints):
            padded[i, :len(w)] = w
        return {"path": routed, "waypoints": padded}


def execute(room, start: np.ndarray, motions: np.ndarray) -> np.ndarray:
    """The robot at `start` (N, 2) executes `motions` (N, T, 2) in the room, the walls
    stopping it: its path (N, T + 1, 2)."""
    path = [start]
    for t in range(motions.shape[1]):
        path.append(room.move(path[-1], motions[:, t]))
    return np.stack(path, 1)
