# Footnote 1 of Section 3.3: vision, hearing and touch learnt simultaneously by the shared LSTM
# (conf/stage/pretrain_joint.yaml), in place of the pretrain and extend stages; the map and
# navigation stages follow as usual. The joint stage's schedule is pretrain's.
name: joint
