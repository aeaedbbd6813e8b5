# @package _global_
# The external map: a 64x64 top view with the gray square on a virtual walk (Section 4.1).
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@modalities.map.encoder: cogmap.models.ConvEncoder
  - /schema@modalities.map.decoder: cogmap.models.ConvDecoder
  - /schema@modalities.map.datamodule: cogmap.data.MapDataModule
  - _self_
modalities:
  map:
    sense: {_target_: cogmap.sim.senses.external_map, _partial_: true}
    learnt_by: map        # the pipeline stage that learns it: pretrain, extend or map
    encoder:   # Figure 7 (b): four convs (16, 32, 64, 64), zero padding
      in_shape: [3, 64, 64]
      channels: [16, 32, 64, 64]
      fc: [64, "${model.feature_size}"]
      loop: false
    decoder:   # Figure 7 (c): five convs (64, 32, 16, 16, 3)
      out_shape: [3, 64, 64]
      fc: [64, 64]
      channels: [64, 32, 16, 16, 3]
      start_channels: 64
      loop: false
      in_size: ${model.hidden_size}
    datamodule:  # the walks and the correspondence pairs (Section 4.2.1)
      n_train: ${schedule.${stage.schedule_key}.n_train}
      n_val: ${data.n_val}
      n_test: ${data.n_test}
      # ours: only the walks are stored; each item's maps are drawn when read (under 1 ms for
      # 101 maps, while the paper-scale data set would hold 1.2 GB as uint8)
      render_frames: true
      # ours: places where the goal error compares map and vision states, as many as the test walks
      goal_places: ${data.n_test}
# Its pipeline stage's schedule entry (the paper's: Section 4.3).
schedule:
  map: {epochs: 100, n_train: "${data.n_train}", steps: "${data.steps}", lr: 0.001}
