# @package _global_
# The paper's ablations over 3 seeds as one multirun: the full model, no correspondence loss
# (Figure 8 (b)) and an LSTM not pretrained on vision (Figure 9), each on the quick schedule,
# two jobs at a time on a 2-core machine (one torch thread each), ending with the sweep's report:
#   cogmap-pipeline experiment=ablations
defaults:
  - quick
  - override /hydra/launcher: joblib
  - _self_
threads: 1
# The ablations differ only in the map stage: each seed's pretrain and extend stages are trained
# once and copied to the other two ablations (the job's directory's parent is the sweep's).
share_stages_dir: ${hydra:runtime.output_dir}/../shared_stages
hydra:
  mode: MULTIRUN
  launcher:
    n_jobs: 2
  sweeper:
    params:
      ablation: none,no_corr,random_lstm
      seed: 0,1,2
