schedule:
  pretrain:
    epochs: 16
    n_train: 1000
    steps: 100
    lr: 0.003
    lr_schedule: cosine
  extend_hearing:
    epochs: 5
    n_train: 1000
    steps: 100
    lr: 0.003
    lr_schedule: cosine
  extend_touch:
    epochs: 20
    n_train: 1000
    steps: 100
    lr: 0.01
    lr_schedule: cosine
  map:
    epochs: 4
    n_train: 1000
    steps: 25
    lr: 0.001
    lr_schedule: constant
  extend:
    epochs: 20
    n_train: 1000
    steps: 100
    lr: 0.01
    lr_schedule: cosine
  navigate:
    epochs: 20
    n_train: 1000
    steps: 100
    lr: 0.001
    lr_schedule: constant
room:
  _target_: cogmap.sim.Room
  half_size: 10.0
  inner_walls: []
  inner_wall_colors: []
  obstacles: []
  obstacle_colors: []
  image_height: 16
  image_width: 64
  camera_height: 1.0
  wall_height: 4.0
  vertical_fov_deg: 80.0
  view_center_deg: 5.0
  supersample: 4
  corner_width: 3.0
  wall_shading: 0.4
  corners:
  - - -10.0
    - 10.0
  - - 10.0
    - 10.0
  - - -10.0
    - -10.0
  - - 10.0
    - -10.0
  corner_colors:
  - - 1.0
    - 0.0
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  - - 0.0
    - 0.8
    - 0.0
  - - 1.0
    - 0.9
    - 0.0
  wall_color:
  - 0.85
  - 0.85
  - 0.85
  floor_color:
  - 0.45
  - 0.33
  - 0.22
  sky_color:
  - 0.55
  - 0.75
  - 0.95
  sound_sources:
  - - 10.0
    - 10.0
  - - 10.0
    - -10.0
  - - -10.0
    - 10.0
  - - -10.0
    - -10.0
  sound_decay: 10.0
  bumps:
  - - 9.0
    - 9.0
  - - 7.0
    - 9.0
  - - 9.0
    - 7.0
  - - 7.0
    - 7.0
  - - -9.0
    - 9.0
  - - -7.0
    - 9.0
  - - -9.0
    - 7.0
  - - -7.0
    - 7.0
  - - -9.0
    - -9.0
  - - -7.0
    - -9.0
  - - -9.0
    - -7.0
  - - -7.0
    - -7.0
  - - 9.0
    - -9.0
  - - 7.0
    - -9.0
  - - 9.0
    - -7.0
  - - 7.0
    - -7.0
  bump_radius: 3.0
  map_size: 64
  map_border_px: 3
  map_corner_px: 12
  map_square_size: 2.0
  map_floor_color:
  - 1.0
  - 1.0
  - 1.0
  map_wall_color:
  - 0.0
  - 0.0
  - 0.0
  map_square_color:
  - 0.5
  - 0.5
  - 0.5
  walk_margin: 1.0
  step_length: 1.0
  wall_clearance: 0.001
  walk_into_walls: 0.0
  wall_push_steps: 0
  correspondence_positions:
  - - 5.0
    - 5.0
  - - 5.0
    - -5.0
  - - -5.0
    - 5.0
  - - -5.0
    - -5.0
