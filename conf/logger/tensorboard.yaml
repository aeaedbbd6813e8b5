_target_: lightning.pytorch.loggers.TensorBoardLogger
save_dir: ${paths.stage_dir}
name: tb
version: ""
default_hp_metric: false
