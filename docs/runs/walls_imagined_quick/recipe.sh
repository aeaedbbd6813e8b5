#!/bin/bash
# whole pipelines: walks sent into the walls with the paper's walk model, vision learnt at one mask
# rate of 0.9, no pull (the doorway's recipe of 2026-12-24), from a frozen copy of the code;
# THREADS=1 (the default, two jobs at once) or THREADS=2 (seed 22, alone)
cd /tmp/frozen57; export PYTHONPATH=/tmp/frozen57; V=/work/main/.venv/bin; O=/work/main/outputs/w57
for job in "$@"; do
  room=${job%_*}; s=${job##*_s}
  $V/cogmap-pipeline room=$room room.walk_into_walls=1.0 walk=random_destination "method.train_masks=[0.9]" method.align_weight=0 \
      seed=$s threads=${THREADS:-1} hydra.run.dir=$O/recipe_${room}_s$s > $O/recipe_${room}_s$s.log 2>&1
done
