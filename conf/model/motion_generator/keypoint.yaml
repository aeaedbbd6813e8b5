# @package model.net.motion_generator
# Ours: a spatial soft-argmax of a learnt score of each map frame less the map frames' running
# mean frame, the score taught by drawing that change from where its softmax puts its mass;
# its motions the 2 x 2 map of how the soft-argmax moved (cogmap/models/keypoint_generator.py).
defaults:
  - /schema@_here_: cogmap.models.KeypointMotionGenerator
  - _self_
# (the map modality's frame; a run without the map keeps the default and never builds Gen^m)
frame_shape: ${oc.select:modalities.map.encoder.in_shape,[3,64,64]}
