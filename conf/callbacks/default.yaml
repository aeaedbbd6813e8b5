# Checkpoints at the end of every epoch: the last one (to resume) and the best by validation loss.
# Two callbacks, because Lightning's save_last only refreshes last.ckpt when a new best was saved.
last:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.stage_dir}/checkpoints
  filename: last
  monitor: null
  save_top_k: 1
  every_n_epochs: 1
  enable_version_counter: false
best:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.stage_dir}/checkpoints
  filename: best
  monitor: val/loss
  mode: min
  save_top_k: 1
  every_n_epochs: 1
  enable_version_counter: false
progress_bar:
  _target_: lightning.pytorch.callbacks.TQDMProgressBar
  refresh_rate: 10
