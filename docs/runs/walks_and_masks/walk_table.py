"""The report's table of other walks and mask rates for one run or stage directory, one modality:
    .venv/bin/python docs/runs/walks_and_masks/walk_table.py <run or stage dir> <out.json> [modality]
(one thread; prints walk, mask rate, mean error, error at step 10, error at the last step)."""
import json
import sys

import torch

import cogmap

torch.set_num_threads(1)
run = cogmap.load_run(sys.argv[1])
table = run.walk_generalisation(sys.argv[3] if len(sys.argv) > 3 else "vision")
for r in table["rows"]:
    print(r["walk"], r["mask"], round(r["error"], 3), round(r["error_step_10"], 3),
          round(r["error_last_step"], 3))
json.dump(table, open(sys.argv[2], "w"), indent=1)
