# @package data.walk
# Along the room's outer walls (thigmotaxis): `distance` from them on average, wandering within
# `band` either way by `wander` a step, `step` along them a step, turning back with the chance
# `reverse` a step. Rooms without inner walls or obstacles (cogmap/sim/walk_models.py).
defaults:
  - /schema@_here_: cogmap.sim.walk_models.WallFollowingWalk
  - _self_
distance: 1.5
band: 0.5
wander: 0.15
step: 1.0
reverse: 0.02
