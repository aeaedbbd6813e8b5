# cogmap's method with the goal dead-reckoned from a correspondence place instead of read from
# the goal's map frame: Gen^m's motion from each correspondence place's map frame to the goal's;
# from the nearest place by that motion's length, the frozen LSTM walks the motion in the dark
# from that place's vision state (cogmap/method/pairs.py). The goal map frame itself does not
# enter the goal state. Everything else is cogmap's (conf/method/cogmap.yaml): the same map
# stage, so the two goal routes compare on one map model.
defaults:
  - cogmap
  - _self_
name: reckoned_goal
goal_route: from_pair
# The goal's walk at the gain on Gen^m's motions at which walks between the pairs arrive best
# (from a grid of gains, cogmap/method/pairs.py): L_pair alone can leave Gen^m's scale off, and a
# goal read from a pair is off by as much times its distance from the pair.
pair_gain: true
