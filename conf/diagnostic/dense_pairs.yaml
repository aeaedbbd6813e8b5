# Diagnostic: L_corr on a 10 x 10 grid of places instead of the paper's 4 pairs.
defaults:
  - none
  - _self_
name: dense_pairs
corr_grid: 10
