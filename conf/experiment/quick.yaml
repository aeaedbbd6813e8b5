# @package _global_
# The default: the paper's data and architecture on a schedule for a 2-core CPU (wall time:
# benchmarks/README.md). What each choice buys is measured in docs/findings.md ("The quick
# schedule").
schedule_name: quick
schedule:
  # The map stage needs a well-pretrained LSTM (its sheet of place is what the map is fitted
  # to). At 3x the paper's lr the place code forms in a few epochs; decaying the lr to 0 then
  # lets it settle as the paper's 100 epochs at a constant lr do, in a sixth of the epochs: 16,
  # in which the default's walks and mask rates (conf/method/cogmap.yaml) settle on one sheet.
  pretrain: {epochs: 16, lr: 0.003, lr_schedule: cosine}
  # The new encoders and decoders alone train, on a frozen LSTM: a higher lr is stable, and
  # decayed to 0 it settles in half the epochs that a constant one needs. Hearing is learnt in a
  # few epochs; touch can sit on a plateau at lower rates.
  extend_hearing: {epochs: 5, lr: 0.003, lr_schedule: cosine}
  extend_touch: {epochs: 20, lr: 0.01, lr_schedule: cosine}
  extend: {epochs: 20, lr: 0.01, lr_schedule: cosine}   # a modality of one's own: touch's
  # 25-step walks: a map step costs ~10x a vision step, and with 20 % of its inputs given the
  # LSTM rarely integrates over more. On the LSTM pretrained as above, 4 epochs lay the map on
  # vision's sheet closely enough to navigate as well as more do (from there on the goal error
  # moves by about 0.2 from epoch to epoch at the paper's constant lr).
  map: {epochs: 4, steps: 25}
  navigate: {epochs: 20}
