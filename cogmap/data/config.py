"""The `data` node's schema: the types of the data every stage reads (conf/config.yaml holds the
numbers), so that OmegaConf refuses a value of the wrong type when the config is composed, and
the ranges, checked when the node is built (`checked`). Importing this module registers the
node `data_schema` that conf/config.yaml's `data` builds on."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from cogmap.errors import CogmapError


@dataclass
class DataConfig:
    n_train: int = MISSING       # sequences per modality
    n_val: int = MISSING         # held-out sequences for per-epoch monitoring
    n_test: int = MISSING        # test sequences, read by each stage's final figures alone
    steps: int = MISSING         # steps per sequence
    n_nav_train: int = MISSING   # navigation (start vision, goal map) pairs
    n_nav_val: int = MISSING
    n_nav_test: int = MISSING
    batch_size: int = MISSING
    seed: int = MISSING          # the simulated walks
    num_workers: int = MISSING
    walk: Any = None             # how the robot moves (conf/walk/: a walk model's node)

    # The least of each (a class constant, not a field: it has no annotation); the probes fit on
    # one half of the held-out sequences and score on the other, so those need two.
    LEAST = {"n_train": 1, "n_val": 2, "n_test": 2, "steps": 1, "n_nav_train": 1,
             "n_nav_val": 2, "n_nav_test": 2, "batch_size": 1, "num_workers": 0}

    def __post_init__(self):
        for name, least in self.LEAST.items():
            value = getattr(self, name)
            if value < least:
                raise CogmapError(f"data.{name}={value}: must be an integer >= {least}")


ConfigStore.instance().store(name="data_schema", node={"data": DataConfig})


def checked(node: DictConfig) -> DataConfig:
    """The composed `data` node as a DataConfig: its ranges checked, in one line naming the key."""
    return OmegaConf.to_object(node)