model:
  net:
    _target_: cogmap.models.CogMap
    lstm:
      _target_: cogmap.models.SharedLSTM
      feature_size: 64
      motion_size: 2
      hidden_size: 128
    encoders:
      vision:
        _target_: cogmap.models.ConvEncoder
        in_shape:
        - 3
        - 16
        - 64
        channels:
        - 16
        - 32
        - 64
        fc:
        - 64
        - 64
        loop: true
        channels_last: true
        relu_after_pool: true
        compact_pool: true
        centre_input: false
      hearing:
        _target_: cogmap.models.MLPEncoder
        in_size: 4
        hidden:
        - 64
        - 64
        - 64
      touch:
        _target_: cogmap.models.MLPEncoder
        in_size: 16
        hidden:
        - 64
        - 64
        - 64
      map:
        _target_: cogmap.models.ConvEncoder
        in_shape:
        - 3
        - 64
        - 64
        channels:
        - 16
        - 32
        - 64
        - 64
        fc:
        - 64
        - 64
        loop: false
        channels_last: true
        relu_after_pool: true
        compact_pool: true
        centre_input: false
    decoders:
      vision:
        _target_: cogmap.models.ConvDecoder
        out_shape:
        - 3
        - 16
        - 64
        fc:
        - 64
        - 64
        channels:
        - 32
        - 16
        - 16
        - 3
        loop: true
        in_size: 128
        start_channels: 64
        channels_last: true
        phase_upsample: true
      hearing:
        _target_: cogmap.models.MLPDecoder
        out_size: 4
        hidden:
        - 64
        - 64
        in_size: 128
      touch:
        _target_: cogmap.models.MLPDecoder
        out_size: 16
        hidden:
        - 64
        - 64
        in_size: 128
      map:
        _target_: cogmap.models.ConvDecoder
        out_shape:
        - 3
        - 64
        - 64
        fc:
        - 64
        - 64
        channels:
        - 64
        - 32
        - 16
        - 16
        - 3
        loop: false
        in_size: 128
        start_channels: 64
        channels_last: true
        phase_upsample: true
    motion_generator:
      _target_: cogmap.models.KeypointMotionGenerator
      feature_size: 64
      hidden_size: 128
      motion_size: 2
      frame_shape:
      - 3
      - 64
      - 64
      channels: 8
      momentum: 0.1
      lr_scale: 30.0
      stamp_size: 7
      frames_per_step: 100
    navigator:
      _target_: cogmap.models.NavigationModule
      hidden_size: 128
      motion_size: 2
  feature_size: 64
  hidden_size: 128
  motion_size: 2
modalities:
  vision:
    encoder:
      _target_: cogmap.models.ConvEncoder
      in_shape:
      - 3
      - 16
      - 64
      channels:
      - 16
      - 32
      - 64
      fc:
      - 64
      - 64
      loop: true
      channels_last: true
      relu_after_pool: true
      compact_pool: true
      centre_input: false
    decoder:
      _target_: cogmap.models.ConvDecoder
      out_shape:
      - 3
      - 16
      - 64
      fc:
      - 64
      - 64
      channels:
      - 32
      - 16
      - 16
      - 3
      loop: true
      in_size: 128
      start_channels: 64
      channels_last: true
      phase_upsample: true
    datamodule:
      _target_: cogmap.data.SequenceDataModule
      modality: null
      sense: null
      start: uniform
      render_frames: false
      n_train: 1000
      n_val: 100
      n_test: 400
    sense:
      _target_: cogmap.sim.senses.vision
      _partial_: true
    learnt_by: pretrain
    encode_all: false
  hearing:
    encoder:
      _target_: cogmap.models.MLPEncoder
      in_size: 4
      hidden:
      - 64
      - 64
      - 64
    decoder:
      _target_: cogmap.models.MLPDecoder
      out_size: 4
      hidden:
      - 64
      - 64
      in_size: 128
    datamodule:
      _target_: cogmap.data.SequenceDataModule
      modality: null
      sense: null
      start: uniform
      render_frames: false
      n_train: 1000
      n_val: 100
      n_test: 400
    sense:
      _target_: cogmap.sim.senses.hearing
      _partial_: true
    learnt_by: extend
    encode_all: true
  touch:
    encoder:
      _target_: cogmap.models.MLPEncoder
      in_size: 16
      hidden:
      - 64
      - 64
      - 64
    decoder:
      _target_: cogmap.models.MLPDecoder
      out_size: 16
      hidden:
      - 64
      - 64
      in_size: 128
    datamodule:
      _target_: cogmap.data.SequenceDataModule
      modality: null
      sense: null
      start: bump
      render_frames: false
      n_train: 1000
      n_val: 100
      n_test: 400
    sense:
      _target_: cogmap.sim.senses.touch
      _partial_: true
    learnt_by: extend
    encode_all: true
  map:
    encoder:
      _target_: cogmap.models.ConvEncoder
      in_shape:
      - 3
      - 64
      - 64
      channels:
      - 16
      - 32
      - 64
      - 64
      fc:
      - 64
      - 64
      loop: false
      channels_last: true
      relu_after_pool: true
      compact_pool: true
      centre_input: false
    decoder:
      _target_: cogmap.models.ConvDecoder
      out_shape:
      - 3
      - 64
      - 64
      fc:
      - 64
      - 64
      channels:
      - 64
      - 32
      - 16
      - 16
      - 3
      loop: false
      in_size: 128
      start_channels: 64
      channels_last: true
      phase_upsample: true
    datamodule:
      _target_: cogmap.data.MapDataModule
      goal_places: 400
      modality: null
      sense: null
      start: uniform
      render_frames: true
      n_train: 1000
      n_val: 100
      n_test: 400
    sense:
      _target_: cogmap.sim.senses.external_map
      _partial_: true
    learnt_by: map
