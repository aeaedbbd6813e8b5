seed: 0
modality: vision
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
schedule_name: paper
init_from: null
ckpt_path: null
threads: 1
report: true
share_stages_dir: null
schedule:
  navigate:
    epochs: 100
    n_train: 1000
    steps: 100
    lr: 0.001
  pretrain:
    epochs: 100
    n_train: 1000
    steps: 100
    lr: 0.001
  extend_hearing:
    epochs: 300
    n_train: 1000
    steps: 100
    lr: 0.001
  extend_touch:
    epochs: 300
    n_train: 1000
    steps: 100
    lr: 0.001
  map:
    epochs: 100
    n_train: 1000
    steps: 100
    lr: 0.001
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
room:
  _target_: cogmap.sim.Room
  half_size: 10.0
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
  feature_size: 64
  hidden_size: 128
  motion_size: 2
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
        start_channels: 64
        loop: true
        in_size: 128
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
        start_channels: 64
        loop: false
        in_size: 128
    motion_generator:
      _target_: cogmap.models.MotionGenerator
      feature_size: 64
      hidden_size: 128
      motion_size: 2
    navigator:
      _target_: cogmap.models.NavigationModule
      hidden_size: 128
      motion_size: 2
modalities:
  vision:
    sense:
      _target_: cogmap.sim.senses.vision
      _partial_: true
    learnt_by: pretrain
    encode_all: true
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
      start_channels: 64
      loop: true
      in_size: 128
    datamodule:
      _target_: cogmap.data.SequenceDataModule
      n_train: 1000
      n_val: 100
      n_test: 400
  hearing:
    sense:
      _target_: cogmap.sim.senses.hearing
      _partial_: true
    learnt_by: extend
    encode_all: true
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
      n_train: 1000
      n_val: 100
      n_test: 400
  touch:
    sense:
      _target_: cogmap.sim.senses.touch
      _partial_: true
    learnt_by: extend
    encode_all: true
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
      start: bump
      n_train: 1000
      n_val: 100
      n_test: 400
  map:
    sense:
      _target_: cogmap.sim.senses.external_map
      _partial_: true
    learnt_by: map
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
      start_channels: 64
      loop: false
      in_size: 128
    datamodule:
      _target_: cogmap.data.MapDataModule
      n_train: 1000
      n_val: 100
      n_test: 400
      render_frames: true
stage:
  name: pretrain
  modalities:
  - vision
  requires: null
  schedule_key: pretrain
  epochs: 100
  module:
    _target_: cogmap.stages.PredictionStage
    modality: vision
    trainable:
    - lstm
    - encoders.vision
    - decoders.vision
    prob_mask: 0.99
    encode_all: true
    lr: 0.001
    lr_schedule: constant
method:
  name: paper
  motion_generator: cogmap.models.MotionGenerator
  corr_grid: null
  corr_batch: null
  goal_settle_steps: 0
pretraining:
  name: sequential
ablation:
  name: none
  corr_weight: 1.0
  reset_lstm: false
diagnostic:
  name: none
  motion_source: gen
  unit_motion: false
  map_diagnostics: false
  goal_source: map
trainer:
  _target_: lightning.Trainer
  accelerator: cpu
  devices: 1
  precision: 32-true
  max_epochs: 100
  deterministic: true
  log_every_n_steps: 10
  check_val_every_n_epoch: 1
  limit_val_batches: null
  num_sanity_val_steps: 0
  enable_model_summary: false
  plugins:
  - _target_: cogmap.checkpoint_io.AtomicCheckpointIO
logger:
  _target_: lightning.pytorch.loggers.TensorBoardLogger
  save_dir: /work/main/outputs/paper_seed0/pretrain
  name: tb
  version: ''
  default_hp_metric: false
callbacks:
  last:
    _target_: lightning.pytorch.callbacks.ModelCheckpoint
    dirpath: /work/main/outputs/paper_seed0/pretrain/checkpoints
    filename: last
    monitor: null
    save_top_k: 1
    every_n_epochs: 1
    enable_version_counter: false
  best:
    _target_: lightning.pytorch.callbacks.ModelCheckpoint
    dirpath: /work/main/outputs/paper_seed0/pretrain/checkpoints
    filename: best
    monitor: val/loss
    mode: min
    save_top_k: 1
    every_n_epochs: 1
    enable_version_counter: false
  progress_bar:
    _target_: lightning.pytorch.callbacks.TQDMProgressBar
    refresh_rate: 10
paths:
  data_dir: data
  output_dir: /work/main/outputs/paper_seed0
  stage_dir: /work/main/outputs/paper_seed0/pretrain
