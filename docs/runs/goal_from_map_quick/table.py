"""Table of the new default's runs: own state vs dead reckoning, by distance."""
import json, sys, numpy as np
from pathlib import Path
root = Path(sys.argv[1]); runs = sys.argv[2:]
rows = []; bins = [(0, 2), (2, 4), (4, 6), (6, 8), (8, 99)]
agg = {b: {"own_nav": [], "rec_nav": [], "own_goal": [], "rec_goal": []} for b in bins}
def nav_by_distance(d, corr):
    s = np.load(d / "states.npz"); goal = s["nav_goal"]; err = s["nav_error"]
    dist = np.linalg.norm(goal[:, None] - corr[None], axis=-1).min(1)
    return {b: err[(dist >= b[0]) & (dist < b[1])] for b in bins}
print("| run | goal error: map's own state | goal error: dead reckoning | navigation: map's own state | navigation: dead reckoning | Gen^m R² | map via vision's probe | vision probe |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
for r in runs:
    d = root / r
    m = json.load(open(d / "map/metrics.json")); n = json.load(open(d / "navigate/metrics.json"))
    nr = json.load(open(d / "navigate_reckoned_goal/metrics.json"))
    vp = m.get("vision_probe_error", float("nan"))
    print(f"| {r} | {m['goal_error']:.2f} | {m.get('goal_error_from_pair', float('nan')):.2f} | {n['error_mean']:.2f} ± {n['error_sem']:.3f} | {nr['error_mean']:.2f} ± {nr['error_sem']:.3f} | {m['motion_r2']:.3f} | {m['cross_modal_error']:.2f} | {vp:.2f} |")
    if r.startswith("paper"):
        corr = np.load(d / "map/states.npz")["corr_positions"]
        for b, e in nav_by_distance(d / "navigate", corr).items(): agg[b]["own_nav"].append(e)
        for b, e in nav_by_distance(d / "navigate_reckoned_goal", corr).items(): agg[b]["rec_nav"].append(e)
        g = m["goal_error_by_distance"]
        for i, lo in enumerate(g["from"]):
            for b in bins:
                if b[0] == lo:
                    agg[b]["own_goal"].append((g["own_state"][i], g["count"][i])); agg[b]["rec_goal"].append((g["from_pair"][i], g["count"][i]))
print("\n| distance | goal error: own state | goal error: dead reckoning | navigation: own state | navigation: dead reckoning | pairs |")
print("| --- | ---: | ---: | ---: | ---: | ---: |")
for b in bins:
    a = agg[b]
    if not a["own_nav"] or not sum(len(e) for e in a["own_nav"]): continue
    w = lambda xs: sum(v * c for v, c in xs) / max(1, sum(c for _, c in xs))
    on, rn = np.concatenate(a["own_nav"]), np.concatenate(a["rec_nav"])
    print(f"| {b[0]}–{b[1] if b[1] < 99 else ''} | {w(a['own_goal']):.2f} | {w(a['rec_goal']):.2f} | {on.mean():.2f} ± {on.std()/np.sqrt(len(on)):.3f} | {rn.mean():.2f} ± {rn.std()/np.sqrt(len(rn)):.3f} | {len(on)} |")
