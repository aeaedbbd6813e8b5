"""Legs imagined from the robot's own state towards places 2-4.5 away: how much of the commanded
motion the outcome absorbs, for legs whose straight line meets a wall and legs that don't."""
import sys, json, numpy as np, torch
from cogmap.api import load_run
from cogmap.stages.route_trials import RouteTrials
from cogmap.sim.walls import inside_rectangles, distance_to_walls
torch.set_num_threads(1)
run = load_run(sys.argv[1]); room = run.room
trials = RouteTrials(run.module("navigate"), room, 1.0, "imagined")
im, stage = trials.imagined, trials.stage
net = stage.net
rng = np.random.default_rng(3)
n = 4000
a = room.sample_positions(rng, n).astype(np.float64)
ang = rng.uniform(0, 2*np.pi, n); d = rng.uniform(1.0, 4.5, n)
b = a + d[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
ok = np.abs(b).max(1) < room.half_size - room.walk_margin
segs = np.asarray(room.inner_segments) if len(room.inner_segments) else np.zeros((0, 2, 2))
inside = inside_rectangles(b, room.obstacles) if len(room.obstacles) else np.zeros(n, bool)
near = (distance_to_walls(b, segs) < 0.25) if len(segs) else np.zeros(n, bool)
a, b, inside = a[ok & ~near][:2000], b[ok & ~near][:2000], inside[ok & ~near][:2000]
meets = ~room.in_sight(a, b)
with torch.no_grad():
    state = stage.start_state(torch.as_tensor(room.vision(a.astype(np.float32))))
    goal = trials.goal_states(b.astype(np.float32))
    h, st = state[0], state
    z = h.new_zeros(h.shape[0], net.lstm.feature_size)
    cm, mv = [], []
    for _ in range(im.leg_steps):
        m = net.navigator(goal, h); m2 = net.outcome(h, m)
        h, st = net.lstm.step(z, m2, st); cm.append(m); mv.append(m2)
    cm, mv = torch.stack(cm, 1), torch.stack(mv, 1)
    ends = trials.locate(h)
absorbed = ((cm - mv).norm(dim=-1).sum(1) / cm.norm(dim=-1).sum(1).clamp_min(1e-9)).numpy()
shrink = (1 - mv.norm(dim=-1).sum(1) / cm.norm(dim=-1).sum(1).clamp_min(1e-9)).numpy()
maxstep = (1 - (mv.norm(dim=-1) / cm.norm(dim=-1).clamp_min(1e-9))).max(1).values.numpy()
arr = np.linalg.norm(ends - b, axis=1) <= im.tolerance
out = {"run": sys.argv[1], "meets": int(meets.sum()), "inside": int(inside.sum()), "open": int((~meets & ~inside).sum())}
for name, v in (("absorbed", absorbed), ("shrink", shrink), ("maxstep", maxstep)):
    for grp, g in (("meets", meets & ~inside), ("inside", inside), ("open", ~meets & ~inside)):
        if g.sum():
            out[f"{name}_{grp}_q"] = [round(float(x), 3) for x in np.quantile(v[g], [0.1, 0.5, 0.9])]
for t in (0.05, 0.1, 0.15, 0.2, 0.3):
    ok2 = arr & (absorbed <= t)
    out[f"arrive_abs<={t}"] = {"meets": round(float(ok2[meets & ~inside].mean()), 3),
                               "inside": round(float(ok2[inside].mean()), 3) if inside.sum() else None,
                               "open": round(float(ok2[~meets & ~inside].mean()), 3)}
out["arrive_plain"] = {"meets": round(float(arr[meets & ~inside].mean()), 3), "inside": round(float(arr[inside].mean()), 3) if inside.sum() else None, "open": round(float(arr[~meets & ~inside].mean()), 3)}
print(json.dumps(out))
