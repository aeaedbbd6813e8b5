"""The range checks of an object's arguments, refused in one line that names the config key
(`node`.`key`), in the words of cogmap.commands.validate: a stage's (stage.module), the method's (method)."""
from __future__ import annotations

from numbers import Integral

from cogmap.errors import CogmapError


def check_choice(key: str, value, choices: tuple, node: str = "stage.module") -> None:
    """An argument that must be one of `choices`."""
    if value not in choices:
        raise CogmapError(f"{node}.{key}={value}: must be one of {', '.join(choices)}")


def check_number(key: str, value: float | None, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, node: str = "stage.module") -> None:
    """A number argument (None: unset) in [lo, hi] (lo_open: (lo, hi])."""
    if value is None:
        return
    rng = (f" in {'(' if lo_open else '['}{lo}, {hi}]" if lo is not None and hi is not None
           else f" > {lo}" if lo_open else f" >= {lo}" if lo is not None else "")
    if (lo is not None and (value <= lo if lo_open else value < lo)) or (hi is not None
                                                                         and value > hi):
        raise CogmapError(f"{node}.{key}={value:g}: must be a number{rng}")


def check_at_least(key: str, value: int | None, lo: int, node: str = "stage.module") -> None:
    """An integer argument (None: unset) that must be at least `lo`."""
    if value is not None and (not isinstance(value, Integral) or isinstance(value, bool)
                              or value < lo):
        raise CogmapError(f"{node}.{key}={value!r}: must be an integer >= {lo}")
