"""Screen: can a module in front of the frozen LSTM learn what the walls leave of a motion?

On a finished run of a walled room whose walks kept every destination in sight (its LSTM's place
code sharp, its imagination passing through walls), a MotionOutcome is taught by vision's
prediction through the frozen network on walks sent into the walls (every destination drawn
regardless of them), at a mask rate, the motions it gives fed to the LSTM step by step. Then the
pushes of docs/runs/walls_push_quick/measure.py are read with and without it: 4 steps seen, 12
pushed in the dark, where vision's probe reads the last state.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_outcome_quick/screen.py RUN [--epochs 6]
"""
import argparse
import dataclasses
import json
import time

import numpy as np
import torch

import cogmap
from cogmap.api import inputs
from cogmap.models.motion_outcome import MotionOutcome
from cogmap.sim import random_destination_walk
from cogmap.stages.losses import prediction_loss

p = argparse.ArgumentParser()
p.add_argument("run")
p.add_argument("--epochs", type=int, default=6)
p.add_argument("--walks", type=int, default=1000)
p.add_argument("--steps", type=int, default=50)
p.add_argument("--batch", type=int, default=20)
p.add_argument("--mask", type=float, default=0.9)
p.add_argument("--lr", type=float, default=0.003)
p.add_argument("--width", type=int, default=64)
p.add_argument("--seed", type=int, default=0)
p.add_argument("--save", default=None)
args = p.parse_args()
torch.manual_seed(args.seed)

run = cogmap.load_run(args.run)
net, room = run.net, run.room
lstm = net.lstm
outcome = MotionOutcome(lstm.hidden_size, lstm.motion_size, args.width)


def unroll(features, motions, outcome):
    """h (B, T, H) of the LSTM stepped one step at a time, each motion through `outcome`."""
    state, hs = None, []
    h = features.new_zeros(len(features), lstm.hidden_size)
    for t in range(motions.shape[1]):
        m = motions[:, t] if outcome is None else outcome(h, motions[:, t])
        h, state = lstm.step(features[:, t], m, state)
        hs.append(h)
    return torch.stack(hs, 1)


def features_of(obs, keep):
    enc = net.encode("vision", obs[keep])
    f = enc.new_zeros(*keep.shape, enc.shape[-1])
    f[keep] = enc
    return f


into = dataclasses.replace(room, walk_into_walls=1.0, wall_push_steps=0)
rng = np.random.default_rng(1000 + args.seed)
pos, mot = random_destination_walk(into, rng, args.walks, args.steps)
moved = np.diff(pos, axis=1)
absorbed = np.linalg.norm(moved - mot, axis=-1) > 0.05 * np.linalg.norm(mot, axis=-1)
print(json.dumps({"absorbed_share": float(absorbed.mean())}), flush=True)
obs_all = torch.as_tensor(inputs.sensed(run, "vision", pos))
mot_all = torch.as_tensor(mot, dtype=torch.float32)
gen = torch.Generator().manual_seed(args.seed)
opt = torch.optim.Adam(outcome.parameters(), args.lr)
n_batches = args.walks // args.batch
sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, args.epochs * n_batches)
for epoch in range(args.epochs):
    t0, total = time.time(), 0.0
    order = torch.randperm(args.walks, generator=gen)
    for b in range(n_batches):
        idx = order[b * args.batch:(b + 1) * args.batch]
        obs, m = obs_all[idx], mot_all[idx]
        keep = torch.rand(len(idx), args.steps, generator=gen) >= args.mask
        keep[:, 0] = True
        with torch.no_grad():
            f = features_of(obs[:, :-1], keep)
        h = unroll(f, m, outcome)
        loss = prediction_loss(net.decode("vision", h.flatten(0, 1)).unflatten(0, h.shape[:2]),
                               obs[:, 1:])
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        total += float(loss.detach())
    print(json.dumps({"epoch": epoch, "loss": total / n_batches, "s": round(time.time() - t0, 1)}),
          flush=True)
if args.save:
    torch.save(outcome.state_dict(), args.save)

# --- pushes in the dark, with and without the outcome ---------------------------------------
SEEN, DARK, n = 4, 12, 600
probe = run.position_probe()
rng = np.random.default_rng(11)
start = room.sample_positions(rng, 4 * n)
angle = rng.uniform(0, 2 * np.pi, 4 * n)
step = room.step_length * np.stack([np.cos(angle), np.sin(angle)], 1)
free_end = start + (SEEN + DARK) * step
ok = np.abs(free_end).max(1) < room.half_size - room.walk_margin
start, step, free_end = start[ok][:n], step[ok][:n], free_end[ok][:n]
meets = ~room.in_sight(start, free_end)
p_ = [start.astype(np.float32)]
motions = np.repeat(step[:, None].astype(np.float32), SEEN + DARK, 1)
for t in range(SEEN + DARK):
    p_.append(room.move(p_[-1], motions[:, t]))
p_ = np.stack(p_, 1)
keep = torch.zeros(len(start), SEEN + DARK, dtype=torch.bool)
keep[:, :SEEN] = True
obs = torch.as_tensor(inputs.sensed(run, "vision", p_))
result = {"run": args.run, "pushes_meeting_a_wall": int(meets.sum()), **vars(args)}
with torch.no_grad():
    f = features_of(obs[:, :-1], keep)
    for name, o in (("without", None), ("with", outcome)):
        read = probe.read(unroll(f, torch.as_tensor(motions), o).numpy())[:, -1]
        to_robot = np.linalg.norm(read - p_[:, -1], axis=1)
        to_free = np.linalg.norm(read - free_end, axis=1)
        result[name] = {"read_to_robot_at_wall": float(to_robot[meets].mean()),
                        "read_to_through_the_wall": float(to_free[meets].mean()),
                        "read_to_robot_open": float(to_robot[~meets].mean())}
result["robot_to_through_the_wall"] = float(np.linalg.norm(p_[meets, -1] - free_end[meets], axis=1).mean())
print(json.dumps(result), flush=True)
