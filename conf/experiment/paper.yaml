# @package _global_
# The paper's schedule exactly: the base config already holds it (100 + 300 + 300 + 100 + 100
# epochs over 1,000 sequences of 100 steps, batch 10). Many hours on a laptop CPU.
# The paper's function exactly in training too: every frame encoded, then masked, so that batch
# norm normalises against all frames (the default encodes kept vision frames only;
# conf/modalities/vision.yaml; hearing and touch encode every frame already).
schedule_name: paper
modalities:
  vision:
    encode_all: true
