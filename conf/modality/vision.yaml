# Omnidirectional RGB vision, 16x64 (Section 3.2).
name: vision
# Encode only the kept frames while training (about 2 in 100): 8x faster than the paper's
# encode-every-frame-then-mask. Batch norm then normalises against the kept frames alone, which
# for vision are an unbiased sample of the walk's frames (measured: README, "Batch norm").
encode_all: false
datamodule:
  _target_: cogmap.data.VisionDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
