"""Checking a composed config before any work starts: each bad value is refused with one line
that names the key, the value and what is allowed."""
from __future__ import annotations

import hashlib
from numbers import Integral, Real
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from cogmap.errors import CogmapError

# Job directories of a sweep are named after the overrides that the sweep varies; with many
# overrides that name passes the file system's 255 bytes. Long names keep their start and get a
# hash of the whole, so they stay readable and distinct.
DIRNAME_MAX = 120


def short_dirname(name: str) -> str:
    if len(name) <= DIRNAME_MAX:
        return name
    return f"{name[:DIRNAME_MAX - 9]}-{hashlib.sha1(name.encode()).hexdigest()[:8]}"


if not OmegaConf.has_resolver("cogmap_dirname"):
    OmegaConf.register_new_resolver("cogmap_dirname", short_dirname)


CONF_DIR = Path(__file__).resolve().parent.parent / "conf"

GROUPS = ("stage", "modality", "ablation", "diagnostic", "experiment", "trainer", "room", "model",
          "logger", "callbacks", "paths")


def check_group_choices(argv: list[str], conf_dir: str | Path) -> None:
    """Refuse `modality=smell` in one line before Hydra composes anything (Hydra's own message
    for an unknown option is a paragraph)."""
    for arg in argv:
        key, sep, value = arg.lstrip("+~").partition("=")
        if not sep or key not in GROUPS or "," in value or value in ("null", ""):
            continue  # not a group choice, or a sweep list that Hydra expands itself
        options = sorted(p.stem for p in (Path(conf_dir) / key).glob("*.yaml"))
        if value not in options:
            raise CogmapError(f"{key}={value}: unknown {key}; choose one of {', '.join(options)}")


def _get(cfg: DictConfig, key: str):
    return OmegaConf.select(cfg, key, throw_on_missing=False)


def _number(cfg, key, lo=None, hi=None, integer=False, lo_open=False):
    value = _get(cfg, key)
    if value is None:
        return
    kind = "an integer" if integer else "a number"
    ok_type = isinstance(value, Integral if integer else Real) and not isinstance(value, bool)
    rng = ""
    if lo is not None and hi is not None:
        rng = f" in [{lo}, {hi}]"
    elif lo is not None:
        rng = f" > {lo}" if lo_open else f" >= {lo}"
    if not ok_type:
        raise CogmapError(f"{key}={value!r}: must be {kind}{rng}")
    if (lo is not None and (value <= lo if lo_open else value < lo)) or (hi is not None and value > hi):
        raise CogmapError(f"{key}={value}: must be {kind}{rng}")


def _boolean(cfg, key):
    value = _get(cfg, key)
    if value is not None and not isinstance(value, bool):
        raise CogmapError(f"{key}={value!r}: must be true or false")


def _choice(cfg, key, choices):
    value = _get(cfg, key)
    if value is not None and value not in choices:
        raise CogmapError(f"{key}={value}: must be one of {', '.join(choices)}")


def validate(cfg: DictConfig) -> None:
    stage, modality = cfg.stage.name, cfg.modality.name
    allowed = list(cfg.stage.modalities)
    if modality not in allowed:
        raise CogmapError(f"modality={modality}: stage={stage} takes modality "
                          f"{' or '.join(allowed)}")
    _number(cfg, "seed", lo=0, integer=True)
    _number(cfg, "stage.epochs", lo=0, integer=True)
    _number(cfg, "stage.module.prob_mask", 0, 1)
    _number(cfg, "stage.module.reference_prob_mask", 0, 1)
    _number(cfg, "stage.module.lr", lo=0, lo_open=True)
    _number(cfg, "stage.module.steps", lo=1, integer=True)
    _number(cfg, "stage.module.corr_weight", lo=0)
    _number(cfg, "stage.module.corr_grid", lo=2, integer=True)
    _choice(cfg, "stage.module.motion_source", ("gen", "zero", "walk"))
    _choice(cfg, "stage.module.goal_source", ("map", "vision"))
    _number(cfg, "stage.module.goal_settle_steps", lo=0, integer=True)
    _boolean(cfg, "modality.encode_all")
    _boolean(cfg, "stage.module.unit_motion")
    _number(cfg, f"schedule.{cfg.stage.schedule_key}.n_train", lo=1, integer=True)
    _number(cfg, f"schedule.{cfg.stage.schedule_key}.steps", lo=1, integer=True)
    _number(cfg, "data.batch_size", lo=1, integer=True)
    _number(cfg, "data.n_train", lo=1, integer=True)
    _number(cfg, "data.n_val", lo=2, integer=True)   # the probes need two halves
    _number(cfg, "data.n_nav_train", lo=1, integer=True)
    _number(cfg, "data.n_nav_val", lo=2, integer=True)
    _number(cfg, "data.steps", lo=1, integer=True)
    _number(cfg, "data.num_workers", lo=0, integer=True)
    _number(cfg, "threads", lo=1, integer=True)
    _number(cfg, "model.hidden_size", lo=1, integer=True)
    _number(cfg, "model.feature_size", lo=1, integer=True)


def diagnostic_label(node: DictConfig | None) -> str:
    """A run's diagnostic as reports name it: the option's name, with every key the run set
    otherwise than that option does ("displacement_dense+goal_settle_steps=30"; a key override
    of the paper's method alone: "goal_settle_steps=30"). "none" only for the paper's method."""
    values = {} if node is None else OmegaConf.to_container(node, resolve=True)
    name = str(values.get("name", "none"))
    option = {}
    for stem in ("none", name):  # every option builds on none (its defaults list)
        path = CONF_DIR / "diagnostic" / f"{stem}.yaml"
        if path.is_file():
            option.update(OmegaConf.to_container(OmegaConf.load(path)))
    changed = [f"{k}={v}" for k, v in values.items() if k != "name" and option.get(k, v) != v]
    return "+".join(([] if name == "none" and changed else [name]) + changed)
