# Primary config of cogmap-train (one stage) and cogmap-pipeline (all stages in order).
# The paper's numbers live in the groups below and in this file; an experiment overrides them.
defaults:
  - schedule_schema   # the types of each `schedule` entry (cogmap/config/schedule.py)
  - room: paper
  - model: cogmap
  # The run's modalities, each one unit (conf/modalities/<m>.yaml: its sense, encoder, decoder,
  # data and schedule entry); their order is the pipeline's within a stage kind and the reports'.
  - modalities: [vision, hearing, touch, map]
  - stage: pretrain
  # This file's values, after the stage's file: its `stage` node (what every stage reads from
  # its schedule entry) goes over the stage's schema (cogmap/config/schema.py).
  - _self_
  - data_schema   # the types of `data` (cogmap/data/config.py)
  - walk: random_destination   # data.walk: how the robot moves (conf/walk/; the paper's)
  - method: cogmap      # cogmap's method; method=paper: the paper's exactly (conf/method/)
  - pretraining: sequential   # or joint: the pretrain and extend modalities at once (cogmap-pipeline)
  - ablation: none
  - diagnostic: none    # a research probe on top of the method (conf/diagnostic/)
  - trainer: cpu
  - logger: tensorboard
  - callbacks: default
  - paths: default
  - hydra: default
  - experiment: quick

seed: 0
# The modality the stage learns, a key of `modalities`, is the stage file's (`modality`: stage=map
# learns map); cogmap-train stage=extend modality=touch picks one of the stage's.
# Every stage's epochs, learning rate and its decay are its schedule entry's (below): a stage
# file names its entry (stage.schedule_key) and its own numbers only.
stage:
  epochs: ${schedule.${stage.schedule_key}.epochs}
  module:
    lr: ${schedule.${stage.schedule_key}.lr}
    lr_schedule: ${schedule.${stage.schedule_key}.lr_schedule}   # constant (the paper's) or cosine
# The pipeline's steps, [summary key, stage, modality], in order: the pretrain modality, each
# extend modality, the map, navigation; with pretraining=joint one joint stage replaces the
# pretrain and extend steps. Derived from the modalities' learnt_by (cogmap/commands/validate.py).
pipeline: ${cogmap_pipeline:${pretraining.name}}
# The schedule's name, as reports show it (each experiment sets its own).
schedule_name: paper
# Weights from an earlier stage (a model.pt that stage wrote). Not the same as resuming:
# resuming (ckpt_path, or a run directory that already holds checkpoints/last.ckpt) continues
# the same stage with its optimizer and epoch counter.
init_from: null
ckpt_path: null
# Threads for torch on this process (null: torch's default). Sweeps set it so that parallel jobs
# do not oversubscribe the cores.
threads: null
# Whether cogmap-pipeline ends with the run's report (report.md, figures/, tb_report/); with
# false, `cogmap-report <run dir>` writes it later. A multirun's sweep report is written either way.
report: true
# Where cogmap-pipeline publishes finished stages for other runs with the identical stage (same
# config, seed and starting weights) to copy instead of training again; null: no sharing.
# experiment=ablations shares the pretrain and extend stages across the three ablations of a seed.
share_stages_dir: null

# Per pipeline stage (the keys of summary.json): epochs, training sequences, their length and
# Adam's learning rate. The paper's schedule (Sections 3.3, 4.3, 5.2: lr 0.001 throughout);
# experiments override it. A stage config names its entry (stage.schedule_key). Each modality's
# file adds the entry of the stage that learns it (pretrain, extend_<m>, map).
schedule:
  # An extend stage of a modality that brings no entry of its own (one's own): the paper's
  # hearing and touch schedule.
  extend: {epochs: 300, n_train: "${data.n_train}", steps: "${data.steps}", lr: 0.001}
  navigate: {epochs: 100, n_train: "${data.n_nav_train}", steps: "${data.steps}", lr: 0.001}
  # Ours (a room with walls): the outcome of a motion, on walks pressed into the walls. Half-length
  # walks: the dark stretches a mask of 0.9 leaves are about ten steps.
  walls: {epochs: 12, n_train: 2000, steps: 50, lr: 0.003, lr_schedule: cosine}

# How often a step's input is hidden from the shared LSTM, per stage (Sections 3.3, 4.3): the
# map stage's footnote says learning fails at 0.99 there (cogmap-pipeline -m mask.map=0.8,0.99).
mask:
  pretrain: 0.99
  extend: 0.99
  map: 0.8
  walls: 0.9   # ours: the outcome of a motion is what the dark steps need

# Dataset sizes (Sections 3.3, 4.3, 5.2).
data:
  n_train: 1000       # sequences per modality
  n_val: 100          # held-out sequences: per-epoch monitoring (what a choice may look at)
  n_test: 400         # ours: test sequences, read only by each stage's final figures
  steps: 100          # steps per sequence (101 frames)
  n_nav_train: 1000   # navigation (start vision, goal map) pairs
  n_nav_val: 100      # held-out navigation pairs: per-epoch monitoring
  n_nav_test: 1000    # ours: test pairs for the final navigation figures (standard error ~0.02)
  batch_size: 10
  seed: ${seed}       # the simulated walks; set apart from `seed` to tell data noise from training noise
  num_workers: 0
