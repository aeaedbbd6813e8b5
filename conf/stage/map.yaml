# @package _global_
# Section 4: external-map prediction with the motion generator and the correspondence loss.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.MapStage
  - /schema@stage.reference: cogmap.data.SequenceDataModule
  - _self_
modality: map
stage:
  name: map
  modalities: ${cogmap_modalities:map}   # modalities this stage can take (their learnt_by)
  requires: pretrain
  schedule_key: map
  # Parts this stage trains from scratch: where init_from's version of one does not fit (e.g.
  # model.net.motion_generator swapped by config), it starts from its own initialisation.
  fresh: [encoders.map, decoders.map, motion_generator]
  module:
    method: ${method}           # the choices of the paper and ours (conf/method/)
    ablation: ${ablation}       # Figures 8 (b) and 9 (conf/ablation/)
    diagnostic: ${diagnostic}   # research probes (conf/diagnostic/)
    trainable: [encoders.map, decoders.map, motion_generator]
    prob_mask: ${mask.map}
    reference_prob_mask: ${mask.pretrain}   # vision states for the cross-modal probe, masked as in pretraining
  # Held-out vision sequences for the cross-modal probe (a vision-fitted probe read out on map states).
  reference:
    modality: vision
    sense: ${modalities.vision.sense}
    n_train: ${data.n_train}
    n_val: ${data.n_val}
    n_test: ${data.n_test}
