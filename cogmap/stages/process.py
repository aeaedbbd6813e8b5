"""The process a stage trains in: its threads, its float handling, its seed."""
from __future__ import annotations

import lightning as L
import torch
from omegaconf import DictConfig

from cogmap.stages.quiet import silence_library_noise


def set_up_process(cfg: DictConfig) -> None:
    silence_library_noise()
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    # Real frames hold many exact zeros, and the gradients through them become subnormal
    # floats, which x86 CPUs process up to ~20x slower: measured 6.6 s vs 0.4 s per pretrain
    # batch. Flushing them to zero changes nothing visible in the losses.
    torch.set_flush_denormal(True)
    # (cogmap/__init__.py also asks torch for huge pages: 2.2x on the map stage.)
    L.seed_everything(cfg.seed, workers=True, verbose=False)
