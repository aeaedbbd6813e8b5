import sys, json, numpy as np, torch
from cogmap.api import load_run
from cogmap.stages.route_trials import RouteTrials
torch.set_num_threads(1)
run = load_run(sys.argv[1]); room = run.room
opts = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
start, goal = run.sample_pairs(300, seed=7)
blocked = ~room.in_sight(start.astype(np.float64), goal.astype(np.float64))
trials = RouteTrials(run.module("navigate"), room, 1.0, "imagined", **opts)
rows = []
for a, g in zip(start[blocked], goal[blocked]):
    t = trials.trial(a, room.external_map(g[None])[0])
    p = t["path"]; err = float(np.linalg.norm(p[-1] - g))
    side = np.sign(p[:, 0]); crossed = bool((side[-1] == np.sign(g[0])))
    wp = t["waypoints"]
    legs = np.concatenate([[a], wp])
    cross = (legs[:-1, 0] < 0) != (legs[1:, 0] < 0)
    tt = legs[:-1][cross, 0] / (legs[:-1][cross, 0] - legs[1:][cross, 0]) if cross.any() else np.zeros(0)
    ys = legs[:-1][cross, 1] + tt * (legs[1:][cross, 1] - legs[:-1][cross, 1]) if cross.any() else np.zeros(0)
    rows.append(dict(err=round(err, 2), legs=len(wp), reached_side=crossed, plan_cross_y=[round(float(y), 1) for y in ys],
                     start=[round(float(x), 1) for x in a], goal=[round(float(x), 1) for x in g], wp=np.round(wp, 1).tolist()))
errs = np.array([r["err"] for r in rows])
print("mean", errs.mean(), "n", len(rows), "reached side", np.mean([r["reached_side"] for r in rows]))
thru = [r for r in rows if any(abs(y) > 2 for y in r["plan_cross_y"])]
print("plans crossing the wall line outside the doorway", len(thru), "mean err", np.mean([r["err"] for r in thru]) if thru else None)
nocross = [r for r in rows if not r["plan_cross_y"]]
print("plans not crossing", len(nocross))
for r in sorted(rows, key=lambda r: -r["err"])[:12]: print(r)
