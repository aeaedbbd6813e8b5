#!/bin/bash
# method=walks_and_masks (the pull at 1.0) as shipped, whole pipelines on more seeds, one core (frozen copy of e33bba0)
cd /tmp/frozen_e33; export PYTHONPATH=/tmp/frozen_e33; O=/work/main/outputs/w58; V=/work/main/.venv/bin
for s in "$@"; do
  $V/cogmap-pipeline method=walks_and_masks schedule.pretrain.epochs=16 seed=$s threads=1 \
    hydra.run.dir=$O/method_s$s > $O/method_s$s.log 2>&1
done
