"""Imagination from Python: the shared LSTM walked in the dark (no sensation, every input masked)
along motions of the user's choosing, and Gen^nav's plan from a start to a goal, found by that
internal simulation alone and not executed. What the paper's navigation is made of (Section 5.1),
each step read by the vision probe, so that an imagined walk can be drawn beside the one the
robot would walk."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch

from cogmap.api import inputs
from cogmap.errors import CogmapError
from cogmap.stages.navigate import execute

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


def start_state(run: LoadedRun, start) -> tuple[torch.Tensor, torch.Tensor, np.ndarray | None]:
    """(h, c) to start from, and the start's position where it has one: positions (N, 2), the
    state of the robot's vision there as the run's navigation starts from it (the navigate
    stage's start_state; the one-step state of Eq. 5 where the run has no navigate stage); or
    a state, h (N, H) or (h, c), as `imagine` or `walk_states` returned it."""
    if isinstance(start, (tuple, list)) and len(start) == 2 and np.ndim(start[0]) == 2 and \
            np.shape(start[0])[-1] == run.net.lstm.hidden_size:
        h, c = (torch.as_tensor(np.asarray(s, np.float32)) for s in start)
        return h, c, None
    if np.ndim(start) == 2 and np.shape(start)[-1] == run.net.lstm.hidden_size:
        h = torch.as_tensor(np.asarray(start, np.float32))
        return h, torch.zeros_like(h), None   # (c unknown: from zero, as a one-step state's is near)
    where = inputs.places("start", start, run.room)
    vision = inputs.sensed(run, "vision", where)
    h, c = run.module("navigate").start_state(vision) if "navigate" in run.modules else \
        run.net.state_of("vision", vision)
    return h, c, where


@torch.no_grad()
def imagine(run: LoadedRun, start, motions) -> dict[str, np.ndarray]:
    """The state walked in the dark from `start` (positions (N, 2), or a state: see start_state)
    along `motions` (N, T, 2), room units a step, as the LSTM moves in navigation's internal
    simulation: zero features, the motion alone.

    Returns h (N, T, H), the states h_1 .. h_T; read (N, T, 2), where the vision probe (fitted
    on vision walks, as the report fits it) puts each; state, the last (h, c), to go on from;
    and, where the start is a position, start (N, 2) and path (N, T + 1, 2), the walk the robot
    would make with the same motions in the room (the walls stop it)."""
    h0, c0, where = start_state(run, start)
    moves = inputs.numbers("motions", motions)
    if moves.ndim != 3 or moves.shape[-1] != 2 or len(moves) != len(h0):
        raise CogmapError(f"motions: (N, T, 2) with N = {len(h0)} starts, got shape {moves.shape}")
    if not np.isfinite(moves).all():
        raise CogmapError("motions: every motion must be a finite number of room units")
    moves = torch.as_tensor(moves, dtype=torch.float32)
    lstm = run.net.lstm
    h, (h_end, c_end) = lstm(moves.new_zeros(*moves.shape[:2], lstm.feature_size), moves,
                             (h0, c0))
    probe = run.position_probe()
    out = {"h": h.numpy(), "read": probe.read(h.numpy()),
           "state": (h_end.numpy(), c_end.numpy())}
    if where is not None:
        out.update(start=where, path=execute(run.room, where, moves.numpy()))
    return out


def simulated(run: LoadedRun, starts, goals) -> dict:
    """The navigate stage's internal simulation from starts (N, 2) to goals (N, 2): its forward
    pass's output, with the stage, start and goal (N, 2) and the start's vision frames."""
    stage = run.module("navigate")
    start = inputs.places("starts", starts, run.room)
    goal = inputs.places("goals", goals, run.room)
    if len(start) != len(goal):
        raise CogmapError(f"starts and goals: one goal per start, got {len(start)} and {len(goal)}")
    start_vision = inputs.sensed(run, "vision", start)
    out = stage(start_vision, inputs.sensed(run, stage.goal_source, goal))
    return {**out, "stage": stage, "start": start, "goal": goal}


@torch.no_grad()
def plan(run: LoadedRun, starts, goals) -> dict[str, np.ndarray]:
    """Gen^nav's plan from starts (N, 2) to goals (N, 2), found by internal simulation alone
    (the navigate stage's forward pass: from the start's vision, toward the goal state its goal
    map gives, T_nav steps) and not executed: motions (N, T_nav, 2), h (N, T_nav, H), the
    imagined states, read (N, T_nav, 2) by the vision probe, h_start and h_goal (N, H),
    goal_read (N, 2), where the probe puts the goal state, start and goal."""
    out = simulated(run, starts, goals)
    probe = run.position_probe()
    h, h_goal = out["h"].numpy(), out["goal_h"].numpy()
    return {"motions": out["motions"].numpy(), "h": h, "read": probe.read(h),
            "h_start": out["start_h"].numpy(),
            "h_goal": h_goal, "goal_read": probe.read(h_goal), "start": out["start"],
            "goal": out["goal"]}
