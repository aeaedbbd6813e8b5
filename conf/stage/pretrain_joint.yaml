# @package _global_
# Footnote 1 of Section 3.3: the shared LSTM learns vision, hearing and touch simultaneously,
# instead of vision first and hearing and touch on the frozen LSTM. In a pipeline it replaces
# the pretrain and both extend stages: cogmap-pipeline pretraining=joint.
defaults:
  - override /modality: joint
stage:
  name: pretrain_joint
  modalities: [joint]
  requires: null
  schedule_key: pretrain
  epochs: ${schedule.${stage.schedule_key}.epochs}
  module:
    _target_: cogmap.stages.JointPredictionStage
    modalities: ${modality.modalities}
    trainable: [lstm, encoders.vision, decoders.vision, encoders.hearing, decoders.hearing,
                encoders.touch, decoders.touch]
    prob_mask: ${mask.pretrain}
    encode_all: ${modality.encode_all}
    lr: ${schedule.${stage.schedule_key}.lr}
