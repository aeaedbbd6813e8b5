#!/bin/bash
# pretrain-stage screens of walks into walls, one thread each (frozen copy of HEAD at the start)
# usage: screen.sh NAME room=... [overrides...]
cd /tmp/frozen57; export PYTHONPATH=/tmp/frozen57b; V=/work/main/.venv/bin; O=/work/main/outputs/w57
name=$1; shift
$V/cogmap-train stage=pretrain "$@" seed=0 threads=1 hydra.run.dir=$O/$name > $O/$name.log 2>&1
$V/python /work/main/docs/runs/walls_push_quick/measure.py $O/$name >> $O/screens.jsonl 2>> $O/$name.log
