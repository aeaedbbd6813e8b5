"""Vision's linear probe (as the report fits it, at the rate vision was learnt) read on walks
masked at other rates: 400 walks, every destination in sight, at 0.9 and 0.99.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_push_quick/at_rates.py RUN [RUN ...]
"""
import dataclasses
import json
import sys

import numpy as np

import cogmap
from cogmap.sim import random_destination_walk

for path in sys.argv[1:]:
    run = cogmap.load_run(path)
    probe = run.position_probe()
    room = dataclasses.replace(run.room, walk_into_walls=0.0, wall_push_steps=0)
    pos, motions = random_destination_walk(room, np.random.default_rng(123), 400, 100)
    out = {"run": path}
    for rate in (0.9, 0.99):
        walk = run.walk_states("vision", positions=pos, motions=motions, mask=rate, seed=5)
        out[f"probe_at_{rate}"] = float(np.linalg.norm(probe.read(walk["h"]) - walk["positions"], axis=-1).mean())
    print(json.dumps(out), flush=True)
