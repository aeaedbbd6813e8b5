#!/bin/bash
# Navigate-stage variants on the default's map models (seeds 0-2), one thread; choice on 1,000 val pairs.
cd /work/main
for seed in 0 1 2; do
  base=outputs/tab/paper_s$seed
  for v in const:constant:0.001 cos1:cosine:0.001 cos3:cosine:0.003; do
    IFS=: read name sched lr <<< "$v"
    out=outputs/nav53/s${seed}_$name
    [ -f $out/metrics.json ] && continue
    .venv/bin/cogmap-train stage=navigate seed=$seed threads=1 init_from=$base/map/model.pt \
      data.n_nav_val=1000 schedule.navigate.lr_schedule=$sched schedule.navigate.lr=$lr \
      hydra.run.dir=$out > $out.log 2>&1
  done
done
