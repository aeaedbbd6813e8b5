# Every run gets its own directory; microseconds keep two runs started in the same second apart.
run:
  dir: outputs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S.%f}
sweep:
  dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S.%f}
  subdir: ${hydra.job.num}_${cogmap_dirname:${hydra.job.override_dirname}}   # long names shortened (cogmap/commands/validate.py)
job:
  chdir: false
  config:
    override_dirname:   # job directory names: what the sweep varies, not where data lives
      exclude_keys: [paths.data_dir, threads, share_stages_dir, report]
callbacks:
  sweep_report:   # a multirun of cogmap-pipeline ends with DIR/report.md over all its jobs
    _target_: cogmap.commands.sweep.SweepReport
