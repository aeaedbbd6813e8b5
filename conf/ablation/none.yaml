# The full model of Section 4: correspondence loss on, LSTM pretrained on vision.
name: none
corr_weight: 1.0     # weight of L_corr (Eq. 5) in the map stage
reset_lstm: false    # re-initialise the shared LSTM and train it with the map parts (Figure 9)
