"""L_pair as a function of a gain g on Gen^m's motions, and the from-pair goal error with it."""
import sys, numpy as np, torch, torch.nn.functional as F, cogmap
from cogmap.api import inputs
run = cogmap.load_run(sys.argv[1]); net = run.net
pairs = run.saved.correspondence_places()
pv, pm = inputs.sensed(run, "vision", pairs), inputs.sensed(run, "map", pairs)
rng = np.random.default_rng(123); goals = rng.uniform(-9, 9, (400, 2))
gm = inputs.sensed(run, "map", goals); probe = run.position_probe()
i, j = [a.ravel() for a in np.meshgrid(range(4), range(4), indexing="ij")]; keep = i != j; i, j = i[keep], j[keep]
with torch.no_grad():
    m = net.motion_between("map", pm[i], pm[j])
    motions = torch.stack([net.motion_between("map", pm[k].expand_as(gm), gm) for k in range(4)])
    near = motions.norm(dim=-1).argmin(0)
    for g in (0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.4):
        start = net.state_of("vision", pv[i])
        (h, _), steps = net.lstm.walk_in_the_dark(start, g * m)
        target = net.lstm.run_on(net.state_of("vision", pv[j]), steps)
        lp = F.mse_loss(h, target).item()
        # relative: against the state had it not moved
        still = net.lstm.run_on(start, steps)
        rel = (h - target).pow(2).sum(-1).mean().item() / (still - target).pow(2).sum(-1).mean().item()
        mm = g * motions[near, torch.arange(400)]
        end, _ = net.lstm.walk_in_the_dark(net.state_of("vision", pv[near]), mm)
        e = np.linalg.norm(probe.read(end[0].numpy()) - goals, axis=1).mean()
        print(f"g {g:.1f}: L_pair {lp:.5f}  relative {rel:.3f}  goal error {e:.2f}")
