# The 16 floor bumps; sequences start inside a bump region (Section 3.3).
name: touch
datamodule:
  _target_: cogmap.data.TouchDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
