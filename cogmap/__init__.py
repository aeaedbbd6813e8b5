"""cogmap: cognitive maps from multimodal predictive learning."""
import os

# Torch reads this at its first CPU allocation, so it is set as early as cogmap is imported:
# torch's large CPU buffers then come in 2 MB pages, and the map stage's 50-270 MB tensors are
# not faulted in 4 kB at a time (2.2x faster map steps: benchmarks/README.md). An explicit
# THP_MEM_ALLOC_ENABLE in the environment wins.
os.environ.setdefault("THP_MEM_ALLOC_ENABLE", "1")


del os
__all__ = ["load_run"]


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])


def __getattr__(name: str):
    # cogmap.load_run (cogmap/api/) is imported on first use: the commands import cogmap too,
    # and need not pay for the API's imports.
    if name == "load_run":
        from cogmap.api import load_run
        return load_run
    raise AttributeError(f"module 'cogmap' has no attribute {name!r}")
