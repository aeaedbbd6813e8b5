# @package model.net.motion_generator
# Ours: a linear read-out of how the one-step state moved between two map frames
# (cogmap/models/state_displacement_generator.py; method=dense_pairs).
defaults:
  - /schema@_here_: cogmap.models.StateDisplacementMotionGenerator
  - _self_
