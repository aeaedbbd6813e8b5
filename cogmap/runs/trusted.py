"""A run's files are data: what reading them may build, and how they are parsed.

A run or snapshot someone shares can hold any text in its configs. Reading it (cogmap.load_run,
cogmap-report, a model.pt's own config) builds objects only from the classes and functions that
cogmap's shipped configs name (conf/) and those named in a config directory the user trusts
(a `hydra.searchpath` of the pipeline that wrote the run, `load_run(path, config_dirs=...)`,
`cogmap-report --config-dir`). Any other `_target_` is refused in one line naming its key, before
anything is built: `{_target_: cogmap.runs.io.write_text, _args_: [...]}` in a shared run writes no
file. The YAML of a run is read without anchors and aliases (an alias bomb hangs the parser) and
up to a size no run of cogmap's comes near."""
from __future__ import annotations

import functools
import re
from pathlib import Path

import yaml
from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException
from omegaconf._utils import get_yaml_loader   # OmegaConf's own YAML rules (read_config)

from cogmap.config import CONF_DIR
from cogmap.errors import CogmapError

# A run's largest config, run_config.yaml, is about 30 KB; a hundred times that is no run's.
MAX_CONFIG_BYTES = 4 << 20
# Targets the code sets itself when it composes a node (cogmap/config/room.py).
SET_BY_CODE = ("cogmap.sim.Room",)
_TARGET = re.compile(r"_target_[\"']?\s*:\s*[\"']?([\w.]+)")
_SCHEMA = re.compile(r"/schema@[^:\s]+\s*:\s*([\w.]+)")
_user_dirs: list[Path] = []


def trust_config_dirs(dirs) -> None:
    """Add the user's own config directories to those whose targets a run may name."""
    for d in dirs or ():
        d = Path(d).expanduser().resolve()
        if d not in _user_dirs:
            _user_dirs.append(d)


def trusted_dirs() -> tuple[Path, ...]:
    """The user's config directories trusted so far (besides conf/)."""
    return tuple(_user_dirs)


def trusted_targets() -> frozenset[str]:
    """Every `_target_` and typed node's class that conf/ and the trusted directories name."""
    return _targets_in((CONF_DIR, *_user_dirs))


@functools.lru_cache(maxsize=8)
def _targets_in(dirs: tuple[Path, ...]) -> frozenset[str]:
    found = set(SET_BY_CODE)
    for d in dirs:
        for path in sorted(Path(d).rglob("*.yaml")):
            text = path.read_text(errors="replace")
            found.update(_TARGET.findall(text))
            found.update(_SCHEMA.findall(text))
    return frozenset(found)


def check_targets(node, where: str) -> None:
    """Refuse, in one line naming the key, a node (a config, or a plain dict or list) with a
    `_target_` anywhere inside it that no trusted config names."""
    trusted = trusted_targets()
    for key, target in _targets(node, ""):
        if target not in trusted:
            raise CogmapError(
                f"{where}: {key or '_target_'} names {target!r}, which no config of cogmap's "
                f"names; a run's files are data and build only cogmap's classes (a class of "
                f"your own: pass the config directory that names it, load_run(path, "
                f"config_dirs=[...]) or cogmap-report --config-dir DIR)")


def _targets(node, prefix: str):
    if isinstance(node, (DictConfig, ListConfig)):
        node = OmegaConf.to_container(node, resolve=False)
    if isinstance(node, dict):
        for key, value in node.items():
            path = f"{prefix}.{key}" if prefix else str(key)
            if key == "_target_":
                yield path, str(value)
            else:
                yield from _targets(value, path)
    elif isinstance(node, (list, tuple)):
        for i, value in enumerate(node):
            yield from _targets(value, f"{prefix}[{i}]")


def build(node, where: str, **kwargs):
    """hydra.utils.instantiate(node, **kwargs) once check_targets has passed the node (its
    interpolations resolved first, so that none can name a target of its own)."""
    from hydra.utils import instantiate   # (hydra's import is not free)
    node = resolved(node, where)
    check_targets(node, where)
    return instantiate(node, **kwargs)


def resolved(node, where: str):
    """A config node as plain containers, its interpolations resolved: refused in one line if
    they do not resolve. A plain dict or list is given back as it is."""
    if not isinstance(node, (DictConfig, ListConfig)):
        return node
    try:
        return OmegaConf.to_container(node, resolve=True)
    except Exception as err:
        raise CogmapError(f"{where}: its config does not resolve ({type(err).__name__})") \
            from None


class _ConfigLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's C parser where PyYAML has it (several times the pure-Python one's speed: a
    report reads a dozen configs), with OmegaConf's own loader's rules of what a scalar is
    (`1e-3` a float, no timestamps) and which tags exist: it makes of a run's YAML exactly what
    OmegaConf.create makes of it. A key given twice is refused, as OmegaConf refuses it."""
    _omegaconfs = get_yaml_loader()
    yaml_implicit_resolvers = _omegaconfs.yaml_implicit_resolvers
    yaml_constructors = _omegaconfs.yaml_constructors

    def construct_mapping(self, node, deep=False):
        scalar = yaml.resolver.BaseResolver.DEFAULT_SCALAR_TAG
        keys = [k.value for k, _ in node.value if k.tag == scalar]
        if len(keys) != len(set(keys)):
            raise yaml.constructor.ConstructorError(None, None, "found a duplicate key",
                                                    node.start_mark)
        return yaml.constructor.SafeConstructor.construct_mapping(self, node, deep=deep)


def read_config_data(path: str | Path) -> dict:
    """A run's YAML config as plain data (a dict): refused in one line if it is larger than any
    run's, uses anchors or aliases, or is not YAML of a mapping."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_CONFIG_BYTES:
            raise CogmapError(f"{path} is {size / 2**20:.0f} MiB, larger than any run's config "
                              f"({MAX_CONFIG_BYTES >> 20} MiB at most): not read")
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise CogmapError(f"{path} cannot be read ({type(err).__name__})") from None
    try:
        for event in yaml.parse(text, Loader=_ConfigLoader):
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
                raise CogmapError(f"{path} uses YAML anchors or aliases, which no run's config "
                                  f"does: not read")
        data = yaml.load(text, Loader=_ConfigLoader)
    except yaml.YAMLError as err:
        raise CogmapError(f"{path} is not valid YAML ({type(err).__name__})") from None
    if data is None:   # an empty file: an empty config, as OmegaConf reads it
        data = {}
    if not isinstance(data, dict):
        raise CogmapError(f"{path} is not a config (its YAML is not a mapping)")
    return data


def read_config(path: str | Path) -> DictConfig:
    """A run's YAML config as a DictConfig (read_config_data's, refused as it refuses)."""
    data = read_config_data(path)
    try:
        return OmegaConf.create(data)
    except (OmegaConfBaseException, AssertionError, TypeError, ValueError) as err:
        # (a key or value OmegaConf cannot hold)
        raise CogmapError(f"{path} is not a config OmegaConf can hold ({type(err).__name__})") \
            from None
