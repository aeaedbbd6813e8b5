# The 16 floor bumps; sequences start inside a bump region (Section 3.3).
name: touch
# Encode every frame and zero the masked ones after, as the paper does, so that batch norm
# normalises against all frames. Cheap for a small MLP, and it matters for touch: the kept frames
# are half walk starts, all on a bump (Section 3.3), unlike the frames the encoder sees later.
encode_all: true
datamodule:
  _target_: cogmap.data.TouchDataModule
  n_train: ${schedule.${stage.schedule_key}.n_train}
  n_val: ${data.n_val}
