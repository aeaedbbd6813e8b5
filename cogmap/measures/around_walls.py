"""Navigation round walls, in a room with inner walls or obstacles: on the test pairs whose
straight line meets a wall, how near the goal each controller ends, how often within 1.5 units,
and how long its path is against the shortest path that walks round the walls.

The controllers are the trained Gen^nav (its path executed in the room) and the baselines of
cogmap.measures.navigation on the same pairs: the straight-line controller, which the wall in the
way stops (it slides along the wall, and through a doorway only where sliding takes it there),
walking to the centre and standing still. Path length is summarised as SPL (Anderson et al.
2018, "On evaluation of embodied navigation agents"): success x shortest / max(length, shortest),
averaged over the pairs; 1 is every pair reached along a shortest path.
"""
from __future__ import annotations

import numpy as np

from cogmap.measures.navigation import baseline_paths, standard_error
from cogmap.sim.shortest_path import shortest_path_lengths

SUCCESS_RADIUS = 1.5  # room units: a trial that ends this near its goal reached it


def around_walls(room, path: np.ndarray, goal: np.ndarray) -> dict | None:
    """The measures of the pairs whose straight line meets a wall, for the trained navigator's
    executed paths (N, T + 1, 2) towards goals (N, 2) and for the baselines; None in a room
    without inner walls."""
    if not len(room.inner_segments):
        return None
    start, goal = path[:, 0].astype(np.float64), np.asarray(goal, np.float64)
    blocked = ~room.in_sight(start, goal)
    out = {"n": int(blocked.sum()), "share_of_pairs": float(blocked.mean())}
    if not blocked.any():
        return out
    start, goal = start[blocked], goal[blocked]
    shortest = shortest_path_lengths(room, start, goal)
    paths = {"navigation": path[blocked],
             **baseline_paths(room, start, goal, path.shape[1] - 1)}
    return {**out, "straight_distance_mean": float(np.linalg.norm(goal - start, axis=1).mean()),
            "shortest_path_mean": float(shortest.mean()),
            "controllers": {name: controller(p, goal, shortest) for name, p in paths.items()}}


def controller(path: np.ndarray, goal: np.ndarray, shortest: np.ndarray) -> dict:
    """One controller's paths (N, T + 1, 2): final error, the share within SUCCESS_RADIUS, path
    length, its ratio to the shortest path over the pairs reached, and SPL."""
    error = np.linalg.norm(path[:, -1] - goal, axis=1)
    length = path_lengths(path)
    reached = error <= SUCCESS_RADIUS
    return {"error_mean": float(error.mean()), "error_std": float(error.std()),
            "error_sem": standard_error(error), "within_1_5": float(reached.mean()),
            "path_length_mean": float(length.mean()),
            "path_to_shortest_reached": float((length / shortest)[reached].mean()) if reached.any() else None,
            "spl": float(np.mean(reached * shortest / np.maximum(length, shortest)))}


def path_lengths(path: np.ndarray) -> np.ndarray:
    """The length walked along each path (N, T + 1, 2): (N,)."""
    return np.linalg.norm(np.diff(np.asarray(path, np.float64), axis=1), axis=-1).sum(axis=1)
