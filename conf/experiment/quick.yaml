# @package _global_
# The default: a schedule that reaches the stage targets in the least time on a 2-core CPU.
# (Tuned by measurement; see README.)
schedule:
  pretrain: {epochs: 5}
  extend: {epochs: 10}
  map: {epochs: 5}
  navigate: {epochs: 20}
