# Diagnostic: L_nav compares the states of the internal simulation with a goal state that has
# run on, like them, without input: the goal map's one-step state (Eq. 5, the paper's goal) is
# stepped on for T_nav masked steps with zero motion. Its place stays; what settles is the rest
# of the state, in which a fresh one-step state differs from every state the simulation reaches
# (docs/findings.md, "L_nav's floor"). Combine with another diagnostic by key:
# cogmap-pipeline diagnostic=displacement_dense diagnostic.goal_settle_steps=30
defaults:
  - none
  - _self_
name: settled_goal
goal_settle_steps: 30   # = T_nav (conf/stage/navigate.yaml)
