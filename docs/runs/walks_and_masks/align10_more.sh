#!/bin/bash
# the pull at weight 1.0 on more seeds (16 epochs), each with its walk table (frozen code copy)
cd /tmp/frozen58; export PYTHONPATH=/tmp/frozen58; O=/work/main/outputs/w58; V=/work/main/.venv/bin
for s in "$@"; do
  n=align10_s$s
  $V/cogmap-train stage=pretrain seed=$s threads=1 walk=mixed 'mask.pretrain_mix=[0.0,0.5,0.9,0.99]' \
    mask.pretrain_stretch=25 mask.pretrain_align=1.0 schedule.pretrain.epochs=16 hydra.run.dir=$O/$n > $O/$n.log 2>&1
  $V/python /tmp/frozen58/docs/runs/walks_and_masks/walk_table.py $O/$n $O/${n}_walks.json >> $O/$n.log 2>&1
done
