# Diagnostic: the displacement-form Gen^m and L_corr on a 10 x 10 grid of places. On the LSTM
# pretrained for the paper's 100 epochs (schedule.pretrain.epochs=100; touch then wants
# schedule.extend_touch.epochs=100) every target is met on seed 0, all but navigation on 2 or 3
# of seeds 0-2 (docs/findings.md, "With enough pairs, the displacement form finds the motion").
defaults:
  - none
  - _self_
name: displacement_dense
motion_generator: cogmap.models.DisplacementMotionGenerator
corr_grid: 10
