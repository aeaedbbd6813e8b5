"""How reports name a run's options: an option's name, with every key the run set otherwise
than the option's file does ("cogmap+corr_grid=4"), so that a run with a key changed by hand
never reads as the option itself."""
from __future__ import annotations

import dataclasses
import functools
import hashlib
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from cogmap.config import CONF_DIR
from cogmap.config.schema import SCHEMA_GROUP
from cogmap.runs.identity import RESULT_FREE
from cogmap.runs.trusted import trusted_dirs


GENERATORS = "model/motion_generator"   # Gen^m's group: a method chooses its option


def config_dirs() -> tuple[Path, ...]:
    """Where options are looked up: conf/, then the config directories the user trusts (a
    run's own search path, examples/research/conf)."""
    return (CONF_DIR, *trusted_dirs())


def option_file(group: str, name: str) -> Path | None:
    """conf/<group>/<name>.yaml, or the first trusted directory's."""
    return next((p for d in config_dirs() if (p := d / group / f"{name}.yaml").is_file()), None)


def option_values(group: str, name: str) -> dict:
    """The keys of conf/<group>/<name>.yaml, with those of the options it builds on (its
    defaults list) beneath them, and the options of other groups it chooses there (as
    "<group>": option, e.g. "model/motion_generator": "soft_argmax"); {} for an option that
    does not exist (any more)."""
    return dict(_option_values(group, name, config_dirs()))


@functools.cache  # the config's own files: a report labels every run with them
def _option_values(group: str, name: str, dirs: tuple[Path, ...] = ()) -> dict:
    path = option_file(group, name)
    if path is None:
        return {}
    raw = OmegaConf.to_container(OmegaConf.load(path))
    values = {}
    for base in raw.pop("defaults", []):
        if isinstance(base, str) and base != "_self_":
            values.update(_option_values(group, base, dirs))
        elif isinstance(base, dict):
            for key, option in base.items():
                other = key.removeprefix("override ").split("@")[0]
                other = other[1:] if other.startswith("/") else f"{group}/{other}"
                if other == SCHEMA_GROUP:   # a typed node: its class's fields at their defaults
                    values.update(schema_defaults(str(option)))
                else:
                    values[other] = option
    return {**values, **raw}


def schema_defaults(target: str) -> dict:
    """The fields of the structured config typed by `target` (cogmap/config/schema.py) that have a
    default, at it (`_target_` left out)."""
    from cogmap.config.schema import structured_config
    return {f.name: f.default for f in dataclasses.fields(structured_config(target))
            if f.name != "_target_" and f.default is not dataclasses.MISSING
            and not (isinstance(f.default, str) and f.default == "???")}


@functools.cache  # the package's own files, read once for every run a report labels
def generator_class(option: str) -> str | None:
    """The class a Gen^m option (conf/model/motion_generator/<option>.yaml) is typed by."""
    for entry in (OmegaConf.load(path).get("defaults") or []
                  if (path := option_file(GENERATORS, option)) is not None else []):
        if isinstance(entry, DictConfig):
            return next((str(v) for k, v in entry.items()
                         if str(k).lstrip("/").split("@")[0] == SCHEMA_GROUP), None)
    return None


def generator_label(cfg: DictConfig, method: str) -> list[str]:
    """["motion_generator=<option>"] where the run's Gen^m is not its method's, else []."""
    node = OmegaConf.select(cfg, "model.net.motion_generator")
    used = None if node is None else node.get("_target_")
    chosen = option_values("method", method).get(GENERATORS) or \
        option_values("model", "cogmap").get(GENERATORS)
    if used is None:
        return []
    named = generator_option(OmegaConf.to_container(node, resolve=True))
    if named == chosen or (named is None and used == generator_class(chosen)):
        return []
    return [f"motion_generator={named or used}"]


def generator_option(values: dict) -> str | None:
    """The Gen^m option (conf/model/motion_generator/) a run's node was made from: of the options
    typed by its class, the one whose own keys it keeps most of and sets none otherwise."""
    best, kept = None, -1
    options = sorted({p.stem for d in config_dirs() for p in (d / GENERATORS).glob("*.yaml")})
    for stem in options:
        if generator_class(stem) != values.get("_target_"):
            continue
        own = {k: v for k, v in option_values(GENERATORS, stem).items()
               if not (isinstance(v, str) and v.startswith("${"))}   # (interpolations: any)
        if any(values.get(k, v) != v for k, v in own.items()):
            continue
        if len(own) > kept:
            best, kept = stem, len(own)
    return best


