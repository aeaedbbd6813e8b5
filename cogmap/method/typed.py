"""A typed object from what builds it: the object itself, or its node (a DictConfig or plain
mapping, as Hydra and a saved run hand it over)."""
from __future__ import annotations

import dataclasses

from omegaconf import DictConfig, OmegaConf

from cogmap.config.schema import HYDRA_KEYS, closest
from cogmap.errors import CogmapError


def as_dataclass(cls: type, value, where: str):
    """`value` as an instance of the dataclass `cls`: itself, or built from its node's fields
    (Hydra's keys left out); a field `cls` does not have is refused in one line."""
    if isinstance(value, cls):
        return value
    if isinstance(value, DictConfig):
        value = OmegaConf.to_container(value, resolve=True)
    if not isinstance(value, dict):
        raise CogmapError(f"{where}: must be a mapping of {cls.__name__}'s fields, not {value!r}")
    fields = [f.name for f in dataclasses.fields(cls)]
    given = {k: v for k, v in value.items() if k not in HYDRA_KEYS}
    for key in given:
        if key not in fields:
            raise CogmapError(f"{where}.{key}: not a field of {cls.__name__}"
                              f"{closest(f'{where}.{key}', [f'{where}.{f}' for f in fields])}")
    return cls(**given)
