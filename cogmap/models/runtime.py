"""Process-wide settings that make the networks fast on a CPU without changing what they compute.

    from cogmap.models.runtime import configure_runtime
    configure_runtime(threads=cfg.threads)   # once, before training

- Subnormal floats flushed to zero: real frames hold many exact zeros and the gradients through
  them become subnormal, which x86 CPUs process ~16x slower.
- Transparent huge pages for torch's large CPU buffers (THP_MEM_ALLOC_ENABLE=1, read by torch
  at its first CPU allocation, so this must run before any tensor exists). A training step of
  the map stage allocates and frees dozens of tensors of 50-270 MB (1,014 frames of 16x64x64);
  glibc serves each with a fresh mmap and unmaps it on free, so every step faults in every page
  of every such tensor anew. In 4 kB pages the faults cost ~8x the arithmetic of an element-wise
  op (measured: 0.11 s vs 0.013 s to write 266 MB); in 2 MB pages 0.02 s. Memory use is the same.
  (cogmap/__init__.py sets it too, so any process that imports cogmap first gets it.)
- Optionally (reuse_memory=True), freed memory kept for reuse instead of handed back to the
  kernel (glibc only: mmap and trimming off). As fast or faster than huge pages, but the heap
  fragments: the map step's peak resident memory grew from 2.4 to 3.5 GB (benchmarks/README.md).
- Threads: torch.set_num_threads, for sweeps that run several jobs on one machine.

Nothing here is needed for correctness, and every setting is optional.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

import torch

# glibc mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4
_GLIBC_DEFAULT_MMAP_MAX = 65536
_GLIBC_DEFAULT_TRIM_THRESHOLD = 128 * 1024
_libc = None


def _glibc():
    """glibc's handle, or None on other C libraries (musl, macOS, Windows)."""
    global _libc
    if _libc is None:
        if not sys.platform.startswith("linux"):
            _libc = False
        else:
            try:
                lib = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                lib.gnu_get_libc_version.restype = ctypes.c_char_p
                lib.gnu_get_libc_version()  # only glibc has it
                _libc = lib
            except (OSError, AttributeError):
                _libc = False
    return _libc or None


def reuse_freed_memory(enable: bool = True) -> bool:
    """Keep freed heap memory for reuse (True) or restore glibc's defaults (False).

    Returns whether the setting could be applied (False off glibc). Affects later allocations
    only; torch's CPU tensors come from malloc, so they are the ones that benefit."""
    libc = _glibc()
    if libc is None:
        return False
    mmap_max = 0 if enable else _GLIBC_DEFAULT_MMAP_MAX
    trim = 2**31 - 1 if enable else _GLIBC_DEFAULT_TRIM_THRESHOLD
    ok = libc.mallopt(_M_MMAP_MAX, mmap_max) == 1 and libc.mallopt(_M_TRIM_THRESHOLD, trim) == 1
    if not enable:
        release_memory()
    return ok


def release_memory() -> None:
    """Hand the heap's free memory back to the kernel (e.g. between benchmark stages)."""
    libc = _glibc()
    if libc is not None:
        libc.malloc_trim(0)


def configure_runtime(threads: int | None = None, flush_denormal: bool = True,
                      huge_pages: bool = True, reuse_memory: bool = False) -> dict:
    """Apply the settings above; returns what is now asked for.

    Call it first thing in a process: `huge_pages` only takes effect if torch has not allocated
    a CPU tensor yet (an explicit THP_MEM_ALLOC_ENABLE in the environment always wins)."""
    if huge_pages:
        os.environ.setdefault("THP_MEM_ALLOC_ENABLE", "1")
    if threads:
        torch.set_num_threads(int(threads))
    if flush_denormal:
        torch.set_flush_denormal(True)
    reused = reuse_freed_memory(True) if reuse_memory else False
    return {"threads": torch.get_num_threads(), "flush_denormal": bool(flush_denormal),
            "huge_pages": os.environ.get("THP_MEM_ALLOC_ENABLE") == "1",
            "reuse_memory": reused}
