#!/bin/bash
# whole pipelines on the pull at weight 1.0, each reusing its screen's pretrain stage; then seed 0's screen and pipeline
cd /tmp/frozen58; export PYTHONPATH=/tmp/frozen58; O=/work/main/outputs/w58; V=/work/main/.venv/bin
A="walk=mixed mask.pretrain_mix=[0.0,0.5,0.9,0.99] mask.pretrain_stretch=25 mask.pretrain_align=1.0 schedule.pretrain.epochs=16"
pipe() {
  mkdir -p $O/pipe_align10_s$1 && cp -r $O/align10_s$1 $O/pipe_align10_s$1/pretrain
  $V/cogmap-pipeline seed=$1 threads=1 $A hydra.run.dir=$O/pipe_align10_s$1 > $O/pipe_align10_s$1.log 2>&1
}
pipe 22
/work/main/outputs/w58/align10_more.sh 0
pipe 0
pipe 1
