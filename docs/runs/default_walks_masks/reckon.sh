#!/bin/bash
# reckoned_goal's navigate stage from each of the six default runs' map models (frozen code copy)
# (run from /tmp/frozenC, a copy of commit bcf7d73: git archive bcf7d73 | tar -x -C /tmp/frozenC)
cd /tmp/frozenC; export PYTHONPATH=/tmp/frozenC; V=/work/main/.venv/bin; W=/work/main/outputs/w58
for r in "$@"; do
  s=${r##*_s}
  $V/cogmap-train stage=navigate seed=$s threads=1 method=reckoned_goal init_from=$W/$r/map/model.pt \
    hydra.run.dir=$W/$r/navigate_reckoned_goal > $W/$r.reckoned.log 2>&1
done
