# @package model.net.motion_generator
# Ours: a soft-argmax of a learnt score of what a map frame shows that the mean map frame does
# not (the gray square), its motions the 2 x 2 map of how that moved
# (cogmap/models/change_score_generator.py).
defaults:
  - /schema@_here_: cogmap.models.ChangeScoreMotionGenerator
  - _self_
