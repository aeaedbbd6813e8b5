# cogmap's method (conf/method/cogmap.yaml) with vision pretrained on every shipped walk model and
# at mask rates from 0 to 0.99, so that one probe reads the map however the robot moves and
# however often it sees. The paper's walks and its one rate form the map in the dark only: seen
# every frame, the same walks read far off vision's probe, and walks unlike the paper's drift.
# Each departure is a key of this file (the walks, an entry of its defaults list). The figures
# behind each are in docs/findings.md ("Seeing puts the place code on another sheet").
defaults:
  - cogmap
  # 1. Every walk drawn by one of the shipped walk models at random (conf/walk/mixed.yaml), in
  #    every stage: the LSTM learns turning, speeds and the walls' edges, not one kind of walk.
  - override /walk@_global_.walk: mixed
  - _self_
name: walks_and_masks
# 2. Each stretch of a pretraining sequence at one of these rates, a stretch 25 steps long on
#    average and ending at random steps: states formed while seeing must carry on in the dark,
#    and the other way round, at no step the LSTM could count to. Validation and the figures
#    stay at mask.pretrain.
train_masks: [0.0, 0.5, 0.9, 0.99]
mask_stretch: 25
# 3. Each pretraining batch predicted under two masks drawn alike, their states h_t pulled
#    together: whatever of a walk was seen, it passes through one code of place, so that one
#    probe reads it. Without it the states seen every frame lie on a sheet of their own, which a
#    probe of their own reads well and vision's probe does not.
align_weight: 1.0
