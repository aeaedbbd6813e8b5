#!/bin/bash
# whole pipelines of the default with walks sent into the walls, one thread each (frozen copy of HEAD)
cd /tmp/frozen57; export PYTHONPATH=/tmp/frozen57; V=/work/main/.venv/bin; O=/work/main/outputs/w57
for job in "$@"; do
  room=${job%_*}; s=${job##*_s}
  $V/cogmap-pipeline room=$room room.walk_into_walls=1.0 seed=$s threads=1 hydra.run.dir=$O/${room}_s$s > $O/${room}_s$s.log 2>&1
done
