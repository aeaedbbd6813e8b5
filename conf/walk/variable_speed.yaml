# @package data.walk
# The paper's walk with each step's length drawn afresh, uniformly between these (room units):
# the same headings, other speeds (cogmap/sim/walk_models.py).
defaults:
  - /schema@_here_: cogmap.sim.walk_models.VariableSpeedWalk
  - _self_
min_step: 0.25
max_step: 2.0
