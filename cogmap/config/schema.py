"""Config nodes typed from one source: the constructor they build.

A config file types a node by naming its class in its defaults list,
`- /schema@stage.module: cogmap.stages.MapStage`: the node then builds on a structured config
made from that constructor's signature (`structured_config`), whose `_target_` is the class, so
OmegaConf refuses a value of the wrong type, or an argument the class does not take, as Hydra
composes; the command line says it in one line (cogmap/commands/override_keys.py). Ranges are the
constructors' own checks (they run when the pipeline builds every stage once, before the first
trains). A node written inline, as a user's own modality file may, or one whose `_target_` is
set by hand, is typed the same way from its signature when the config is validated
(`check_types`), before anything is built. Nothing is listed twice:
a new argument, or a new class, is typed by its signature alone."""
from __future__ import annotations

import dataclasses
import difflib
import functools
import importlib
import inspect
import math
import types
import typing
from collections.abc import Mapping, Sequence
from numbers import Integral, Real
from pathlib import Path

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from cogmap.errors import CogmapError

HYDRA_KEYS = ("_target_", "_partial_", "_recursive_", "_convert_", "_args_")
# Arguments the code gives when it builds an object, never read from its node (so not in its
# schema), by the class that takes them and its subclasses: the network a stage trains and the
# run's seed; the Trainer's logger and callbacks (built from their own nodes); the room, cache,
# walk length, seed and batches of every data set (from `data` and the stage's schedule entry,
# cogmap/stages/data.py), and what a modality's data is told of it.
GIVEN_WHEN_BUILT = {
    "cogmap.stages.base.Stage": ("net", "seed"),
    "lightning.Trainer": ("logger", "callbacks"),
    "cogmap.data.modules.CogmapDataModule": ("room", "data_dir", "steps", "seed", "batch_size",
                                             "num_workers", "reference", "walk"),
    "cogmap.data.joint.JointDataModule": ("parts",),
}
# Arguments the code gives when it builds the object unless its node sets them: null in the
# schema. A modality's data is given the modality's name and sense; the held-out walks a stage
# reads besides its own (stage.reference) name theirs.
GIVEN_UNLESS_SET = {
    "cogmap.data.modules.SequenceDataModule": ("modality", "sense"),
}
# Where a class's **kwargs go to an object it makes rather than to its base: that object's
# class, less the arguments the class gives it itself (TensorBoard's writer, its log_dir).
KWARGS_GO_TO = {
    "lightning.pytorch.loggers.tensorboard.TensorBoardLogger":
        ("torch.utils.tensorboard.SummaryWriter", ("log_dir",)),
}
SCHEMA_GROUP = "schema"


def find_target(target: str):
    """The class or function a dotted path names (None: not importable)."""
    module, _, name = str(target).rpartition(".")
    try:
        return getattr(importlib.import_module(module), name, None) if module else None
    except ImportError:
        return None


def type_hints(function) -> dict[str, object]:
    try:
        return typing.get_type_hints(function)
    except Exception:   # a hint that names what its module does not import: untyped
        return {}


