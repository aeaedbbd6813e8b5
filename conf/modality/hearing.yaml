# Sound pressure of the four corner sources, one channel per frequency (Section 3.2).
name: hearing
datamodule:
  _target_: cogmap.data.HearingDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
