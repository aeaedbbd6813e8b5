"""Config nodes typed from one source: the constructor they build. A node with a `_target_`
(a stage, the network and its parts) takes the types of its target's arguments, so a value of
the wrong type is refused in one line that names the key the user typed, before anything is
built; ranges are the constructors' own checks (they run when the pipeline builds every stage
once, before the first trains). Nothing is listed twice: a new argument, or a new class named
by `_target_`, is typed by its signature alone."""
from __future__ import annotations

import functools
import importlib
import inspect
import math
import types
import typing
from numbers import Integral, Real

from omegaconf import DictConfig, OmegaConf

from cogmap.errors import CogmapError

HYDRA_KEYS = ("_target_", "_partial_", "_recursive_", "_convert_", "_args_")


def find_target(target: str):
    """The class or function a dotted path names (None: not importable)."""
    module, _, name = str(target).rpartition(".")
    try:
        return getattr(importlib.import_module(module), name, None) if module else None
    except ImportError:
        return None


@functools.lru_cache(maxsize=None)
def argument_types(target: str) -> dict[str, object] | None:
    """{argument: type hint} of the class or function a `_target_` names (None: not importable,
    which instantiation reports itself)."""
    found = find_target(target)
    if found is None:
        return None
    init = found.__init__ if isinstance(found, type) else found
    try:
        hints = typing.get_type_hints(init)
    except Exception:   # a hint that names what its module does not import: untyped
        hints = {}
    params = inspect.signature(init).parameters
    return {k: hints.get(k, typing.Any) for k, p in params.items()
            if k != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}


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
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string",
            type(None): "null"}.get(hint, "a list" if origin in (list, tuple) or hint in (list, tuple)
                                    else "a mapping" if origin is dict or hint is dict
                                    else getattr(hint, "__name__", str(hint)))


def check_types(cfg: DictConfig, key: str) -> None:
    """The node at `key` and every node with a `_target_` inside it, against their targets'
    argument types; an argument the target does not take is refused too."""
    node = OmegaConf.select(cfg, key, throw_on_missing=False)
    if isinstance(node, DictConfig):
        _check(OmegaConf.to_container(node, resolve=True), key)


def _check(node, key: str) -> None:
    if isinstance(node, dict):
        target = node.get("_target_")
        types_ = argument_types(target) if isinstance(target, str) else None
        if types_ is not None:
            name = target.rpartition(".")[2]
            for arg, value in node.items():
                if arg in HYDRA_KEYS:
                    continue
                if arg not in types_:
                    raise CogmapError(f"{key}.{arg}: {name} takes no argument {arg}")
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
