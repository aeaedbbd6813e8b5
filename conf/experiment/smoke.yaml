# @package _global_
# Seconds per stage, for tests: tiny data, one epoch.
schedule_name: smoke
schedule:
  pretrain: {epochs: 1}
  extend_hearing: {epochs: 1}
  extend_touch: {epochs: 1}
  extend: {epochs: 1}
  map: {epochs: 1}
  navigate: {epochs: 1}
  walls: {epochs: 1, n_train: 4, steps: 10}
data:
  n_train: 4
  n_val: 4
  n_test: 4
  steps: 10
  n_nav_train: 4
  n_nav_val: 4
  n_nav_test: 4
  batch_size: 2
trainer:
  log_every_n_steps: 1
callbacks:
  progress_bar: null
