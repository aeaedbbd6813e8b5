# Omnidirectional RGB vision, 16x64 (Section 3.2).
name: vision
datamodule:
  _target_: cogmap.data.VisionDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
