"""The imagined planner's options screened on pairs drawn afresh (not the test split): Gen^nav
along the planned route, over all pairs and behind a wall, final error and SPL.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_outcome_quick/tune.py RUN '{"reach": 7, "leg_steps": 11}' ... [--pairs 300] [--seed 7]

Prints one JSON line per option set.
"""
import argparse
import json
import time

import numpy as np
import torch

from cogmap.api import load_run
from cogmap.measures.around_walls import controller
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.stages.route_trials import RouteTrials

p = argparse.ArgumentParser()
p.add_argument("run")
p.add_argument("options", nargs="+")
p.add_argument("--pairs", type=int, default=300)
p.add_argument("--seed", type=int, default=7)
args = p.parse_args()
torch.set_num_threads(1)
run = load_run(args.run)
room = run.room
start, goal = run.sample_pairs(args.pairs, seed=args.seed)
start64, goal64 = start.astype(np.float64), goal.astype(np.float64)
blocked = ~room.in_sight(start64, goal64)
shortest = shortest_path_lengths(room, start64, goal64)
for text in args.options:
    options = json.loads(text)
    began = time.time()
    trials = RouteTrials(run.module("navigate"), room, 1.0, "imagined", **options)
    path = np.stack([trials.trial(a, f)["path"] for a, f in zip(start, room.external_map(goal))])
    every = controller(path, goal64, shortest)
    behind = controller(path[blocked], goal64[blocked], shortest[blocked])
    print(json.dumps({"run": args.run, "options": options, "pairs": args.pairs, "seed": args.seed,
                      "behind_a_wall": int(blocked.sum()), "seconds": round(time.time() - began),
                      "all": round(every["error_mean"], 3), "all_sem": round(every["error_sem"], 3),
                      "behind": round(behind["error_mean"], 3),
                      "behind_sem": round(behind["error_sem"], 3),
                      "behind_spl": round(behind["spl"], 3)}), flush=True)
