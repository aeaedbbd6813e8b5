"""Gate: the goal state reached by path integration from a correspondence place. For each goal
place, Gen^m's motion from each pair place's map frame to the goal's map frame, cut into steps
no longer than a unit, is integrated by the LSTM in the dark from that pair's vision state, then
settled; read by the vision probe. argv[1]: a run directory."""
import sys
import numpy as np, torch
import cogmap
run = cogmap.load_run(sys.argv[1])
net, room = run.net, run.room
rng = np.random.default_rng(123)
h = room.half_size if hasattr(room, "half_size") else 10
goals = rng.uniform(-h + 1, h - 1, size=(400, 2))
probe = run.position_probe()
def err(states, pos=goals): return np.linalg.norm(probe.read(states) - pos, axis=1)
nav = run.module("navigate")
feed, settle = nav.goal_feed_steps, nav.goal_settle_steps
print("settle", settle, "feed", feed)
print("map settled (method):  %.2f" % err(run.place_states("map", goals, settled=True)).mean())
print("vision settled:        %.2f" % err(run.place_states("vision", goals, settled=True)).mean())
pairs = run.saved.correspondence_places()
print("pairs", pairs.tolist())
from cogmap.api import inputs
with torch.no_grad():
    gmap = inputs.sensed(run, "map", goals); pmap = inputs.sensed(run, "map", pairs)
    pvis = inputs.sensed(run, "vision", pairs)
    results = {}
    for source in ("gen", "true"):
        per_pair = []
        for k in range(len(pairs)):
            frames = torch.stack([pmap[k].expand_as(gmap), gmap], 1)
            if source == "gen":
                motion = net.generate_motions(net.encode("map", frames.flatten(0, 1)).unflatten(0, frames.shape[:2]), frames)[:, 0]
            else:
                motion = torch.as_tensor(goals - pairs[k], dtype=torch.float32)
            steps = int(motion.norm(dim=-1).max().ceil().clamp(1, 50))
            start = net.state_of("vision", pvis[k].expand(len(goals), *pvis.shape[1:]))
            hh, (hn, cn) = net.lstm(motion.new_zeros(len(goals), steps, net.lstm.feature_size),
                                    (motion / steps)[:, None].expand(-1, steps, -1), start)
            hs = net.lstm.run_on((hn, cn), settle)
            per_pair.append((motion.norm(dim=-1).numpy(), err(hn.numpy()), err(hs.numpy())))
        d = np.stack([p[0] for p in per_pair]); e_end = np.stack([p[1] for p in per_pair]); e_set = np.stack([p[2] for p in per_pair])
        near = d.argmin(0)
        idx = np.arange(len(goals))
        print(f"{source}: from nearest pair (by |motion|): end {e_end[near, idx].mean():.2f}, settled {e_set[near, idx].mean():.2f}; "
              f"from each pair settled {e_set.mean(1).round(2).tolist()}")
