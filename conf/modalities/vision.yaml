# @package _global_
# Omnidirectional RGB vision, 16x64 (Section 3.2): learnt first, it trains the shared LSTM.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@modalities.vision.encoder: cogmap.models.ConvEncoder
  - /schema@modalities.vision.decoder: cogmap.models.ConvDecoder
  - /schema@modalities.vision.datamodule: cogmap.data.SequenceDataModule
  - _self_
modalities:
  vision:
    sense: {_target_: cogmap.sim.senses.vision, _partial_: true}
    learnt_by: pretrain   # the pipeline stage that learns it: pretrain, extend or map
    # Encode only the kept frames while training (about 2 in 100): a 3.7x faster step than the
    # paper's encode-every-frame-then-mask (the same function in eval mode). Batch norm then
    # normalises against the kept frames alone; for vision they look like any other frame, but
    # per epoch it learns slower (probe 0.82 against 0.57 after 5 epochs; docs/findings.md, "Touch").
    encode_all: false
    encoder:   # Figure 3 (a): three 3x3 convs, 2x2 max pooling, two fc of 64; loop padding
      in_shape: [3, 16, 64]
      channels: [16, 32, 64]
      fc: [64, "${model.feature_size}"]
      loop: true
    decoder:   # Figure 3 (b): fc 64, 64, then to the first feature map; convs (32, 16, 16, 3)
      out_shape: [3, 16, 64]
      fc: [64, 64]
      channels: [32, 16, 16, 3]
      start_channels: 64
      loop: true
      in_size: ${model.hidden_size}
    datamodule:
      n_train: ${schedule.${stage.schedule_key}.n_train}
      n_val: ${data.n_val}
      n_test: ${data.n_test}
# Its pipeline stage's schedule entry (the paper's: Section 3.3).
schedule:
  pretrain: {epochs: 100, n_train: "${data.n_train}", steps: "${data.steps}", lr: 0.001}
