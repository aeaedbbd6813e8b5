"""Navigation trials from starts to goals of the user's choosing, as the navigate stage tests
its held-out pairs: Gen^nav's motions found by internal simulation alone, from the start's
vision to the goal's map (its vision, with diagnostic=vision_goal), then executed by the robot in
the room (the walls stop it)."""
from __future__ import annotations

import inspect
from typing import TYPE_CHECKING

import numpy as np
import torch

from cogmap.api.imagination import simulated
from cogmap.errors import CogmapError
from cogmap.measures.navigation import error_by_distance as error_by_distance_of
from cogmap.measures.navigation import navigation_baselines, nearest_distance
from cogmap.planning.imagined_route import ImaginedRoutes
from cogmap.stages.navigate import execute
from cogmap.stages.route_trials import RouteTrials

PLANNERS = ("drawing", "imagined")

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


@torch.no_grad()
def navigate(run: LoadedRun, starts, goals, along_route: bool = False,
             planner: str = "drawing", planner_options: dict | None = None) -> dict:
    """Trials from starts (N, 2) to goals (N, 2), in room units.

    Returns path (N, T_nav + 1, 2), the robot's positions in the room; error (N,), its final
    distance to the goal; motions (N, T_nav, 2); h (N, T_nav, H), the simulated states h_1 ..
    h_T; h_start and h_goal (N, H); start and goal (N, 2); baselines, the final error (mean,
    std) on the same pairs of controllers that need no map (stand still, walk to the centre,
    walk straight to the goal). along_route: each pair also navigated along the route read off
    the map's drawing, leg by leg (cogmap.stages.route_trials): route_path (N, T_nav + 1, 2),
    route_error (N,) and waypoints, each pair's (K, 2), the goal last (where the map shows the
    goal in sight, the goal alone: the one-leg trial again). planner 'imagined': the route
    planned instead by internal simulation, chains of imagined legs between the map's places
    (cogmap.planning.imagined_route), the drawing not read; its last waypoint is where the
    network locates the goal. planner_options: the imagined planner's own (ImaginedRoutes':
    spacing, reach, tolerance, absorbed, shortcut_reach, ...), to try another than the default."""
    out = simulated(run, starts, goals)
    stage, start, goal = out["stage"], out["start"], out["goal"]
    path = execute(run.room, start, out["motions"].numpy())
    routed = along_routes(run, stage, start, goal, planner, planner_options or {}) \
        if along_route else {}
    return {**routed, "path": path, "error": np.linalg.norm(path[:, -1] - goal, axis=1),
            "motions": out["motions"].numpy(), "h": out["h"].numpy(),
            "h_start": out["start_h"].numpy(),
            "h_goal": out["goal_h"].numpy(), "start": start, "goal": goal,
            "baselines": navigation_baselines(run.room, start, goal, stage.steps)}


def along_routes(run: LoadedRun, stage, start: np.ndarray, goal: np.ndarray,
                 planner: str, options: dict) -> dict:
    if planner not in PLANNERS:
        raise CogmapError(f"planner={planner!r}: must be one of {', '.join(PLANNERS)}")
    if options and planner != "imagined":
        raise CogmapError("planner_options: only the imagined planner takes options "
                          f"(planner={planner!r})")
    if stage.goal_source != "map":
        raise CogmapError("along_route: the route is read off the map, and this run's goals are "
                          f"its {stage.goal_source} (diagnostic=vision_goal)")
    known = set(inspect.signature(ImaginedRoutes).parameters) - {"trials"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise CogmapError(f"planner_options: no option {', '.join(unknown)} "
                          f"(the imagined planner has {', '.join(sorted(known))})")
    trials = RouteTrials(stage, run.room, stage.room_test.route_clearance, planner, **options)
    routed = [trials.trial(a, f) for a, f in zip(start, run.room.external_map(goal))]
    path = np.stack([t["path"] for t in routed])
    return {"route_path": path, "route_error": np.linalg.norm(path[:, -1] - goal, axis=1),
            "waypoints": [t["waypoints"] for t in routed]}


def sample_pairs(run: LoadedRun, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n starts and n goals (each (n, 2), room units), drawn independently and uniformly within
    the walks' margin from `seed`, as the navigate stage draws its pairs (Section 5.2)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise CogmapError(f"n={n!r}: must be a whole number >= 1")
    rng = np.random.default_rng(seed)
    start, goal = run.room.sample_positions(rng, n), run.room.sample_positions(rng, n)
    return start.astype(np.float32), goal.astype(np.float32)


def error_by_distance(run: LoadedRun, trials: dict, width: float = 1.0) -> dict:
    """navigate's trials: their final error (mean, SE, count) in bins `width` units wide of the
    goal's distance to the nearest place the map stage was told (run.correspondence_places):
    flat, the map is read everywhere; rising, the goal is read only near the places."""
    places = run.correspondence_places
    if places is None or not len(places):
        raise CogmapError("this run's map stage was told no correspondence places (no_corr): "
                          "there is no distance to them")
    return error_by_distance_of(trials["error"], nearest_distance(trials["goal"], places), width)
