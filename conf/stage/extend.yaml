# @package _global_
# Section 3.3.1: hearing or touch with the pretrained LSTM frozen; only the new Enc/Dec train.
defaults:
  - override /modality: hearing
stage:
  name: extend
  modalities: [hearing, touch]
  requires: pretrain
  schedule_key: extend_${modality.name}   # hearing and touch each have their own schedule
  epochs: ${schedule.${stage.schedule_key}.epochs}
  module:
    _target_: cogmap.stages.PredictionStage
    modality: ${modality.name}
    trainable: ["encoders.${modality.name}", "decoders.${modality.name}"]
    prob_mask: ${mask.extend}
    encode_all: ${modality.encode_all}   # encode every frame, not only the kept ones (conf/modality)
    lr: ${schedule.${stage.schedule_key}.lr}
