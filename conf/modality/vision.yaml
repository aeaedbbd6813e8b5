# Omnidirectional RGB vision, 16x64 (Section 3.2).
name: vision
# Encode only the kept frames while training (about 2 in 100): a 3.7x faster step than the
# paper's encode-every-frame-then-mask (the same function in eval mode). Batch norm then
# normalises against the kept frames alone; for vision they look like any other frame, but
# per epoch it learns slower (probe 0.82 against 0.57 after 5 epochs; docs/findings.md, "Touch").
encode_all: false
datamodule:
  _target_: cogmap.data.VisionDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