stage:
  module:
    _target_: cogmap.stages.PredictionStage
    modality: vision
    trainable:
    - lstm
    - encoders.vision
    - decoders.vision
    prob_mask: 0.99
    lr: 0.003
    reset: []
    encode_all: false
    lr_schedule: cosine
    train_masks:
    - 0.0
    - 0.5
    - 0.9
    - 0.99
    shown_at_walls: 0.0
    mask_stretch: 25.0
    align_weight: 1.0
  name: pretrain
  modalities:
  - vision
  requires: null
  schedule_key: pretrain
  epochs: 16
modality: vision
seed: 0
pipeline:
- - pretrain
  - pretrain
  - vision
- - extend_hearing
  - extend
  - hearing
- - extend_touch
  - extend
  - touch
- - map
  - map
  - map
- - navigate
  - navigate
  - navigation
schedule_name: quick
mask:
  pretrain: 0.99
  extend: 0.99
  map: 0.8
data:
  n_train: 1000
  n_val: 100
  n_test: 400
  steps: 100
  n_nav_train: 1000
  n_nav_val: 100
  n_nav_test: 1000
  batch_size: 10
  seed: 0
  num_workers: 0
  walk:
    _target_: cogmap.sim.walk_models.MixedWalk
    walks:
    - random_destination
    - variable_speed
    - smooth_turning
    - wall_following
method:
  _target_: cogmap.method.Method
  name: cogmap
  train_masks:
  - 0.0
  - 0.5
  - 0.9
  - 0.99
  mask_stretch: 25.0
  align_weight: 1.0
  corr_grid: null
  corr_batch: 100
  corr_weight: 1.0
  walk_start: from_pair
  pair_weight: 10.0
  pair_batch: 12
  consistency_weight: 30.0
  consistency_target: vision_from_pair
  path_weight: 1.0
  goal_weight: 30.0
  goal_batch: 100
  goal_route: held
  goal_feed_steps: 2
  goal_settle_steps: 5
  pair_gain: false
  start_feed_steps: 2
  start_settle_steps: 5
pretraining:
  name: sequential
ablation:
  _target_: cogmap.method.Ablation
  name: none
  correspondence: true
  reset_lstm: false
diagnostic:
  _target_: cogmap.method.Diagnostic
  name: none
  motion_source: gen
  unit_motion: false
  goal_source: map
trainer:
  _target_: lightning.Trainer
  precision: 32-true
  fast_dev_run: false
  max_epochs: 16
  min_epochs: null
  max_steps: -1
  min_steps: null
  max_time: null
  limit_train_batches: null
  limit_val_batches: null
  limit_test_batches: null
  limit_predict_batches: null
  overfit_batches: 0.0
  val_check_interval: null
  check_val_every_n_epoch: 1
  num_sanity_val_steps: 0
  log_every_n_steps: 10
  enable_checkpointing: null
  enable_progress_bar: null
  enable_model_summary: false
  accumulate_grad_batches: 1
  gradient_clip_val: null
  gradient_clip_algorithm: null
  deterministic: true
  benchmark: null
  inference_mode: true
  use_distributed_sampler: true
  profiler: null
  detect_anomaly: false
  barebones: false
  sync_batchnorm: false
  reload_dataloaders_every_n_epochs: 0
  default_root_dir: null
  enable_autolog_hparams: true
  model_registry: null
