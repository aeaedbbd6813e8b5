# @package model.net.motion_generator
# Figure 7 (a), the paper's Gen^m: an LSTM of 128 over the map frames' features and an fc to the
# motion, tanh (cogmap/models/motion_generator.py).
defaults:
  - /schema@_here_: cogmap.models.MotionGenerator
  - _self_
