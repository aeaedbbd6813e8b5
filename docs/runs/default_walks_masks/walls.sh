#!/bin/bash
# the default in the walled rooms: whole pipelines (frozen code copy), one thread
# (run from /tmp/frozenC, a copy of commit bcf7d73: git archive bcf7d73 | tar -x -C /tmp/frozenC)
cd /tmp/frozenC; export PYTHONPATH=/tmp/frozenC; V=/work/main/.venv/bin; O=/work/main/outputs/dw
for job in "$@"; do
  room=${job%_*}; s=${job##*_s}
  $V/cogmap-pipeline room=$room seed=$s threads=1 hydra.run.dir=$O/${room}_s$s > $O/${room}_s$s.log 2>&1
done
