"""A key the config does not have is refused in one line naming the closest one it has:
`shedule.map.epochs=3` or `methd=paper` on the command line (Hydra's own message for these is a
paragraph about struct mode), or `+trainer.foo=1`, an argument the class of a typed node does
not take. A value of the wrong type for a typed node (`data.n_train=abc`,
`stage.module.prob_mask=abc`) is refused in one line too, as OmegaConf refuses it when Hydra
composes."""
from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ValidationError

from cogmap.config import GROUPS
from cogmap.config.schema import closest, described
from cogmap.errors import CogmapError

_ABSENT = object()
_DELETED = object()  # the value of ~key
_SWEPT = object()    # the values of a sweep, which Hydra checks one job at a time


def config_keys(node: DictConfig, prefix: str = "") -> list[str]:
    """Every dotted key of a config, its interpolations left unresolved."""
    keys = []
    for key in node.keys():
        path = f"{prefix}{key}"
        keys.append(path)
        child = node._get_node(key)
        if isinstance(child, DictConfig) and not child._is_interpolation() \
                and not child._is_missing() and not child._is_none():
            keys += config_keys(child, path + ".")
    return keys


def parsed(lines: list[str]) -> list:
    """The overrides as Hydra's parser reads them; one it cannot read refused in one line that
    names it (Hydra's own message is four lines and a link)."""
    parser = OverridesParser.create()
    for line in lines:
        try:
            parser.parse_overrides([line])
        except Exception as err:
            said = next((s.strip() for s in str(err).splitlines() if s.strip()), "")
            raise CogmapError(f"{line}: not an override Hydra can read ({said}); write "
                              f"key=value, the key in plain letters, digits, _ and ., the value "
                              f"a number, a word or a quoted string") from None
    return parser.parse_overrides(lines)


def check_override_keys(argv: list[str], conf_dir: str | Path) -> None:
    """Refuse an override (`key=value`, `~key`) of a key that the config, composed with the
    command's config-group choices, does not have; keys added with `+` are the user's own."""
    overrides = parsed([a for a in argv if ("=" in a or a.startswith("~")) and not a.startswith("-")])
    groups, keys, added = [], [], []
    for o in overrides:
        key = o.key_or_group
        if key == "hydra.searchpath" or (key in GROUPS and not o.is_sweep_override()):
            groups.append(o.input_line)
        elif key.startswith("hydra") or key in GROUPS or "/" in key or o.package:
            continue
        elif o.is_add() or o.is_force_add():
            added.append(key)
        else:
            keys.append((key, o.input_line, _DELETED if o.is_delete() else
                         _SWEPT if o.is_sweep_override() else o.value()))
    if not keys and not added:
        return
    try:
        with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
            cfg = compose("config", overrides=groups)
    except Exception:  # the groups do not compose: Hydra says why
        return
    for key, line, value in keys:
        if OmegaConf.select(cfg, key, default=_ABSENT, throw_on_resolution_failure=False) \
                is _ABSENT:
            add = "" if line.startswith("~") else f" (+{line} would add it)"
            raise CogmapError(f"{line}: the config has no key {key}"
                              f"{closest(key, [*config_keys(cfg), *GROUPS])}{add}")
        if value is not _SWEPT:
            check_typed_value(cfg, key, value)
    for key in added:
        check_typed_addition(cfg, key)


def typed_parent(cfg: DictConfig, key: str):
    """(the node holding `key`, its schema, the key's last part); the schema is None where that
    node is not typed (a plain mapping, or no node)."""
    parent_key, _, leaf = key.rpartition(".")
    parent = OmegaConf.select(cfg, parent_key, throw_on_resolution_failure=False) \
        if parent_key else cfg
    schema = OmegaConf.get_type(parent) if isinstance(parent, DictConfig) else None
    return parent, schema if dataclasses.is_dataclass(schema) else None, leaf


def schema_name(schema: type) -> str:
    """What a message calls a schema: the class it types (MapStage), else its own name."""
    target = getattr(schema, "_target_", None)
    return str(target).rpartition(".")[2] if target else schema.__name__


def check_typed_addition(cfg: DictConfig, key: str) -> None:
    """Refuse `+key=value` in one line where the key's node is typed and has no such field."""
    parent, schema, leaf = typed_parent(cfg, key)
    if schema is None or leaf in parent:
        return   # (an existing key: Hydra says it cannot add it)
    known = [f"{key.rpartition('.')[0]}.{k}" for k in parent if k != "_target_"]
    target = getattr(schema, "_target_", None)
    raise CogmapError(f"{key}: not an argument of {target}{closest(key, known)}" if target else
                      f"{key}: {schema.__name__} has no field {leaf}{closest(key, known)}")


def check_typed_value(cfg: DictConfig, key: str, value) -> None:
    """Refuse `value` for `key` in one line where the key's node is typed (a structured config,
    such as `data`) and OmegaConf would refuse it."""
    parent, schema, leaf = typed_parent(cfg, key)
    if schema is None:
        return
    if value is _DELETED:
        raise CogmapError(f"~{key}: {schema_name(schema)} needs its {leaf}; set it instead "
                          f"({key}=...)")
    try:
        OmegaConf.update(parent, leaf, value, merge=True)
    except ValidationError:
        hint = typing.get_type_hints(schema).get(leaf)
        raise CogmapError(f"{key}={value!r}: must be {described(hint)} "
                          f"({schema_name(schema)}'s {leaf})") from None
