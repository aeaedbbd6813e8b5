# @package data.walk
# A heading that drifts: its turn rate an Ornstein-Uhlenbeck process (each step keeps
# turn_memory of the last step's and adds a kick; turn_sd radians its spread), as rodent motion
# models draw it; a speed drawn about its mean each step; a step that would come within the
# walk's margin of a wall turns away, the least turn first (cogmap/sim/walk_models.py).
defaults:
  - /schema@_here_: cogmap.sim.walk_models.SmoothTurningWalk
  - _self_
speed: 1.0
speed_sd: 0.4
min_speed: 0.2
max_speed: 2.0
turn_sd: 0.5
turn_memory: 0.7
