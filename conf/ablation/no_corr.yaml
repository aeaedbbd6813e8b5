# Figure 8 (b): the map stage without the correspondence loss.
name: no_corr
corr_weight: 0.0
reset_lstm: false
