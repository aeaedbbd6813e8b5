"""Navigation by reading the map (Section 5.2.1): how close the robot ends to the goal after
T_nav executed steps. The paper reports 2.2 ± 0.9 units in its 20 × 20 room."""
from __future__ import annotations

import numpy as np

PAPER_ERROR_MEAN, PAPER_ERROR_STD = 2.2, 0.9
WITHIN = (1, 2, 3)  # room units


def standard_error(values: np.ndarray) -> float:
    """The standard error of the mean of independent trials (sample std / sqrt(n))."""
    v = np.asarray(values, dtype=np.float64).ravel()
    return float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else float("nan")


def navigation_stats(errors: np.ndarray) -> dict:
    """Mean ± std (population std, as numpy's default), the mean's standard error, median and
    the share of trials that end within 1, 2 and 3 units of the goal."""
    e = np.asarray(errors, dtype=np.float64).ravel()
    return {"n": int(e.size), "error_mean": float(e.mean()), "error_std": float(e.std()),
            "error_sem": standard_error(e),
            "error_median": float(np.median(e)),
            **{f"within_{r}": float((e <= r).mean()) for r in WITHIN}}


def error_histogram(errors: np.ndarray, bin_width: float = 0.5) -> dict:
    """Counts of final errors in bins of bin_width units from 0: edges and counts."""
    e = np.asarray(errors, dtype=np.float64).ravel()
    top = max(bin_width, np.ceil(e.max() / bin_width) * bin_width) if e.size else bin_width
    counts, edges = np.histogram(e, bins=np.arange(0.0, top + bin_width / 2, bin_width))
    return {"edges": edges.tolist(), "counts": counts.tolist()}


def approach(path: np.ndarray, goal: np.ndarray, h: np.ndarray | None = None,
             h_start: np.ndarray | None = None, h_goal: np.ndarray | None = None) -> dict:
    """Figure 11's two claims in numbers: the robot ends nearer the goal than it started (share of
    trials, and mean final / start distance), and, given the internal states, so does h_t
    (mean ‖h_T − h_goal‖ / ‖h_0 − h_goal‖)."""
    start = np.linalg.norm(path[:, 0] - goal, axis=1)
    final = np.linalg.norm(path[:, -1] - goal, axis=1)
    out = {"start_distance_mean": float(start.mean()),
           "share_closer_at_end": float((final < start).mean()),
           "distance_ratio": float(final.mean() / max(start.mean(), 1e-12))}
    if h is not None and h_start is not None and h_goal is not None:
        d0 = np.linalg.norm(h_start - h_goal, axis=1)
        dT = np.linalg.norm(h[:, -1] - h_goal, axis=1)
        out["state_distance_ratio"] = float(dT.mean() / max(d0.mean(), 1e-12))
    return out


def navigation_baselines(room, start: np.ndarray, goal: np.ndarray, steps: int) -> dict:
    """Final errors of three controllers that need no map, on the same (start, goal) pairs
    (baseline_paths): mean and std of the final distance to the goal for each."""
    goal = np.asarray(goal, dtype=np.float64).reshape(-1, 2)
    out = {}
    for name, path in baseline_paths(room, start, goal, steps).items():
        error = np.linalg.norm(path[:, -1] - goal, axis=1)
        out[f"baseline_{name}_error_mean"] = float(error.mean())
        out[f"baseline_{name}_error_std"] = float(error.std())
    return out


def baseline_paths(room, start: np.ndarray, goal: np.ndarray, steps: int) -> dict[str, np.ndarray]:
    """The paths (N, steps + 1, 2) of three controllers that need no map, each moving at most 1
    unit per axis a step (Gen^nav's tanh range) with the walls stopping it:
    - stand_still: never moves;
    - to_centre: walks straight to the room's centre, wherever the goal is;
    - straight_line: walks straight to the goal, what a perfect map reader reaches in T_nav steps
      in a room without inner walls (an inner wall in the way stops it)."""
    start = np.asarray(start, dtype=np.float64).reshape(-1, 2)
    goal = np.asarray(goal, dtype=np.float64).reshape(-1, 2)
    out = {}
    for name, target in (("stand_still", None), ("to_centre", np.zeros_like(goal)),
                         ("straight_line", goal)):
        path = [start.astype(np.float32)]
        for _ in range(steps):
            pos = path[-1]
            path.append(pos if target is None else room.move(pos, np.clip(target - pos, -1.0, 1.0)))
        out[name] = np.stack(path, axis=1)
    return out


def nearest_distance(points: np.ndarray, places: np.ndarray) -> np.ndarray:
    """Each point's (N, 2) distance to the nearest of `places` (K, 2): how far a goal lies from
    the correspondence places that L_corr was told."""
    p = np.asarray(points, np.float64).reshape(-1, 2)
    q = np.asarray(places, np.float64).reshape(-1, 2)
    return np.linalg.norm(p[:, None] - q[None], axis=-1).min(axis=1)


def error_by_distance(errors: np.ndarray, distances: np.ndarray, width: float = 1.0) -> dict:
    """Mean final error (with its standard error and count) in bins of the goal's distance to the
    nearest correspondence place: flat, the map is read everywhere; rising, the goal states are
    interpolated between labelled places."""
    e, d = np.asarray(errors, np.float64).ravel(), np.asarray(distances, np.float64).ravel()
    top = max(width, np.ceil(d.max() / width) * width) if d.size else width
    edges = np.arange(0.0, top + width / 2, width)
    which = np.clip(np.digitize(d, edges) - 1, 0, len(edges) - 2)
    rows = []
    for i in range(len(edges) - 1):
        sel = e[which == i]
        if sel.size:
            rows.append({"from": float(edges[i]), "to": float(edges[i + 1]), "n": int(sel.size),
                         "error_mean": float(sel.mean()), "error_sem": standard_error(sel)})
    return {"bins": rows, "distance_mean": float(d.mean()) if d.size else float("nan")}
