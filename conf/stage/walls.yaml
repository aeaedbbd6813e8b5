# @package _global_
# Ours, in a room with inner walls or obstacles: the network's outcome of a commanded motion
# learns, every other part frozen, what the walls leave of a motion, from vision's prediction
# along walks sent into the walls (cogmap/stages/walls.py).
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@stage.module: cogmap.stages.WallsStage
  - _self_
modality: vision   # the pretrain modality: the one whose LSTM and code of place the outcome serves
stage:
  name: walls
  modalities: ${cogmap_modalities:pretrain}
  requires: map
  schedule_key: walls
  # every destination drawn regardless of the walls: the walks press into them
  walk_into_walls: 1.0
  module:
    modality: ${modality}
    prob_mask: ${mask.walls}
