#!/bin/bash
# hearing and touch learnt on the pull's frozen LSTM (seed 21) at the same mix of rates, stretches and pull
cd /tmp/frozen58; export PYTHONPATH=/tmp/frozen58; O=/work/main/outputs/w58/ext_s21; V=/work/main/.venv/bin
for m in hearing touch; do
  $V/cogmap-train stage=extend modality=$m seed=21 threads=1 walk=mixed init_from=$O/pretrain/model.pt \
    'stage.module.train_masks=[0.0,0.5,0.9,0.99]' stage.module.mask_stretch=25 stage.module.align_weight=0.1 \
    hydra.run.dir=$O/extend_$m > $O/extend_$m.log 2>&1
  $V/python /tmp/frozen58/docs/runs/walks_and_masks/walk_table.py $O/extend_$m $O/${m}_walks.json $m >> $O/extend_$m.log 2>&1
done
