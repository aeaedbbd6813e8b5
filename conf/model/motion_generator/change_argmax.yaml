# @package model.net.motion_generator
# Ours: the soft-argmax of what a map frame shows that the mean map frame does not (the gray
# square), its motions the 2 x 2 map of how that moved (cogmap/models/change_argmax_generator.py).
defaults:
  - /schema@_here_: cogmap.models.ChangeArgmaxMotionGenerator
  - _self_
