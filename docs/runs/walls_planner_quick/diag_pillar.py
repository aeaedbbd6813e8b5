import sys, json, numpy as np, torch
from cogmap.api import load_run
from cogmap.stages.route_trials import RouteTrials
from cogmap.sim.walls import inside_rectangles
torch.set_num_threads(1)
run = load_run(sys.argv[1]); room = run.room
opts = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
start, goal = run.sample_pairs(300, seed=7)
blocked = ~room.in_sight(start.astype(np.float64), goal.astype(np.float64))
trials = RouteTrials(run.module("navigate"), room, 1.0, "imagined", **opts)
rows = []
for a, g in zip(start[blocked], goal[blocked]):
    t = trials.trial(a, room.external_map(g[None])[0])
    p = t["path"]; err = float(np.linalg.norm(p[-1] - g)); wp = t["waypoints"]
    inside = int(inside_rectangles(wp[:-1], room.obstacles).sum()) if len(wp) > 1 else 0
    legs = np.concatenate([[a], wp]); clear = [bool(room.in_sight(legs[i:i+1].astype(np.float64), legs[i+1:i+2].astype(np.float64))[0]) for i in range(len(wp))]
    rows.append(dict(err=round(err, 2), legs=len(wp), inside=inside, legs_clear=all(clear), start=np.round(a, 1).tolist(), goal=np.round(g, 1).tolist(), wp=np.round(wp, 1).tolist(), end=np.round(p[-1], 1).tolist()))
e = np.array([r["err"] for r in rows])
print("mean", e.mean(), "n", len(rows), "one-leg", sum(r["legs"] == 1 for r in rows), "with inside wp", sum(r["inside"] > 0 for r in rows), "all legs clear", sum(r["legs_clear"] for r in rows))
print("err when legs clear", np.mean([r["err"] for r in rows if r["legs_clear"]]), "not", np.mean([r["err"] for r in rows if not r["legs_clear"]] or [np.nan]))
for r in sorted(rows, key=lambda r: -r["err"])[:12]: print(r)
