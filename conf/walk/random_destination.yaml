# @package data.walk
# The paper's walk (Section 3.3): straight to a random destination, room.step_length (one unit)
# a step, a new destination once the last is within a step (cogmap/sim/walk.py).
defaults:
  - /schema@_here_: cogmap.sim.walk_models.RandomDestinationWalk
  - _self_
