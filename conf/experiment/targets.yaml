# @package _global_
# NOT the paper's method: the one configuration found so far that meets every stage target of
# issue 3 (on 3 of seeds 0-3; docs/findings.md, "What it would take"). It is the quick
# schedule with three changes to the method and a longer schedule:
#   - Gen^m in displacement form, m_t = g(f_{t+1}) - g(f_t), and L_corr on a 10 x 10 grid of
#     places instead of the paper's 4 pairs (diagnostic=displacement_dense), so that Gen^m's
#     motions cannot code where the square is;
#   - the goal state settled for T_nav steps without input before L_nav compares it
#     (diagnostic.goal_settle_steps), so that L_nav's minimum is at the goal;
#   - the paper's 100 pretraining epochs (the map stage needs a well-pretrained LSTM), touch for
#     100 epochs on it at lr 0.01, and 20 map epochs.
# About 1.5 h per seed on a 2-core CPU. Reports label its runs
# "displacement_dense+goal_settle_steps=30", never as the paper's method. The figures in the
# README come from `cogmap-pipeline experiment=targets threads=1 seed=S`.
defaults:
  - quick
  - override /diagnostic: displacement_dense
  - _self_
diagnostic:
  goal_settle_steps: 30   # = T_nav (conf/stage/navigate.yaml)
schedule:
  pretrain: {epochs: 100}
  # On a 100-epoch LSTM the touch encoder can sit on a plateau at quick's lr 0.003 (seed 0:
  # 2.73 after 100 epochs; 2.63 at the paper's 0.001). At 0.01 it leaves it within ~10 epochs on
  # every seed tried: 0.55, 0.72, 0.64, 0.54 on seeds 0-3 (docs/findings.md, "What it would take").
  extend_touch: {epochs: 100, lr: 0.01}
  map: {epochs: 20}
