# @package _global_
# Section 5: navigation by internal simulation; only Gen^nav trains. Then the test in the room.
defaults:   # the nodes typed by their classes' constructors (cogmap/schema.py)
  - /schema@stage.module: cogmap.stages.NavigateStage
  - /schema@stage.datamodule: cogmap.data.NavigationDataModule
  - /schema@stage.reference: cogmap.data.SequenceDataModule
  - _self_
modality: navigation   # not a sensing modality: the stage's own data below
stage:
  name: navigate
  modalities: [navigation]
  requires: map
  schedule_key: navigate
  # Navigation pairs: a start vision and a goal map drawn independently (Section 5.2).
  datamodule:
    n_train: ${data.n_nav_train}
    n_val: ${data.n_nav_val}
    n_test: ${data.n_nav_test}
  module:
    trainable: [navigator]
    steps: 30                       # T_nav (Section 5.2)
    goal_settle_steps: ${method.goal_settle_steps}   # 0: the paper's one-step goal state (conf/method/)
    goal_feed_steps: ${method.goal_feed_steps}   # 1: the goal frame seen once, as in the paper
    correspondence: ${ablation.correspondence}   # false: no goal read from a correspondence place
    goal_route: ${method.goal_route}   # held: the goal map frame seen, as in the paper
    pair_gain: ${method.pair_gain}   # false: Gen^m's motions as they are
    corr_grid: ${method.corr_grid}   # the places a goal is read from (null: the paper's 4 pairs)
    pair_batch: ${method.pair_batch}   # the pairs' gain read on k ordered pairs of places (null: every pair)
    # map (the method); vision, a probe (diagnostic=vision_goal): the goal state from the
    # robot's own vision at the goal instead of the map (the map stage out of the picture).
    goal_source: ${diagnostic.goal_source}
    # Ours, for analysis: a reference Gen^nav that steers by the vision probe (fitted on the
    # held-out vision walks below, masked as in pretraining), m = tanh(gain x probe difference).
    reference_prob_mask: ${mask.pretrain}
    steering_gain: 1.0
    # Ours, in a room with inner walls: the test also navigates along the route read off the
    # map's drawing (cogmap.route), this many units clear of the walls it draws.
    route_clearance: 1.0
    # ... and along a route planned by imagined legs between the map's places, the drawing read
    # only for which of them are floor (cogmap.imagined_route).
    imagined_route: true
  reference:
    modality: vision
    sense: ${modalities.vision.sense}
    n_train: ${data.n_train}
    n_val: ${data.n_val}
    n_test: ${data.n_test}
