# @package data.walk
# Each walk drawn by one of these walk models (their numbers in their own files), at random with
# equal chances (cogmap/sim/walk_models.py). wall_following needs a room without inner walls.
defaults:
  - /schema@_here_: cogmap.sim.walk_models.MixedWalk
  - _self_
walks: [random_destination, variable_speed, smooth_turning, wall_following]
