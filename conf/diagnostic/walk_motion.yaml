# Diagnostic: the walk's own displacements drive the shared LSTM in the map stage instead of
# Gen^m's motions (Gen^m gets no gradient). Is the map learnable once the motion is right?
defaults:
  - none
  - _self_
name: walk_motion
motion_source: walk
map_diagnostics: true   # the masked-step errors compare the walk's motions with Gen^m's
