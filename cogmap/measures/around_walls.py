"""Navigation round walls, in a room with inner walls or obstacles: on the test pairs whose
straight line meets a wall, how near the goal each controller ends, how often within 1.5 units,
and how long its path is against the shortest path that walks round the walls.

The controllers are the trained Gen^nav (its path executed in the room), where the run has
them Gen^nav along the route read off the map and a perfect reader of that route, and the
baselines of cogmap.measures.navigation on the same pairs: the straight-line controller, which
the wall in the way stops (it slides along the wall, and through a doorway only where sliding takes it there),
walking to the centre and standing still. Path length is summarised as SPL (Anderson et al.
2018, "On evaluation of embodied navigation agents"): success x shortest / max(length, shortest),
averaged over the pairs; 1 is every pair reached along a shortest path.

Where a navigator fails round a wall, `plans` says whether its plan already went through it: the
motions Gen^nav generated, walked in the same room without its inner walls (the plan), and the
simulated states of internal simulation read out as positions by vision's probe (the imagined
path). A plan that passes through the wall and ends at the goal is a navigator that does not know
the wall; one that stops at it knows the wall but not the way round.
"""
from __future__ import annotations

import numpy as np

from cogmap.measures.navigation import baseline_paths, standard_error
from cogmap.planning.route import walk_straight_along
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.sim.walls import blocked as crosses

SUCCESS_RADIUS = 1.5  # room units: a trial that ends this near its goal reached it


