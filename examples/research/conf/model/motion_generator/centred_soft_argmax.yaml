# @package model.net.motion_generator
# Ours: a learnt spatial soft-argmax of each map frame less the map frames' running mean frame
# (the plan cancels, the gray square is left), its motions the 2 x 2 map of how it moved
# (cogmap/models/soft_argmax_generator.py).
defaults:
  - /schema@_here_: cogmap.models.SoftArgmaxMotionGenerator
  - _self_
centre_input: true
frame_shape: ${modalities.map.encoder.in_shape}
