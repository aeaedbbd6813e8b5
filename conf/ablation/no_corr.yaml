# Figure 8 (b): the map stage told nothing of where map and vision agree. Without L_corr, and,
# under a method that reads more from the correspondence places (L_pair, walks and goals read
# from a place, the places' gain: conf/method/cogmap.yaml), without those too.
defaults:
  - /schema@_here_: cogmap.method.Ablation
  - _self_
name: no_corr
correspondence: false
reset_lstm: false
