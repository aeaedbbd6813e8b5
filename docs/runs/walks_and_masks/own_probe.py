"""Whether states seen at mask 0 hold place on a read-out of their own: a probe fitted on each
mask rate's states of validation walks, read on test walks, beside the report's probe (fitted on the
run's saved held-out walks at its trained rate). One thread:
    .venv/bin/python docs/runs/walks_and_masks/own_probe.py <run or stage dir>"""
import sys

import numpy as np
import torch

import cogmap
from cogmap.api.generalisation import walk_features
from cogmap.api.probe import position_probe
from cogmap.api.walks import keep_mask
from cogmap.data import generate
from cogmap.config.walks import shipped_walk
from cogmap.measures.probe import fit_probe

torch.set_num_threads(1)
run = cogmap.load_run(sys.argv[1])
base = position_probe(run)
for name in ["random_destination", "wall_following"]:
    out = {}
    for split in ["val", "test"]:
        rng = generate.rng_for(run.config.data.seed, f"walks:{name}:vision", split)
        d = generate.walks(run.room, 50, 100, rng, "uniform", shipped_walk(name))
        f = walk_features(run, "vision", d["positions"]); m = torch.as_tensor(d["motions"])
        for rate in (0.0, 0.99):
            keep = keep_mask(run, "vision", rate, tuple(m.shape[:2]), seed=0)
            h, _ = run.net.lstm(f * keep.unsqueeze(-1).to(f.dtype), m)
            out[split, rate] = (h.numpy().reshape(-1, h.shape[-1]), d["positions"][:, 1:].reshape(-1, 2))
    for rate in (0.0, 0.99):
        p = fit_probe(*out["val", rate]); hs, pos = out["test", rate]
        own = np.linalg.norm(p.predict(hs) - pos, axis=1).mean()
        b = np.linalg.norm(base.read(hs) - pos, axis=1).mean()
        print(name, rate, "own probe", round(own, 3), "report probe", round(b, 3))
    # cross: probe fitted on 0.99 states of these walks, read mask-0 states
    p = fit_probe(*out["val", 0.99]); hs, pos = out["test", 0.0]
    print(name, "probe of 0.99 on 0", round(np.linalg.norm(p.predict(hs) - pos, axis=1).mean(), 3))
    h0, _ = out["test", 0.0]; h9, _ = out["test", 0.99]
    print(name, "state distance 0 vs 0.99", round(float(np.linalg.norm(h0 - h9, axis=1).mean()), 3), "norm", round(float(np.linalg.norm(h9, axis=1).mean()), 3))
