"""cogmap: cognitive maps from multimodal predictive learning."""
import os

# Torch reads this at its first CPU allocation, so it is set as early as cogmap is imported:
# torch's large CPU buffers then come in 2 MB pages, and the map stage's 50-270 MB tensors are
# not faulted in 4 kB at a time (2.2x faster map steps: benchmarks/README.md). An explicit
# THP_MEM_ALLOC_ENABLE in the environment wins.
os.environ.setdefault("THP_MEM_ALLOC_ENABLE", "1")
