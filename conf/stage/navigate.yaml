# @package _global_
# Section 5: navigation by internal simulation; only Gen^nav trains. Then the test in the room.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.NavigateStage
  - /schema@stage.module.room_test: cogmap.stages.RoomTest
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
    method: ${method}           # how the goal map becomes the goal state (conf/method/)
    ablation: ${ablation}       # without correspondence: no goal read from the places
    diagnostic: ${diagnostic}   # goal_source vision: the goal from the robot's own vision
    trainable: [navigator]
    steps: 30                   # T_nav (Section 5.2)
    # Ours, beside Gen^nav in the test: a reference Gen^nav that steers by the vision probe
    # (fitted on the held-out vision walks below, masked as in pretraining); in a room with inner
    # walls, the route read off the map's drawing and the route planned by internal simulation.
    room_test:
      reference_prob_mask: ${mask.pretrain}
      steering_gain: 1.0
      route_clearance: 1.0      # units clear of the walls the drawing shows
      imagined_route: true
  reference:
    modality: vision
    sense: ${modalities.vision.sense}
    n_train: ${data.n_train}
    n_val: ${data.n_val}
    n_test: ${data.n_test}
