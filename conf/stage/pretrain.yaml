# Section 3.3: vision predictive learning trains Enc/Dec^vision and the shared LSTM.
name: pretrain
modalities: [vision]          # modalities this stage can take
requires: null                # the stage whose weights it starts from (init_from)
epochs: ${schedule.pretrain.epochs}
module:
  _target_: cogmap.stages.PredictionStage
  modality: ${modality.name}
  trainable: [lstm, "encoders.${modality.name}", "decoders.${modality.name}"]
  prob_mask: 0.99             # Section 3.3
  lr: ${schedule.pretrain.lr}