@functools.lru_cache(maxsize=None)
def argument_types(target: str) -> tuple[dict[str, object], bool] | None:
    """({argument: type hint}, whether it takes any other keyword too) of the class or function
    a `_target_` names (None: not importable, which instantiation reports itself)."""
    found = find_target(target)
    if found is None:
        return None
    if isinstance(found, type):
        named, takes_more = arguments(found)
    else:
        hints = type_hints(found)
        params = inspect.signature(found).parameters.values()
        named = [(p.name, p, hints.get(p.name, typing.Any)) for p in params
                 if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        takes_more = any(p.kind is p.VAR_KEYWORD for p in params)
    return {name: hint for name, _, hint in named}, takes_more


_PRIMITIVES = (int, float, bool, str, type(None))


def config_type(hint):
    """The type OmegaConf keeps for an argument of type `hint`: the hint itself where OmegaConf
    can check it (int, float, bool, str, their unions and Optional, lists and mappings of them),
    Any elsewhere (a module, a callable, a Literal: the constructor or `check_types` checks it)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint in _PRIMITIVES:
        return hint
    if origin in (typing.Union, types.UnionType) and all(a in _PRIMITIVES for a in args):
        return typing.Union[args]
    if origin in (list, tuple, Sequence) or hint in (list, tuple):
        inner = [a for a in args if a is not Ellipsis]
        return typing.List[config_type(inner[0]) if len(inner) == 1 else typing.Any]
    if origin in (dict, Mapping) and len(args) == 2 and args[0] is str:
        inner = config_type(args[1])
        return typing.Dict[str, inner] if inner is not typing.Any else typing.Any
    return typing.Any


_ABSENT = object()   # a default no config can hold


def config_value(value):
    """A constructor's default as the config holds it (a tuple as a list); `_ABSENT` where a
    config cannot hold it."""
    if isinstance(value, _PRIMITIVES):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, _PRIMITIVES) for v in value):
        return list(value)
    return _ABSENT


@functools.lru_cache(maxsize=None)
def structured_config(target: str) -> type:
    """A dataclass of the arguments of the class a dotted path names (`arguments`): each typed
    by `config_type`, at its constructor's default (an argument without one is required: ???),
    and `_target_`, the class. Left out: the arguments given when the object is built
    (GIVEN_WHEN_BUILT), and a default no config can hold (it stays the constructor's)."""
    found = find_target(target)
    if not isinstance(found, type):
        raise CogmapError(f"/{SCHEMA_GROUP}: {target} is not an importable class")
    given = given_arguments(found, GIVEN_WHEN_BUILT)
    unless_set = given_arguments(found, GIVEN_UNLESS_SET)
    fields = [("_target_", str, dataclasses.field(default=target))]
    for name, param, hint in arguments(found)[0]:
        if name in given:
            continue
        if name in unless_set:
            fields.append((name, typing.Optional[config_type(hint)],
                           dataclasses.field(default=None)))
            continue
        if dataclasses.is_dataclass(param.default) and not isinstance(param.default, type):
            # a node of its own (the method, the ablation): typed where its group's file
            # names its schema, here at its fields' defaults
            fields.append((name, typing.Any, dataclasses.field(
                default_factory=lambda d=param.default: dataclasses.asdict(d))))
            continue
        default = MISSING if param.default is param.empty else config_value(param.default)
        if default is _ABSENT:
            continue
        kind = config_type(hint)
        fields.append((name, kind, dataclasses.field(default_factory=lambda d=default: list(d))
                       if isinstance(default, list) else dataclasses.field(default=default)))
    return dataclasses.make_dataclass(f"{found.__name__}Config", fields)


def given_arguments(cls: type, table: dict[str, tuple[str, ...]]) -> set[str]:
    """The arguments `table` (GIVEN_WHEN_BUILT, GIVEN_UNLESS_SET) lists for a class or its bases."""
    return {name for path, names in table.items()
            if isinstance(base := find_target(path), type) and issubclass(cls, base)
            for name in names}


def arguments(cls: type) -> tuple[list[tuple[str, inspect.Parameter, object]], bool]:
    """(name, parameter, type hint) of each named argument of a class's constructor, where it
    passes **kwargs on those of the constructor it passes them to (the next in its MRO, or the
    class KWARGS_GO_TO names); and whether some **kwargs go elsewhere (any other keyword is
    taken, and not typed)."""
    found, seen = [], set()

    def add(function, skip=(), by_default=False):
        """by_default: an argument without a hint is typed by its default's type (a writer's
        flush_secs=120: an integer), where a library leaves its arguments untyped."""
        hints = type_hints(function)
        params = inspect.signature(function).parameters.values()
        for p in params:
            if p.name != "self" and p.name not in seen and p.name not in skip and \
                    p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                seen.add(p.name)
                hint = hints.get(p.name, type(p.default) if by_default and
                                 type(p.default) in (int, float, bool, str) else typing.Any)
                found.append((p.name, p, hint))
        return any(p.kind is p.VAR_KEYWORD for p in params)

    for owner in cls.__mro__:
        if "__init__" not in vars(owner) or owner is object:
            continue
        if not add(owner.__init__):
            return found, False
        if (passed := KWARGS_GO_TO.get(f"{owner.__module__}.{owner.__qualname__}")) and \
                isinstance(to := find_target(passed[0]), type):
            return found, add(to.__init__, skip=passed[1], by_default=True)
    return found, True


def defaults_list(path: Path) -> list:
    """A config file's defaults list, read as plain YAML (fast: a room file may list a hundred
    walls, and a user's may hold thousands, which OmegaConf would take seconds to load)."""
    import yaml
    try:
        node = yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except (yaml.YAMLError, OSError, UnicodeDecodeError):
        return []   # Hydra says what is wrong with it when it composes the file
    return (node.get("defaults") or []) if isinstance(node, dict) else []


def register_schemas(conf_dir: str | Path) -> None:
    """Register in Hydra's ConfigStore the structured config of every class that a file under
    `conf_dir` names in its defaults list (`/schema@<node>: <class>`), before Hydra composes."""
    store = ConfigStore.instance()
    for path in sorted(Path(conf_dir).rglob("*.yaml")):
        for entry in defaults_list(path):
            if isinstance(entry, dict):
                for key, target in entry.items():
                    if str(key).lstrip("/").split("@")[0] == SCHEMA_GROUP:
                        store.store(group=SCHEMA_GROUP, name=str(target),
                                    node=structured_config(str(target)))


def conforms(value, hint) -> bool:
    """Whether a plain config value (resolved) can be given for an argument of type `hint`."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is typing.Any or isinstance(hint, typing.TypeVar):
        return True
    if origin in (typing.Union, types.UnionType):
        return any(conforms(value, a) for a in args)
    if origin is typing.Literal:
        return any(value == a and type(value) is type(a) for a in args)
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, Integral) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
    if hint is str:
        return isinstance(value, str)
    if origin in (list, tuple) or hint in (list, tuple):
        if not isinstance(value, (list, tuple)):
            return False
        inner = [a for a in args if a is not Ellipsis]
        return all(conforms(v, inner[0]) for v in value) if len(inner) == 1 else True
    if origin is dict or hint is dict:
        if not isinstance(value, dict):
            return False
        return all(conforms(v, args[1]) for v in value.values()) if len(args) == 2 else True
    return True   # a module, a callable, ...: what Hydra builds from a nested node


def described(hint) -> str:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):   # each choice once (64 and "64" read alike)
        return " or ".join(dict.fromkeys(p for a in args for p in described(a).split(" or ")))
    if origin is typing.Literal:
        return " or ".join(str(a) for a in args)
    if origin in (list, tuple, Sequence) and len(args) == 1 and args[0] in PLURALS:
        return f"a list of {PLURALS[args[0]]}"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string",
            type(None): "null"}.get(hint, "a list" if origin in (list, tuple) or hint in (list, tuple)
                                    else "a mapping" if origin is dict or hint is dict
                                    else getattr(hint, "__name__", str(hint)))


PLURALS = {int: "integers", float: "numbers", str: "strings", bool: "true or false values"}


def closest(key: str, known: list[str]) -> str:
    """"; did you mean <the known key most like it>?", or nothing where none is close."""
    found = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    return f"; did you mean {found[0]}?" if found else ""


def check_types(cfg: DictConfig, key: str) -> None:
    """The node at `key` and every node with a `_target_` inside it, against their targets'
    argument types; an argument the target does not take is refused too."""
    node = OmegaConf.select(cfg, key, throw_on_missing=False)
    if isinstance(node, DictConfig):
        _check(OmegaConf.to_container(node, resolve=True), key)


def _check(node, key: str) -> None:
    if isinstance(node, dict):
        target = node.get("_target_")
        found = argument_types(target) if isinstance(target, str) else None
        if found is not None:
            types_, takes_more = found
            name = target.rpartition(".")[2]
            cls = find_target(target)
            unset = given_arguments(cls, GIVEN_UNLESS_SET) if isinstance(cls, type) else set()
            for arg, value in node.items():
                if arg in HYDRA_KEYS or (arg not in types_ and takes_more) or \
                        (value is None and arg in unset):   # given when it is built
                    continue
                if arg not in types_:
                    raise CogmapError(f"{key}.{arg}: not an argument of {target}"
                                      f"{closest(f'{key}.{arg}', [f'{key}.{a}' for a in types_])}")
                if isinstance(value, dict) and "_target_" in value:
                    continue   # built by Hydra from its own node (checked below)
                if not conforms(value, types_[arg]):
                    raise CogmapError(f"{key}.{arg}={value!r}: must be "
                                      f"{described(types_[arg])} ({name}'s {arg})")
        for arg, value in node.items():
            _check(value, f"{key}.{arg}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            _check(value, f"{key}[{i}]")
