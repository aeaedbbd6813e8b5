defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@_here_: lightning.Trainer
  - _self_
accelerator: cpu
devices: 1
precision: 32-true
max_epochs: ${stage.epochs}
deterministic: true
log_every_n_steps: 10
check_val_every_n_epoch: 1
limit_val_batches: null       # all held-out batches each epoch; experiment=quick reads 10 (the final figures read them all)
num_sanity_val_steps: 0
enable_model_summary: false
# Checkpoints written whole beside their place, then renamed into it (cogmap/runs/checkpoint_io.py):
# Lightning's own writer copies them over the old one, and a full disk leaves a truncated one.
plugins:
  - _target_: cogmap.runs.checkpoint_io.AtomicCheckpointIO
