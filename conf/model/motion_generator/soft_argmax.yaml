# @package model.net.motion_generator
# Ours: a learnt spatial soft-argmax of each map frame, its motions the 2 x 2 map of how it moved
# (cogmap/models/soft_argmax_generator.py); change_argmax scores the square's change instead.
defaults:
  - /schema@_here_: cogmap.models.SoftArgmaxMotionGenerator
  - _self_
