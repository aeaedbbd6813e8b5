# Checkpoints at the end of every epoch: the last one (to resume) and the best by validation loss.
# Two callbacks, because Lightning's save_last only refreshes last.ckpt when a new best was saved.
# And the learning rate in TensorBoard (lr-Adam), each epoch.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@last: lightning.pytorch.callbacks.ModelCheckpoint
  - /schema@best: lightning.pytorch.callbacks.ModelCheckpoint
  - /schema@progress_bar: lightning.pytorch.callbacks.TQDMProgressBar
  - /schema@lr: lightning.pytorch.callbacks.LearningRateMonitor
  - _self_
last:
  dirpath: ${paths.stage_dir}/checkpoints
  filename: last
  monitor: null
  save_top_k: 1
  every_n_epochs: 1
  enable_version_counter: false
best:
  dirpath: ${paths.stage_dir}/checkpoints
  filename: best
  monitor: val/loss
  mode: min
  save_top_k: 1
  every_n_epochs: 1
  enable_version_counter: false
progress_bar:
  refresh_rate: 10
lr:
  logging_interval: epoch
