"""Navigation trials from starts to goals of the user's choosing, as the navigate stage tests
its held-out pairs: Gen^nav's motions found by internal simulation alone, from the start's
vision to the goal's map (its vision, with diagnostic=vision_goal), then executed by the robot in
the room (the walls stop it)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch

from cogmap.api import inputs
from cogmap.errors import CogmapError
from cogmap.measures.navigation import navigation_baselines
from cogmap.stages.navigate import execute

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


@torch.no_grad()
def navigate(run: LoadedRun, starts, goals) -> dict:
    """Trials from starts (N, 2) to goals (N, 2), in room units.

    Returns path (N, T_nav + 1, 2), the robot's positions in the room; error (N,), its final
    distance to the goal; motions (N, T_nav, 2); h (N, T_nav, H), the simulated states h_1 ..
    h_T; h_start and h_goal (N, H); start and goal (N, 2); baselines, the final error (mean,
    std) on the same pairs of controllers that need no map (stand still, walk to the centre,
    walk straight to the goal)."""
    stage = run.module("navigate")
    start = inputs.places("starts", starts, run.room)
    goal = inputs.places("goals", goals, run.room)
    if len(start) != len(goal):
        raise CogmapError(f"starts and goals: one goal per start, got {len(start)} and {len(goal)}")
    start_vision = inputs.sensed(run, "vision", start)
    out = stage(start_vision, inputs.sensed(run, stage.goal_source, goal))
    path = execute(run.room, start, out["motions"].numpy())
    return {"path": path, "error": np.linalg.norm(path[:, -1] - goal, axis=1),
            "motions": out["motions"].numpy(), "h": out["h"].numpy(),
            "h_start": run.net.state_of("vision", start_vision)[0].numpy(),
            "h_goal": out["goal_h"].numpy(), "start": start, "goal": goal,
            "baselines": navigation_baselines(run.room, start, goal, stage.steps)}
