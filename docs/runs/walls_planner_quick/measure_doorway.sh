#!/bin/bash
cd /tmp/frozenP; export PYTHONPATH=/tmp/frozenP OMP_NUM_THREADS=1; O=/work/main/outputs
for s in 0 1 22; do
  /work/main/.venv/bin/python /tmp/frozenP/docs/runs/walls_imagined_quick/measure.py $O/wo/fin_doorway_s$s > $O/w59/doorway_s$s.measure.json 2> $O/w59/doorway_s$s.measure.err
done
