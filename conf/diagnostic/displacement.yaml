# Diagnostic: a Gen^m whose motions are differences of one place read-out,
# m_t = g(f_{t+1}) - g(f_t) (cogmap/models/displacement_generator.py), so they cannot code where
# the square is; the paper's 4 pairs.
defaults:
  - none
  - _self_
name: displacement
motion_generator: cogmap.models.DisplacementMotionGenerator
