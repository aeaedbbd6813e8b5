"""The network built part by part, each part's initial weights drawn from (seed, its name) alone.

Drawn from one random stream, a part's weights would depend on every part built before it:
adding a modality (its encoder and decoder come before Gen^m and Gen^nav) or swapping Gen^m would
change the initial weights of the parts that follow, so that "with and without smell" compared
two initialisations as well as two sets of senses. Built this way, every other part starts the
same at the same seed, and the global random state is left as it was."""
from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping

import torch
from omegaconf import DictConfig, OmegaConf


def part_seed(seed: int, name: str) -> int:
    """A seed for the part `name` (e.g. 'encoders.vision') of a network drawn at `seed`: the
    same on every machine and Python (not Python's salted hash)."""
    digest = hashlib.sha256(f"{seed}:{name}".encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1


def build_network(node, seed: int, make: Callable | None = None) -> torch.nn.Module:
    """The network of a config node (model.net): each child that builds an object (`_target_`),
    and each entry of a child that maps names to such nodes (encoders, decoders), built under
    its own seed; then the network of those parts. `make` builds one node (Hydra's
    instantiate; a shared run's loader passes its checked builder)."""
    if make is None:
        from hydra.utils import instantiate as make   # (hydra's import is not free)
    spec = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
    parts = {}
    for key, child in spec.items():
        if _builds(child):
            parts[key] = _seeded(make, child, seed, key)
        elif isinstance(child, Mapping) and child and all(_builds(v) for v in child.values()):
            parts[key] = {name: _seeded(make, v, seed, f"{key}.{name}") for name, v in child.items()}
    with torch.random.fork_rng(devices=[]):   # the network itself draws nothing of the stream
        torch.manual_seed(part_seed(seed, "net"))
        return make({k: v for k, v in spec.items() if k not in parts}, **parts)


def _builds(node) -> bool:
    return isinstance(node, Mapping) and "_target_" in node


def _seeded(make: Callable, node: dict, seed: int, name: str):
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(part_seed(seed, name))
        return make(node)
