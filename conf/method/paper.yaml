# The paper's method exactly: Gen^m of Figure 7 (a), the four correspondence pairs of Section
# 4.2, and the one-step goal state of Eq. 5. `method=paper` reproduces it on any schedule. Every
# choice a method may change is a field of cogmap.method.Method, at the paper's value there (its
# comment says what each is); every other method builds on this file and sets what it changes.
# Gen^m: the model's own, Figure 7 (a) (conf/model/motion_generator/recurrent.yaml).
defaults:
  - /schema@_here_: cogmap.method.Method
  - _self_
name: paper
