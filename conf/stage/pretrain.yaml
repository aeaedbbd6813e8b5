# Section 3.3: vision predictive learning trains Enc/Dec^vision and the shared LSTM.
name: pretrain
modalities: ${cogmap_modalities:pretrain}   # modalities this stage can take (their learnt_by)
requires: null                # the stage whose weights it starts from (init_from)
schedule_key: pretrain        # its entry in `schedule` (epochs, n_train, steps, lr)
epochs: ${schedule.${stage.schedule_key}.epochs}
module:
  _target_: cogmap.stages.PredictionStage
  modality: ${modality}
  trainable: [lstm, "encoders.${modality}", "decoders.${modality}"]
  prob_mask: ${mask.pretrain}
  encode_all: ${modalities.${modality}.encode_all}   # encode every frame, not only the kept ones (conf/modalities)
  lr: ${schedule.${stage.schedule_key}.lr}
  lr_schedule: ${oc.select:schedule.${stage.schedule_key}.lr_schedule,constant}   # constant (the paper's) or cosine
