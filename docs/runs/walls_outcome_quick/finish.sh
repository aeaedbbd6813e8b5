#!/bin/bash
# A walled-room run of the default before the walls stage (pretrain to map), finished with the
# walls stage and the navigate stage of this code, then its report and the planner's measure.
# usage: finish.sh SRC_RUN ROOM SEED DEST   (from a code copy: cd there, PYTHONPATH set)
set -e
src=$1; room=$2; s=$3; dest=$4; V=/work/main/.venv/bin
mkdir -p $dest
for part in pretrain extend_hearing extend_touch map machine.json; do cp -r $src/$part $dest/; done
$V/cogmap-train stage=walls room=$room seed=$s threads=1 init_from=$dest/map/model.pt hydra.run.dir=$dest/walls > $dest/walls.log 2>&1
$V/cogmap-train stage=navigate room=$room seed=$s threads=1 init_from=$dest/walls/model.pt hydra.run.dir=$dest/navigate > $dest/navigate.log 2>&1
$V/cogmap-report $dest > $dest/report.log 2>&1
$V/python /work/main/docs/runs/walls_imagined_quick/measure.py $dest > $dest/measure.json 2> $dest/measure.err
