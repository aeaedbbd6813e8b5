# @package _global_
# The default: the paper's data and architecture on a schedule that fits a 2-core CPU in about
# a quarter of an hour (measured: README). The map stage learns from 25-step walks: a map step
# costs ~10x a vision step, and with 20 % of its inputs given it rarely integrates over more.
schedule:
  pretrain: {epochs: 5}
  # lr 0.003 (paper: 0.001) for the new encoders and decoders: touch probe error 2.83 -> 1.55 in
  # 100 epochs (150 epochs at 0.003: 1.55 again). Hearing is learnt in a few epochs (probe 0.85
  # after 1, 0.64 after 10, no better after 100), touch needs about 90. Measured: README.
  extend_hearing: {epochs: 10, lr: 0.003}
  extend_touch: {epochs: 100, lr: 0.003}
  map: {epochs: 10, steps: 25}
  navigate: {epochs: 20}
