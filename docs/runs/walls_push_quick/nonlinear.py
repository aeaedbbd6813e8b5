"""Is a walled room's place code blurred, or only bent? Vision's linear probe (as the report
fits it) against a k-nearest-neighbour read-out of position (k = 10), both fitted on the
states of 300 walks and scored on 200 others, every destination in sight, at the rate vision
was learnt.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_push_quick/nonlinear.py RUN [RUN ...]
"""
import json
import sys

import numpy as np
from sklearn.neighbors import KNeighborsRegressor

import cogmap
from cogmap.sim import random_destination_walk


def states(run, seed: int, n: int):
    pos, motions = random_destination_walk(run.room, np.random.default_rng(seed), n, 100)
    walk = run.walk_states("vision", positions=pos, motions=motions, seed=seed)
    return walk["h"].reshape(-1, walk["h"].shape[-1]), walk["positions"].reshape(-1, 2)


for path in sys.argv[1:]:
    run = cogmap.load_run(path)
    probe = run.position_probe()
    h_fit, p_fit = states(run, 31, 300)
    h_test, p_test = states(run, 32, 200)
    knn = KNeighborsRegressor(10).fit(h_fit, p_fit)
    print(json.dumps({"run": path,
                      "linear_probe": float(np.linalg.norm(probe.read(h_test) - p_test, axis=1).mean()),
                      "knn": float(np.linalg.norm(knn.predict(h_test) - p_test, axis=1).mean())}), flush=True)
