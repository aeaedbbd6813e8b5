# @package _global_
# The default: a schedule that reaches the stage targets in the least time on a 2-core CPU.
# (Tuned by measurement; see README.)
schedule:
  pretrain: {epochs: 20}
  extend: {epochs: 20}
  map: {epochs: 10}
  navigate: {epochs: 20}
