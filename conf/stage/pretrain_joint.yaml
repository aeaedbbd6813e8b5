# @package _global_
# Footnote 1 of Section 3.3: the shared LSTM learns vision, hearing and touch simultaneously,
# instead of vision first and hearing and touch on the frozen LSTM. In a pipeline it replaces
# the pretrain and all extend stages: cogmap-pipeline pretraining=joint. Its modalities are those
# learnt by pretrain and extend (conf/modalities/), each with its own settings.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.JointPredictionStage
  - /schema@stage.datamodule: cogmap.data.JointDataModule
  - _self_
modality: joint
stage:
  name: pretrain_joint
  modalities: [joint]
  requires: null
  schedule_key: pretrain
  # Each batch holds one batch of each modality's walks: the data of each modality in `parts`,
  # as its own stage would read it (its file's datamodule and sense), in one data module.
  parts: ${cogmap_modalities:pretrain,extend}
  module:
    modalities: ${stage.parts}
    trainable: [lstm]   # and each of its modalities' encoder and decoder
    prob_mask: ${mask.pretrain}
    # several rates in stretches, two maskings pulled together: the method's (conf/method/)
    train_masks: ${method.train_masks}
    mask_stretch: ${method.mask_stretch}
    align_weight: ${method.align_weight}
    encode_all: ${cogmap_each:encode_all,pretrain,extend}   # as each modality's file sets it (and says why)
