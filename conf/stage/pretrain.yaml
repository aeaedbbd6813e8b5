# @package _global_
# Section 3.3: vision predictive learning trains Enc/Dec^vision and the shared LSTM.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.PredictionStage
  - _self_
modality: vision   # the pretrain modality (a modality whose learnt_by is pretrain: conf/modalities/)
stage:
  name: pretrain
  modalities: ${cogmap_modalities:pretrain}   # modalities this stage can take (their learnt_by)
  requires: null                # the stage whose weights it starts from (init_from)
  schedule_key: pretrain        # its entry in `schedule` (epochs, n_train, steps, lr)
  module:
    modality: ${modality}
    trainable: [lstm, "encoders.${modality}", "decoders.${modality}"]
    prob_mask: ${mask.pretrain}
    # several rates in stretches, two maskings pulled together: the method's (conf/method/)
    train_masks: ${method.train_masks}
    mask_stretch: ${method.mask_stretch}
    align_weight: ${method.align_weight}
    encode_all: ${modalities.${modality}.encode_all}   # encode every frame, not only the kept ones (conf/modalities)
