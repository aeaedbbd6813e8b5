# Figure 9: the shared LSTM not pretrained on vision; freshly initialised and trained with the map parts.
defaults:
  - /schema@_here_: cogmap.method.Ablation
  - _self_
name: random_lstm
correspondence: true
reset_lstm: true
