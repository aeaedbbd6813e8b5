# The whole network of every stage (Figures 2 (a), 3, 5 (c), 7, 10). One state dict across stages:
# each stage trains some parts and freezes the rest.
feature_size: 64   # encoded feature f_t (Section 3.3)
hidden_size: 128   # shared LSTM and Gen^m (Sections 3.3, 4.3)
motion_size: 2     # 2-D displacement m_t (Section 3.2)
net:
  _target_: cogmap.models.CogMap
  lstm:
    _target_: cogmap.models.SharedLSTM
    feature_size: ${model.feature_size}
    motion_size: ${model.motion_size}
    hidden_size: ${model.hidden_size}
  encoders:
    vision:   # Figure 3 (a): three 3x3 convs, 2x2 max pooling, two fc of 64; loop padding
      _target_: cogmap.models.ConvEncoder
      in_shape: [3, 16, 64]
      channels: [16, 32, 64]
      fc: [64, "${model.feature_size}"]
      loop: true
    hearing:  # Figure 3 (c): three fc of 64
      _target_: cogmap.models.MLPEncoder
      in_size: 4
      hidden: [64, 64, "${model.feature_size}"]
    touch:
      _target_: cogmap.models.MLPEncoder
      in_size: 16
      hidden: [64, 64, "${model.feature_size}"]
    map:      # Figure 7 (b): four convs (16, 32, 64, 64), zero padding
      _target_: cogmap.models.ConvEncoder
      in_shape: [3, 64, 64]
      channels: [16, 32, 64, 64]
      fc: [64, "${model.feature_size}"]
      loop: false
  decoders:
    vision:   # Figure 3 (b): fc 64, 64, then to the first feature map; convs (32, 16, 16, 3)
      _target_: cogmap.models.ConvDecoder
      out_shape: [3, 16, 64]
      fc: [64, 64]
      channels: [32, 16, 16, 3]
      start_channels: 64
      loop: true
      in_size: ${model.hidden_size}
    hearing:  # Figure 3 (d)
      _target_: cogmap.models.MLPDecoder
      out_size: 4
      hidden: [64, 64]
      in_size: ${model.hidden_size}
    touch:
      _target_: cogmap.models.MLPDecoder
      out_size: 16
      hidden: [64, 64]
      in_size: ${model.hidden_size}
    map:      # Figure 7 (c): five convs (64, 32, 16, 16, 3)
      _target_: cogmap.models.ConvDecoder
      out_shape: [3, 64, 64]
      fc: [64, 64]
      channels: [64, 32, 16, 16, 3]
      start_channels: 64
      loop: false
      in_size: ${model.hidden_size}
  motion_generator:   # Figure 7 (a): LSTM of 128 and fc to the motion, tanh
    _target_: ${method.motion_generator}   # the paper's Gen^m or cogmap's displacement form (conf/method/)
    feature_size: ${model.feature_size}
    hidden_size: ${model.hidden_size}
    motion_size: ${model.motion_size}
  navigator:          # Section 5.2: one linear layer of the motion's size, tanh
    _target_: cogmap.models.NavigationModule
    hidden_size: ${model.hidden_size}
    motion_size: ${model.motion_size}
