# @package model.net.motion_generator
# Ours: the difference of a memoryless read-out of place from each map frame's features, so
# that it can say how far the square moved and not where it is
# (cogmap/models/displacement_generator.py).
defaults:
  - /schema@_here_: cogmap.models.DisplacementMotionGenerator
  - _self_
