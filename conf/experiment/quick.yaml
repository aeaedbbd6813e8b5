# @package _global_
# The default: the paper's data and architecture on a schedule that fits a 2-core CPU in about
# a quarter of an hour (measured: README). The map stage learns from 25-step walks: a map step
# costs ~10x a vision step, and with 20 % of its inputs given it rarely integrates over more.
schedule_name: quick
schedule:
  pretrain: {epochs: 5}
  # lr 0.003 (paper: 0.001) for the new encoders and decoders: touch is near its floor after
  # 20-30 epochs (probe 0.94, 1.10, 0.82 after 40 on seeds 0-2; 0.91 after 100 on seed 0; at lr
  # 0.001, 1.16 after 50). Hearing is learnt in a few epochs (probe 0.85 after 1, 0.64 after 10,
  # no better after 100). Measured: docs/findings.md.
  extend_hearing: {epochs: 10, lr: 0.003}
  extend_touch: {epochs: 40, lr: 0.003}
  map: {epochs: 10, steps: 25}
  navigate: {epochs: 20}
# 400 held-out walks (the paper: 100) for every stage's figures: with 100, which walks are held
# out moves the touch probe error by up to 0.5 units for one and the same model (1.62 on seed 0's
# 100 walks, 1.22-1.29 on three sets of 400; docs/findings.md). Navigation keeps the paper's 100 pairs.
data:
  n_val: 400
# The per-epoch validation curves read the first 10 batches: 100 walks (and all 100 navigation
# pairs), so that the larger held-out set costs only the final evaluation.
trainer:
  limit_val_batches: 10
