# The external map: a 64x64 top view with the gray square on a virtual walk (Section 4.1).
name: map
datamodule:
  _target_: cogmap.data.MapDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
  # ours: only the walks are stored; each item's maps are drawn when read (under 1 ms for 101
  # maps, while the paper-scale data set would hold 1.2 GB as uint8)
  render_frames: true
