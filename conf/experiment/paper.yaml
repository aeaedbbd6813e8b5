# @package _global_
# The paper's schedule exactly: the base config already holds it (100 + 300 + 300 + 100 + 100
# epochs over 1,000 sequences of 100 steps, batch 10). Many hours on a laptop CPU.