def around_walls(room, path: np.ndarray, goal: np.ndarray, motions: np.ndarray | None = None,
                 imagined: np.ndarray | None = None,
                 routes: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> dict | None:
    """The measures of the pairs whose straight line meets a wall, for the trained navigator's
    executed paths (N, T + 1, 2) towards goals (N, 2) and for the baselines; None in a room
    without inner walls. With its motions (N, T, 2) and its imagined path (N, T, 2: the
    simulated states h_1 .. h_T read out as positions), also where its plan went (`plans`).
    With routes, {name: (the paths of Gen^nav along a route (N, T + 1, 2), that route's
    waypoints (N, K, 2, NaN-padded))} (the route read off the map, "route"; the route planned
    by imagined legs, "imagined_route"), also Gen^nav along each and a perfect reader of the
    same route, "straight_<name>" (straight to each waypoint in turn,
    cogmap.planning.route.walk_straight_along). `all_pairs`: the same measures on every pair
    (every_pair)."""
    if not len(room.inner_segments):
        return None
    start, goal = path[:, 0].astype(np.float64), np.asarray(goal, np.float64)
    blocked = ~room.in_sight(start, goal)
    out = {"n": int(blocked.sum()), "share_of_pairs": float(blocked.mean()),
           "all_pairs": every_pair(room, path, goal, routes)}
    if not blocked.any():
        return out
    start, goal = start[blocked], goal[blocked]
    shortest = shortest_path_lengths(room, start, goal)
    paths = {"navigation": path[blocked]}
    for name, (routed, waypoints) in (routes or {}).items():
        paths[name] = routed[blocked]
        paths[f"straight_{name}"] = np.stack([
            walk_straight_along(room, a, w[~np.isnan(w).any(axis=1)], path.shape[1] - 1)
            for a, w in zip(start, waypoints[blocked])])
    paths.update(baseline_paths(room, start, goal, path.shape[1] - 1))
    out = {**out, "straight_distance_mean": float(np.linalg.norm(goal - start, axis=1).mean()),
           # (a goal no path reaches, walled off, has an infinite shortest path: left out)
           "shortest_path_mean": float(shortest[np.isfinite(shortest)].mean())
           if np.isfinite(shortest).any() else None,
           "unreachable": int(np.isinf(shortest).sum()),
           "controllers": {name: controller(p, goal, shortest) for name, p in paths.items()}}
    if motions is not None and imagined is not None:
        out["plans"] = plans(room, path[blocked], motions[blocked], imagined[blocked], goal)
    return out


def every_pair(room, path: np.ndarray, goal: np.ndarray,
               routes: dict[str, tuple[np.ndarray, np.ndarray]] | None) -> dict:
    """The controllers on every test pair, those in sight of their goal too: Gen^nav alone, along
    each route, and walking straight to the goal; what a navigator that decides for itself
    where the way is straight must be judged on."""
    start = path[:, 0].astype(np.float64)
    shortest = shortest_path_lengths(room, start, goal)
    paths = {"navigation": path, **{name: routed for name, (routed, _) in (routes or {}).items()},
             "straight_line": baseline_paths(room, start, goal, path.shape[1] - 1)["straight_line"]}
    return {"n": len(goal), "controllers": {name: controller(p, goal, shortest)
                                            for name, p in paths.items()}}


def planned_path(room, start: np.ndarray, motions: np.ndarray) -> np.ndarray:
    """The motions (N, T, 2) walked from start (N, 2) with no inner wall in the way, the room's
    outer walls bounding them: (N, T + 1, 2)."""
    start = np.asarray(start, np.float64)
    path = np.concatenate([start[:, None], start[:, None] + np.cumsum(motions, axis=1)], axis=1)
    return np.clip(path, -room.half_size, room.half_size)


def through_a_wall(room, path: np.ndarray) -> np.ndarray:
    """Whether each path (N, T + 1, 2) passes through one of the room's inner walls: (N,) bool."""
    a, b = path[:, :-1].reshape(-1, 2), path[:, 1:].reshape(-1, 2)
    return crosses(a, b, room.inner_segments).reshape(len(path), -1).any(axis=1)


def plans(room, path: np.ndarray, motions: np.ndarray, imagined: np.ndarray,
          goal: np.ndarray) -> dict:
    """Where the navigator's plan went on pairs whose straight line meets a wall: its executed
    path (N, T + 1, 2), motions (N, T, 2), imagined positions (N, T, 2) and goals (N, 2).

    planned_*: the motions walked without inner walls (planned_path):
    the share that pass through a wall, and how near the goal they end. imagined_*: the
    positions the simulated states read as, from the start: the same two. stopped_share: the
    share of steps the walls shortened by more than half (the robot pressed against a wall)."""
    planned = planned_path(room, path[:, 0], motions)
    imagined = np.concatenate([path[:, :1], imagined], axis=1)
    walked = np.linalg.norm(np.diff(path, axis=1), axis=-1)
    asked = np.linalg.norm(motions, axis=-1)
    end = {"planned": planned[:, -1], "imagined": imagined[:, -1]}
    return {"planned_through_wall": float(through_a_wall(room, planned).mean()),
            "planned_error_mean": float(np.linalg.norm(end["planned"] - goal, axis=1).mean()),
            "imagined_through_wall": float(through_a_wall(room, imagined).mean()),
            "imagined_error_mean": float(np.linalg.norm(end["imagined"] - goal, axis=1).mean()),
            "stopped_share": float(((walked < 0.5 * asked) & (asked > 0.1)).mean())}


def controller(path: np.ndarray, goal: np.ndarray, shortest: np.ndarray) -> dict:
    """One controller's paths (N, T + 1, 2): final error, the share within SUCCESS_RADIUS, path
    length, its ratio to the shortest path over the pairs reached, and SPL."""
    error = np.linalg.norm(path[:, -1] - goal, axis=1)
    length = path_lengths(path)
    reached = error <= SUCCESS_RADIUS
    reachable = np.isfinite(shortest)
    efficiency = np.zeros_like(error)
    efficiency[reachable] = shortest[reachable] / np.maximum(length, shortest)[reachable]
    return {"error_mean": float(error.mean()), "error_std": float(error.std()),
            "error_sem": standard_error(error), "within_1_5": float(reached.mean()),
            "path_length_mean": float(length.mean()),
            "path_to_shortest_reached": float((length / shortest)[reached].mean())
            if reached.any() else None,
            "spl": float(np.mean(reached * efficiency))}


def path_lengths(path: np.ndarray) -> np.ndarray:
    """The length walked along each path (N, T + 1, 2): (N,)."""
    return np.linalg.norm(np.diff(np.asarray(path, np.float64), axis=1), axis=-1).sum(axis=1)
