# Diagnostic: navigation takes its goal state from the robot's own vision at the goal instead of
# the goal map, which takes the map stage out of the picture (how well can this LSTM navigate?).
defaults:
  - none
  - _self_
name: vision_goal
goal_source: vision
