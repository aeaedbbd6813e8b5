defaults:   # typed by its class's constructor and its writer's (cogmap/config/schema.py)
  - /schema@_here_: lightning.pytorch.loggers.TensorBoardLogger
  - _self_
save_dir: ${paths.stage_dir}
name: tb
version: ""
default_hp_metric: false
