# @package _global_
# Sound pressure of the four corner sources, one channel per frequency (Section 3.2).
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@modalities.hearing.encoder: cogmap.models.MLPEncoder
  - /schema@modalities.hearing.decoder: cogmap.models.MLPDecoder
  - /schema@modalities.hearing.datamodule: cogmap.data.SequenceDataModule
  - _self_
modalities:
  hearing:
    sense: {_target_: cogmap.sim.senses.hearing, _partial_: true}
    learnt_by: extend     # the pipeline stage that learns it: pretrain, extend or map
    # Encode every frame and zero the masked ones after, as the paper does, so that batch norm
    # normalises against all frames. For a small MLP it is faster than gathering the kept frames
    # (benchmarks/README.md); for hearing it changes little (a walk's first frame is like any
    # other), for touch a lot (conf/modalities/touch.yaml).
    encode_all: true
    encoder:   # Figure 3 (c): three fc of 64
      in_size: 4
      hidden: [64, 64, "${model.feature_size}"]
    decoder:   # Figure 3 (d)
      out_size: 4
      hidden: [64, 64]
      in_size: ${model.hidden_size}
    datamodule:
      n_train: ${schedule.${stage.schedule_key}.n_train}
      n_val: ${data.n_val}
      n_test: ${data.n_test}
# Its pipeline stage's schedule entry (the paper's: Section 3.3).
schedule:
  extend_hearing: {epochs: 300, n_train: "${data.n_train}", steps: "${data.steps}", lr: 0.001}
