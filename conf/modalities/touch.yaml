# @package _global_
# The 16 floor bumps; sequences start inside a bump region (Section 3.3).
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@modalities.touch.encoder: cogmap.models.MLPEncoder
  - /schema@modalities.touch.decoder: cogmap.models.MLPDecoder
  - /schema@modalities.touch.datamodule: cogmap.data.SequenceDataModule
  - _self_
modalities:
  touch:
    sense: {_target_: cogmap.sim.senses.touch, _partial_: true}
    learnt_by: extend     # the pipeline stage that learns it: pretrain, extend or map
    # Encode every frame and zero the masked ones after, as the paper does, so that batch norm
    # normalises against all frames. Cheap for a small MLP, and it matters for touch: the kept
    # frames are half walk starts, all on a bump (Section 3.3), unlike the frames the encoder
    # sees later.
    encode_all: true
    encoder:
      in_size: 16
      hidden: [64, 64, "${model.feature_size}"]
    decoder:
      out_size: 16
      hidden: [64, 64]
      in_size: ${model.hidden_size}
    datamodule:
      start: bump   # "the robot is placed in one of the bump regions at the initial step"
      n_train: ${schedule.${stage.schedule_key}.n_train}
      n_val: ${data.n_val}
      n_test: ${data.n_test}
# Its pipeline stage's schedule entry (the paper's: Section 3.3).
schedule:
  extend_touch: {epochs: 300, n_train: "${data.n_train}", steps: "${data.steps}", lr: 0.001}
