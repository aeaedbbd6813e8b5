#!/bin/bash
# align_to=dark screens: pretrain at E epochs with its walk table (frozen code copy)
cd /tmp/frozenB; export PYTHONPATH=/tmp/frozenB; O=/work/main/outputs/d58; V=/work/main/.venv/bin
A=$1; E=$2; shift 2
for s in "$@"; do
  n=${A}${E}_s$s
  $V/cogmap-train stage=pretrain seed=$s threads=1 method=walks_and_masks method.align_to=$A \
    schedule.pretrain.epochs=$E hydra.run.dir=$O/$n > $O/$n.log 2>&1
  $V/python /tmp/frozenB/docs/runs/walks_and_masks/walk_table.py $O/$n $O/${n}_walks.json >> $O/$n.log 2>&1
done
