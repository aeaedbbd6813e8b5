# The whole network of every stage (Figures 2 (a), 3, 5 (c), 7, 10). One state dict across stages:
# each stage trains some parts and freezes the rest.
defaults:   # the nodes typed by their classes' constructors (cogmap/config/schema.py)
  - /schema@net: cogmap.models.CogMap
  - /schema@net.lstm: cogmap.models.SharedLSTM
  - /schema@net.navigator: cogmap.models.NavigationModule
  - /schema@net.outcome: cogmap.models.MotionOutcome
  # Gen^m, one file each (conf/model/motion_generator/): the paper's; a method chooses its own
  # (conf/method/), model/motion_generator=<name> any.
  - motion_generator: recurrent
  - _self_
feature_size: 64   # encoded feature f_t (Section 3.3)
hidden_size: 128   # shared LSTM and Gen^m (Sections 3.3, 4.3)
motion_size: 2     # 2-D displacement m_t (Section 3.2)
net:
  lstm:
    feature_size: ${model.feature_size}
    motion_size: ${model.motion_size}
    hidden_size: ${model.hidden_size}
  # Each modality's encoder and decoder, as its file declares them (conf/modalities/), in the
  # order of the modalities list: the order their weights are drawn in.
  encoders: ${cogmap_each:encoder}
  decoders: ${cogmap_each:decoder}
  motion_generator:   # reads the map frames' features, gives the motions
    feature_size: ${model.feature_size}
    hidden_size: ${model.hidden_size}
    motion_size: ${model.motion_size}
  navigator:          # Section 5.2: one linear layer of the motion's size, tanh
    hidden_size: ${model.hidden_size}
    motion_size: ${model.motion_size}
  # Ours: what the walls leave of a commanded motion, from the state it starts from. Only the
  # walls stage teaches it (a method with learn_walls, in a room with inner walls or obstacles);
  # untaught, the network never calls it.
  outcome:
    hidden_size: ${model.hidden_size}
    motion_size: ${model.motion_size}
    width: 128