def option_label(node: DictConfig | None, group: str, default: str,
                 measures_only: tuple[str, ...] = ()) -> str:
    """A run's option of `group` as reports name it: the option's name, with every key the run
    set otherwise than that option does ("cogmap+corr_grid=4"), so that a run with a key changed
    by hand never reads as the option itself; keys in `measures_only` add measurements and
    change no result, so they do not count."""
    values = {} if node is None else OmegaConf.to_container(node, resolve=True)
    name = str(values.get("name", default))
    option = option_values(group, name)
    changed = [f"{k}={values[k]}" for k in sorted(values)   # (sorted: one label whatever the order)
               if k != "name" and k not in measures_only and option.get(k, values[k]) != values[k]]
    return "+".join([name, *changed])


def method_label(cfg: DictConfig) -> str:
    """The run's method, any research probe on it, and joint pretraining if it had it:
    "cogmap", "paper+walk_motion", "cogmap+joint_pretraining", ... Runs made before the method
    group existed ran the paper's method."""
    method = "+".join([option_label(OmegaConf.select(cfg, "method"), "method", "paper"),
                       *generator_label(cfg, OmegaConf.select(cfg, "method.name") or "paper")])
    probe = option_label(OmegaConf.select(cfg, "diagnostic"), "diagnostic", "none",
                         measures_only=tuple(k.removeprefix("diagnostic.") for k in RESULT_FREE
                                             if k.startswith("diagnostic.")))
    probe = probe.removeprefix("none+") if probe != "none" else ""
    steps = OmegaConf.select(cfg, "pipeline") or []   # (runs of any age keep their steps)
    joint = any(list(step)[1] == "pretrain_joint" for step in steps)
    return "+".join([method, *([probe] if probe else []), *(["joint_pretraining"] if joint else [])])


# Fields a room label lists before it calls the room one of its own.
ROOM_CHANGES_SHOWN = 3


@functools.cache  # the package's own files, read once for every run a report labels
def shipped_rooms() -> dict:
    """The rooms of conf/room/*.yaml by name, each built as its file sets it over Room's
    defaults (its `fields` base)."""
    from cogmap.sim import Room
    rooms = {}
    for path in sorted((CONF_DIR / "room").glob("*.yaml")):
        values = OmegaConf.to_container(OmegaConf.load(path))
        values.pop("defaults", None)
        rooms[path.stem] = Room(**values)
    return rooms


def room_label(room) -> str:
    """The room as reports name it: the shipped room it is ("paper", "doorway"), with every field
    it sets otherwise ("doorway+walk_into_walls=1.0"); a room further from every shipped one
    than ROOM_CHANGES_SHOWN fields is "own room <digest>", the digest of its fields (they are in
    the run's config), so that two such rooms are never taken for one."""
    def changes(shipped) -> list[str]:
        return [f"{f.name}={getattr(room, f.name)}" for f in dataclasses.fields(room)
                if getattr(room, f.name) != getattr(shipped, f.name)]

    name, changed = min(((n, changes(r)) for n, r in shipped_rooms().items()),
                        key=lambda item: len(item[1]))
    if len(changed) <= ROOM_CHANGES_SHOWN:
        return "+".join([name, *changed])
    return f"own room {hashlib.sha1(repr(room).encode()).hexdigest()[:6]}"


ROOM_SEPARATOR = " in "


def with_rooms(labels: list[str], rooms: list) -> list[str]:
    """Labels of runs (a method, ...), each with its room ("cogmap in doorway") where the runs
    walked in more than one room: what a report groups by, so that no room's runs are taken
    for seeds of another's. rooms: each run's Room, or its name (Run.room_name)."""
    names = [room if isinstance(room, str) else room_label(room) for room in rooms]
    if len(set(names)) <= 1:
        return list(labels)
    return [f"{label}{ROOM_SEPARATOR}{name}" for label, name in zip(labels, names)]
