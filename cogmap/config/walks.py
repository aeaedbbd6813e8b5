"""The walk models cogmap ships (conf/walk/<name>.yaml), built from their files: the report's
table of the map under other walks, and `run.draw_walks(walk="smooth_turning")`, read the same
numbers a run with `walk=<name>` trains on."""
from __future__ import annotations

from omegaconf import OmegaConf

from cogmap.config import CONF_DIR
from cogmap.config.schema import find_target
from cogmap.errors import CogmapError

WALK_DIR = CONF_DIR / "walk"


def shipped_walk_names() -> list[str]:
    """The paper's first, then the others by name."""
    names = sorted(p.stem for p in WALK_DIR.glob("*.yaml"))
    return sorted(names, key=lambda n: n != "random_destination")


def single_walk_names() -> list[str]:
    """The shipped walk models less the mixture of them (`mixed`)."""
    return [name for name in shipped_walk_names() if name != "mixed"]


def shipped_walk(name: str):
    """The walk model conf/walk/<name>.yaml describes: the class its schema line names, built
    from the file's numbers."""
    path = WALK_DIR / f"{name}.yaml"
    if not path.is_file():
        raise CogmapError(f"walk={name}: no such walk; the shipped ones are "
                          f"{', '.join(shipped_walk_names())}")
    node = OmegaConf.to_container(OmegaConf.load(path))
    schema = [entry for entry in node.pop("defaults", []) if isinstance(entry, dict)
              and any(key.startswith("/schema@") for key in entry)]
    target = next(iter(schema[0].values())) if schema else None
    cls = find_target(target) if target else None
    if cls is None:
        raise CogmapError(f"{path}: its defaults name no walk class (- /schema@_here_: <class>)")
    return cls(**node)
