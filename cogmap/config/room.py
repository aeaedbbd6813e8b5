"""The room as config: conf/room/<name>.yaml builds on the node `room/fields`, cogmap.sim.Room's
fields with their defaults, so the paper's room is written once (in the dataclass) and a room
file or `room.<field>=...` overrides any field. Importing this module registers the node."""
from __future__ import annotations

import dataclasses
from pathlib import Path
from numbers import Real

from hydra.core.config_store import ConfigStore
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from cogmap.config.schema import HYDRA_KEYS, closest
from cogmap.errors import CogmapError
from cogmap.sim.room import LAYOUT_FIELDS, MAX_WALLS, Room, default_layout


def room_fields() -> dict:
    """The node `room/fields`. The positions the dataclass derives from half_size when they are
    unset are derived here too, by an interpolation of room.half_size: a room file that changes
    half_size moves them, and a run's saved (resolved) config holds their values."""
    def plain(value):
        return [plain(v) for v in value] if isinstance(value, tuple) else value

    node = {"_target_": "cogmap.sim.Room"}
    for field in dataclasses.fields(Room):
        node[field.name] = (f"${{cogmap_room_layout:{field.name},${{room.half_size}}}}"
                            if field.name in LAYOUT_FIELDS else plain(field.default))
    return node


def _room_layout(name: str, half_size) -> list | None:
    if isinstance(half_size, bool) or not isinstance(half_size, Real) or not half_size > 0:
        return None  # the room refuses the half_size itself, in one line
    return [list(point) for point in default_layout(name, half_size)]


if not OmegaConf.has_resolver("cogmap_room_layout"):
    OmegaConf.register_new_resolver("cogmap_room_layout", _room_layout)
ConfigStore.instance().store(group="room", name="fields", node=room_fields())


def validate_room(cfg: DictConfig) -> None:
    """The room builds: a key that is no field of cogmap.sim.Room is refused with the closest
    field, and the Room refuses walls, corners and points that do not fit."""
    fields = [f.name for f in dataclasses.fields(Room)]
    for key in cfg.room.keys():
        if key not in fields and key not in HYDRA_KEYS:
            raise CogmapError(f"room.{key}: not a field of the room"
                              f"{closest(f'room.{key}', [f'room.{f}' for f in fields])}")
    try:
        instantiate(cfg.room)
    except InstantiationException as err:  # Hydra wraps what the constructor raises
        if isinstance(err.__cause__, CogmapError):
            raise err.__cause__ from None
        raise CogmapError(f"room: {err.__cause__ or err}".splitlines()[0]) from None


def check_room_file(argv: list[str], dirs) -> None:
    """Refuse a room file (`room=NAME` in one of the config directories `dirs`) with more
    inner walls and obstacles than a room may hold, before Hydra composes it: composing ten
    thousand walls alone takes minutes and gigabytes. The file is read as plain YAML, fast."""
    import yaml
    names = [a.partition("=")[2] for a in argv if a.lstrip("+").startswith("room=")]
    if not names or "," in names[-1]:
        return
    for folder in dirs:
        path = Path(folder) / "room" / f"{names[-1]}.yaml"
        if not path.is_file():
            continue
        try:
            node = yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        except (yaml.YAMLError, OSError, UnicodeDecodeError):
            return   # Hydra says what is wrong with it
        if isinstance(node, dict):
            count = sum(len(v) for k in ("inner_walls", "obstacles")
                        if isinstance(v := node.get(k), list))
            if count > MAX_WALLS:
                raise CogmapError(f"room={names[-1]}: {path} holds {count} inner walls and "
                                  f"obstacles; a room holds at most {MAX_WALLS}")
        return
