# @package _global_
# Section 3.3.1: hearing or touch with the pretrained LSTM frozen; only the new Enc/Dec train.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.PredictionStage
  - _self_
modality: hearing   # cogmap-train stage=extend alone; the pipeline runs each extend modality
stage:
  name: extend
  modalities: ${cogmap_modalities:extend}   # modalities this stage can take (their learnt_by)
  requires: pretrain
  # each extend modality's own entry; a modality that brings none: the experiment's `extend`
  schedule_key: ${cogmap_schedule_key:extend_${modality}}
  module:
    modality: ${modality}
    trainable: ["encoders.${modality}", "decoders.${modality}"]
    prob_mask: ${mask.extend}
    encode_all: ${modalities.${modality}.encode_all}   # encode every frame, not only the kept ones (conf/modalities)
