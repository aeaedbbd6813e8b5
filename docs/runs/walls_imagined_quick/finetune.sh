#!/bin/bash
# the sharp pretrained LSTM of the walled room (walks in sight) trained on: walks sent into the walls
# usage: finetune.sh NAME FROM_STAGE_DIR [overrides...]
cd /tmp/frozen57; export PYTHONPATH=/tmp/frozen57; V=/work/main/.venv/bin; O=/work/main/outputs/w57
name=$1; from=$2; shift 2
$V/cogmap-train stage=pretrain init_from=$from "$@" seed=0 threads=1 hydra.run.dir=$O/$name > $O/$name.log 2>&1
$V/python /work/main/docs/runs/walls_push_quick/measure.py $O/$name >> $O/screens.jsonl 2>> $O/$name.log
