# @package _global_
# Section 4: external-map prediction with the motion generator and the correspondence loss.
defaults:   # the nodes typed by their classes' constructors (cogmap/schema.py)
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
  # The share of training walks that start at a correspondence place, from its vision state
  # (0: the paper's walks, which start anywhere from the zero state; conf/method/).
  anchored_walks: ${method.anchored_walks}
  module:
    trainable: [encoders.map, decoders.map, motion_generator]
    prob_mask: ${mask.map}
    corr_weight: 1.0   # L_corr's (Eq. 5), the paper's; method.corr_scale multiplies it
    correspondence: ${ablation.correspondence}   # false: told nothing of the correspondence places (Figure 8 (b))
    reset_lstm: ${ablation.reset_lstm}
    reference_prob_mask: ${mask.pretrain}   # vision states for the cross-modal probe, masked as in pretraining
    corr_grid: ${method.corr_grid}               # null: the paper's 4 pairs (conf/method/)
    corr_batch: ${method.corr_batch}             # null: every pair at every step
    consistency_weight: ${method.consistency_weight}   # 0: the paper's losses (conf/method/)
    consistency_feed_steps: ${method.consistency_feed_steps}   # L_cons's state: its frame seen this many steps
    consistency_target: ${method.consistency_target}   # L_cons's target: walk (the walk's state there) or from_pair (dead reckoning from a pair)
    walk_start: ${method.walk_start}   # zero: walks start from the zero state, as in the paper
    corr_scale: ${method.corr_scale}   # L_corr's weight is corr_weight x corr_scale (1: the paper's)
    pair_weight: ${method.pair_weight}   # L_pair between the correspondence places (0: none)
    pair_gain: ${method.map_pair_gain}   # true: the walks at the pairs' gain too (false: Gen^m's motions as they are)
    path_weight: ${method.path_weight}   # L_path: the walk's states against its walk in the dark (0: none)
    pair_batch: ${method.pair_batch}   # L_pair and the pairs' gain on k ordered pairs of places (null: every pair)
    # Research probes, set by the diagnostic group (conf/diagnostic/):
    motion_source: ${diagnostic.motion_source}   # gen (the method), walk, zero
    unit_motion: ${diagnostic.unit_motion}
    diagnostics: ${diagnostic.map_diagnostics}
    goal_feed_steps: ${method.goal_feed_steps}   # the goal error's goal frame, held as navigation holds it
    goal_settle_steps: ${method.goal_settle_steps}   # ... and run on as navigation runs it on
    goal_places: 400                # ours: places (none a correspondence place) at which one-step map and vision states are compared (> 128 + 1, the probe's parameters per axis)
  # Held-out vision sequences for the cross-modal probe (a vision-fitted probe read out on map states).
  reference:
    modality: vision
    sense: ${modalities.vision.sense}
    n_train: ${data.n_train}
    n_val: ${data.n_val}
    n_test: ${data.n_test}
