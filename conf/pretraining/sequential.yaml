# @package _global_
# The paper's order (Section 3.3): vision trains the shared LSTM, then hearing and touch learn
# on it frozen. The pipeline's stages: [summary key, stage, modality], in order.
pipeline:
  - [pretrain, pretrain, vision]
  - [extend_hearing, extend, hearing]
  - [extend_touch, extend, touch]
  - [map, map, map]
  - [navigate, navigate, navigation]
