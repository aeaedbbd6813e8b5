# cogmap's method with the goal the map frame's own state, as in the paper: the goal's map frame
# through Enc^map into the frozen LSTM from the zero state, no correspondence place and no dead
# reckoning at test time. Everything else is cogmap's (conf/method/cogmap.yaml); its L_cons,
# toward the vision state that dead reckoning from a pair predicts, is what lands this state on
# vision's sheet. The figures: docs/findings.md, "The goal from the map frame's own state".
defaults:
  - cogmap
  - _self_
name: own_goal
goal_route: held
# The goal frame seen for two steps (zero motion), then run on for five without input, so that,
# like the states of the internal simulation it is compared with, it has run on in the dark
# (the paper's one-step state differs from those in more than place: L_nav's floor).
goal_feed_steps: 2
goal_settle_steps: 5
