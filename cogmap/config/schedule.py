"""The `schedule` node's schema: each pipeline stage's entry (epochs, training sequences, their
length, Adam's learning rate and its decay), typed so that OmegaConf refuses a value of the wrong
type when the config is composed; the ranges are checked when an entry is built (`checked`).
conf/config.yaml, the modalities' files and the experiments hold the numbers. Importing this
module registers the node `schedule_schema` that conf/config.yaml's `schedule` builds on."""
from __future__ import annotations

from dataclasses import dataclass, fields

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from cogmap.errors import CogmapError

LR_SCHEDULES = ("constant", "cosine")


@dataclass
class ScheduleEntry:
    epochs: int = MISSING      # passes over the training sequences
    n_train: int = MISSING     # training sequences (or navigation pairs)
    steps: int = MISSING       # steps per training sequence
    lr: float = MISSING        # Adam's learning rate: its steps are about lr long, > 1 diverges
    lr_schedule: str = "constant"   # constant (the paper's) or cosine (decayed to 0 over epochs)

    def __post_init__(self):
        for name, least in (("epochs", 0), ("n_train", 1), ("steps", 1)):
            if getattr(self, name) < least:
                raise ValueError(f"{name}={getattr(self, name)}: must be an integer >= {least}")
        if not 0 < self.lr <= 1:
            raise ValueError(f"lr={self.lr:g}: must be a number in (0, 1]")
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule={self.lr_schedule!r}: must be one of "
                             f"{', '.join(LR_SCHEDULES)}")


ConfigStore.instance().store(name="schedule_schema", node={
    "schedule": DictConfig({}, key_type=str, element_type=ScheduleEntry)})


def entry_key(schedule: DictConfig, key: str) -> str:
    """The entry a pipeline step reads: its own (extend_touch), or, for an extend step of a
    modality that brings none (a modality of one's own), the experiment's `extend` entry, so
    that its epochs follow the schedule (one under experiment=smoke) unless it sets its own."""
    if key not in schedule and key.startswith("extend_") and "extend" in schedule:
        return "extend"
    return key


if not OmegaConf.has_resolver("cogmap_schedule_key"):
    OmegaConf.register_new_resolver(
        "cogmap_schedule_key", lambda key, *, _root_: entry_key(_root_.schedule, key))


def checked(node: DictConfig, key: str) -> ScheduleEntry:
    """The composed entry schedule.<key> as a ScheduleEntry, its ranges checked: a bad value is
    refused in one line naming the key."""
    try:
        return OmegaConf.to_object(node[key])
    except ValueError as err:
        raise CogmapError(f"schedule.{key}.{err}") from None
    except Exception as err:   # a field left unset, an interpolation that points nowhere
        raise CogmapError(f"schedule.{key}: {str(err).splitlines()[0]}") from None


def schema_default(key: str):
    """The default the schema gives a dotted key (schedule.<entry>.<field>), '<unset>' where it
    gives none: a field a saved config predates is at this default, not a change of the run."""
    parts = key.split(".")
    if len(parts) == 3 and parts[0] == "schedule":
        for f in fields(ScheduleEntry):
            if f.name == parts[2] and f.default is not MISSING:
                return f.default
    return "<unset>"
