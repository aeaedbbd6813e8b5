# Diagnostic: the displacement-form Gen^m and L_corr on a 10 x 10 grid of places. On the LSTM
# pretrained for the paper's 100 epochs, with 20 map epochs and the settled goal state
# (diagnostic.goal_settle_steps=30), every target is met on 3 of seeds 0-3: experiment=targets
# (conf/experiment/targets.yaml; docs/findings.md, "What it would take").
defaults:
  - none
  - _self_
name: displacement_dense
motion_generator: cogmap.models.DisplacementMotionGenerator
corr_grid: 10
