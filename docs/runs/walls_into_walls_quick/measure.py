"""The two measures of docs/findings.md, "Walks sent into the walls", on finished runs (or their
pretrain stages) of the doorway room, through the Python API:

1. Does the LSTM stop at the wall in the dark? From x = -8, vision seen for the first 4 steps,
   then 16 more steps commanded +x with no input; vision's probe reads where the state puts the
   robot at the last step. Against the wall (y = -8..-4, 4..8: the robot stops at x = 0) and
   through the doorway (y = -0.5, 0, 0.5: it walks on to x = 10).
2. Vision's probe error on 400 walks of each kind (the walks of before, every destination in
   sight; walks sent into the walls, walk_into_walls = 1), at the rate vision was learnt.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_into_walls_quick/measure.py RUN [RUN ...]
"""
import dataclasses
import sys

import numpy as np

import cogmap
from cogmap.sim import random_destination_walk

STEPS, SEEN = 20, 4


def read_x_after_pushing(run, probe, ys) -> float:
    n = len(ys)
    pos = [np.stack([np.full(n, -8.0), np.asarray(ys, float)], 1).astype(np.float32)]
    motions = np.tile(np.array([1.0, 0.0], np.float32), (n, STEPS, 1))
    for t in range(STEPS):
        pos.append(run.room.move(pos[-1], motions[:, t]))
    keep = np.zeros((n, STEPS), bool)
    keep[:, :SEEN] = True
    h = run.walk_states("vision", positions=np.stack(pos, 1), motions=motions, mask=keep)["h"]
    return float(probe.read(h)[:, -1, 0].mean())


def probe_error_on(run, probe, share: float) -> float:
    room = dataclasses.replace(run.room, walk_into_walls=share)
    pos, motions = random_destination_walk(room, np.random.default_rng(123), 400, 100)
    walk = run.walk_states("vision", positions=pos, motions=motions, seed=5)
    return float(np.linalg.norm(probe.read(walk["h"]) - walk["positions"], axis=-1).mean())


for path in sys.argv[1:]:
    run = cogmap.load_run(path)
    probe = run.position_probe()
    print(f"{path}: x read after pushing into the wall {read_x_after_pushing(run, probe, [-8, -7, -6, -5, -4, 4, 5, 6, 7, 8]):.2f} "
          f"(the robot at 0.00), through the doorway {read_x_after_pushing(run, probe, [-0.5, 0.0, 0.5]):.2f} (10.00); "
          f"vision probe error on the walks of before {probe_error_on(run, probe, 0.0):.2f}, "
          f"on walks sent into the walls {probe_error_on(run, probe, 1.0):.2f}")
