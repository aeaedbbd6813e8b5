"""Tables of the default's navigation with the start read as the goal is, against the one-step
start, on each seed's map model; and by the goal's distance from the nearest pair.
usage: table.py ROOT RUN...  (ROOT/RUN/map, navigate: the one-step start, navigate_start_cogmap,
navigate_start_reckoned_goal: the held start)"""
import json
import sys
from pathlib import Path

import numpy as np

root, runs = Path(sys.argv[1]), sys.argv[2:]
bins = [(0, 2), (2, 4), (4, 6), (6, 8)]
pooled = {b: {"own": [], "reckoned": []} for b in bins}


def metrics(path):
    return json.loads(path.read_text())


def nav(m):
    return f"{m['error_mean']:.2f} ± {m['error_sem']:.3f}"


print("| run | goal error: own state | navigation, one-step start | **navigation, held start** | "
      "dead reckoning, held start | walk to the room's centre | probe-steered, held start |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
for r in runs:
    d = root / r
    m = metrics(d / "map/metrics.json")
    one, own = metrics(d / "navigate/metrics.json"), metrics(d / "navigate_start_cogmap/metrics.json")
    rec = metrics(d / "navigate_start_reckoned_goal/metrics.json")
    print(f"| {r} | {m['goal_error']:.2f} | {nav(one)} | **{nav(own)}** | {nav(rec)} | "
          f"{own['baseline_to_centre_error_mean']:.2f} | {own['steered_error_mean']:.2f} |")
    corr = np.load(d / "map/states.npz")["corr_positions"]
    for name, stage in (("own", "navigate_start_cogmap"), ("reckoned", "navigate_start_reckoned_goal")):
        s = np.load(d / stage / "states.npz")
        dist = np.linalg.norm(s["nav_goal"][:, None] - corr[None], axis=-1).min(1)
        for b in bins:
            pooled[b][name].append(s["nav_error"][(dist >= b[0]) & (dist < b[1])])
print("\n| goal's distance from the nearest pair | navigation: own state | navigation: dead reckoning | pairs |")
print("| --- | ---: | ---: | ---: |")
for b in bins:
    own, rec = np.concatenate(pooled[b]["own"]), np.concatenate(pooled[b]["reckoned"])
    if len(own):
        se = lambda e: e.std() / np.sqrt(len(e))
        print(f"| {b[0]}–{b[1]} | {own.mean():.2f} ± {se(own):.3f} | {rec.mean():.2f} ± {se(rec):.3f} | {len(own)} |")
