# Sound pressure of the four corner sources, one channel per frequency (Section 3.2).
name: hearing
# Encode every frame and zero the masked ones after, as the paper does, so that batch norm
# normalises against all frames. For a small MLP it is faster than gathering the kept frames
# (benchmarks/README.md); for hearing it changes little (a walk's first frame is like any other),
# for touch a lot (conf/modality/touch.yaml).
encode_all: true
datamodule:
  _target_: cogmap.data.HearingDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
