# The external map: a 64x64 top view with the gray square on a virtual walk (Section 4.1).
name: map
datamodule:
  _target_: cogmap.data.MapDataModule
  n_train: ${schedule.${stage.name}.n_train}
  n_val: ${data.n_val}
