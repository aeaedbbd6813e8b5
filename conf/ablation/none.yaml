# The full model of Section 4: the map stage told the correspondence places, LSTM pretrained on vision.
defaults:
  - /schema@_here_: cogmap.method.Ablation
  - _self_
name: none
# The map stage is told where map and vision agree: L_corr (Eq. 5) on the correspondence places,
# and whatever else the method reads from them (conf/method/).
correspondence: true
reset_lstm: false    # re-initialise the shared LSTM and train it with the map parts (Figure 9)
