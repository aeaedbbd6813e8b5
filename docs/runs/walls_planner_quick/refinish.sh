#!/bin/bash
# finish walled-room runs (pretrain..map of SRC) with this code copy's walls and navigate stages
# usage: refinish.sh SRC ROOM SEED DEST ...   (quads)
cd /tmp/frozenP; export PYTHONPATH=/tmp/frozenP OMP_NUM_THREADS=1
while [ $# -ge 4 ]; do
  date > $4.start; /tmp/frozenP/docs/runs/walls_outcome_quick/finish.sh $1 $2 $3 $4; date > $4.end
  shift 4
done
