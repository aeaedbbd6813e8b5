"""Navigation by reading the map (Section 5): Gen^nav learns, by internal simulation alone, the
motions that take the shared LSTM's state from the start (vision) to the goal (map). The test
then executes those motions with the robot in the simulated room."""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from cogmap.analysis.probe import split_probe
from cogmap.errors import CogmapError
from cogmap.stages.base import Stage
from cogmap.stages.losses import state_loss


GOAL_SOURCES = ("map", "vision")


class NavigateStage(Stage):
    def __init__(self, net: nn.Module, trainable: list[str], steps: int, lr: float,
                 seed: int = 0, goal_source: str = "map"):
        """goal_source 'vision' is a diagnostic, not the paper's method: the goal state comes
        from the robot's own vision at the goal instead of the map, which takes the map stage
        out of the picture (does navigation work when the goal state is on vision's sheet?)."""
        if goal_source not in GOAL_SOURCES:
            raise CogmapError(f"stage.module.goal_source must be one of {GOAL_SOURCES}, "
                              f"got '{goal_source}'")
        super().__init__(net, trainable, lr, seed=seed)
        self.steps = steps
        self.goal_source = goal_source

    def goal_input(self, batch: dict) -> torch.Tensor:
        """What the goal state is computed from: the batch's goal map, or the robot's vision
        rendered at the goal (a few frames per batch: cheaper than storing them)."""
        if self.goal_source == "map":
            return batch["goal_map"]
        room = self.trainer.datamodule.room
        goal = room.vision(batch["goal"].cpu().numpy())
        return torch.as_tensor(goal, device=batch["goal"].device)

    def forward(self, start_vision: torch.Tensor, goal_input: torch.Tensor) -> dict:
        """Internal simulation (Eqs. 6, 7 and Figure 10): vision only at step 0, then the
        LSTM runs on masked (zero) features and the generated motions."""
        with torch.no_grad():  # start and goal states come from frozen parts
            start = self.net.state_of("vision", start_vision)
            goal, _ = self.net.state_of(self.goal_source, goal_input)
        out = self.net.navigate(goal, start, self.steps)
        return {**out, "goal_h": goal, "loss": state_loss(out["h"], goal)}

    def training_step(self, batch, batch_idx):
        out = self(batch["start_vision"], self.goal_input(batch))
        self.log_losses("train", {"loss": out["loss"]}, len(batch["start"]))
        return out["loss"]

    def validation_step(self, batch, batch_idx):
        out = self(batch["start_vision"], self.goal_input(batch))
        self.log_losses("val", {"loss": out["loss"]}, len(batch["start"]))

    @torch.no_grad()
    def evaluate(self, datamodule) -> tuple[dict, dict]:
        """The paper's test: the robot starts at the start in the room and executes the
        generated motions (the walls stop it); the error is its final distance to the goal."""
        was_training = self.training
        self.eval()
        room = datamodule.room
        h, motions, starts, goals, losses = [], [], [], [], []
        for batch in datamodule.val_dataloader():
            batch = {k: v.to(self.device) for k, v in batch.items()}
            out = self(batch["start_vision"], self.goal_input(batch))
            h.append(out["h"].cpu().numpy())
            motions.append(out["motions"].cpu().numpy())
            starts.append(batch["start"].cpu().numpy())
            goals.append(batch["goal"].cpu().numpy())
            losses.append(out["loss"].item() * len(batch["start"]))
        self.train(was_training)
        h, motions = np.concatenate(h), np.concatenate(motions)
        start, goal = np.concatenate(starts), np.concatenate(goals)
        path = [start]
        for t in range(motions.shape[1]):
            path.append(room.move(path[-1], motions[:, t]))
        path = np.stack(path, 1)                                  # (N, T+1, 2)
        error = np.linalg.norm(path[:, -1] - goal, axis=1)
        probe = split_probe(h, path[:, 1:])
        metrics = {"nav_loss": float(np.sum(losses) / len(h)),
                   "error_mean": float(error.mean()), "error_std": float(error.std()),
                   "error_median": float(np.median(error)),
                   "start_distance_mean": float(np.linalg.norm(start - goal, axis=1).mean()),
                   **{f"within_{r}": float((error <= r).mean()) for r in (1, 2, 3)},
                   "probe_r2": probe["r2"], "probe_error": probe["error"]}
        return metrics, {"nav_h": h, "nav_path": path, "nav_goal": goal, "nav_motions": motions,
                         "nav_error": error}
