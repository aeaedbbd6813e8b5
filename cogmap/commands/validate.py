"""Checking a composed config before any work starts: each bad value is refused with one line
that names the key, the value and what is allowed."""
from __future__ import annotations

import hashlib
import math
from numbers import Integral, Real
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from cogmap.commands.resources import check_fits
from cogmap.config import CONF_DIR, GROUPS  # noqa: F401  (GROUPS: for the commands)
from cogmap.config.modalities import LEARNT_BY, check_shapes, learnt_by  # (and the resolvers)
from cogmap.config.room import validate_room  # (and the room/fields config node)
from cogmap.config.schedule import checked as checked_entry, entry_key  # (and schedule_schema)
from cogmap.config.schema import check_types, find_target, register_schemas
from cogmap.data.config import checked as checked_data  # (and the data_schema config node)
from cogmap.errors import CogmapError
from cogmap.method import Method, as_dataclass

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


register_schemas(CONF_DIR)   # the nodes the config files type by their classes (/schema@...)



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
    if not ok_type or not math.isfinite(value):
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


def _module_class(cfg, key):
    """A dotted path to a torch module class (a Gen^m of one's own, in any importable module)."""
    value = _get(cfg, key)
    if value is None:
        return
    import torch.nn
    found = find_target(value)
    if not (isinstance(found, type) and issubclass(found, torch.nn.Module)):
        raise CogmapError(f"{key}={value}: not an importable torch module class (e.g. "
                          f"cogmap.models.MotionGenerator)")


def validate(cfg: DictConfig) -> None:
    validate_room(cfg)
    validate_modalities(cfg)
    stage, modality = cfg.stage.name, cfg.modality
    allowed = list(cfg.stage.modalities)
    if not allowed:
        raise CogmapError(f"stage={stage}: none of this run's modalities is learnt by it "
                          f"(their learnt_by, conf/modalities/)")
    if modality not in allowed:
        raise CogmapError(f"modality={modality}: stage={stage} takes modality "
                          f"{' or '.join(allowed)}")
    if _get(cfg, "seed") is None:  # every run is seeded: its results are the seed's
        raise CogmapError("seed=None: must be an integer >= 0")
    _number(cfg, "seed", lo=0, integer=True)
    # Typed when composed (cogmap/config/schedule.py); the ranges of the run's stages' entries here (an
    # experiment's entry for a modality the run leaves out is never read).
    for key in dict.fromkeys([cfg.stage.schedule_key,
                              *(entry_key(cfg.schedule, k) for k, _, _ in cfg.pipeline)]):
        checked_entry(cfg.schedule, key)
    _number(cfg, "stage.epochs", lo=0, integer=True)
    for key in ("pretrain", "extend", "map"):  # before the stage keys that read them
        _number(cfg, f"mask.{key}", 0, 1)
    _module_class(cfg, "model.net.motion_generator._target_")
    _boolean(cfg, "ablation.correspondence")
    checked_data(cfg.data)   # typed when composed (cogmap/data/config.py); its ranges here
    _number(cfg, "threads", lo=1, integer=True)
    _boolean(cfg, "report")
    _number(cfg, "model.hidden_size", lo=1, integer=True)
    _number(cfg, "model.feature_size", lo=1, integer=True)
    # Every node with a `_target_`, typed by its constructor (cogmap/config/schema.py): those a file
    # types by its class were checked as Hydra composed; this is for the rest (a class chosen by
    # an interpolation, a node written inline) and for the values interpolations resolve to.
    # The ranges are the constructors' own (check_stage_arguments, below). After the keys
    # above, which are what a user sets and these nodes read.
    # (the method's, the ablation's and the probes' nodes first: the stages take them whole, and
    # a key of theirs is named where it is set)
    for key in ("method", "ablation", "diagnostic", "stage", "model", "modalities", "logger",
                "callbacks"):
        check_types(cfg, key)
    # the method's ranges, before the stages that read its fields (the pretrain stage its masks)
    as_dataclass(Method, cfg.method, "method")
    validate_trainer(cfg)
    check_fits(cfg)   # before anything is built for real: a network may not fit the memory
    check_stage_arguments(cfg)


def check_stage_arguments(cfg: DictConfig) -> None:
    """What the stage's constructor refuses (an unknown trainable part, an unknown motion
    source, ...): it is built once on the run's network, so that a pipeline refuses a bad value
    of its last stage before the first trains. The global random state is left as it was."""
    import torch   # (here: reading a config needs no torch)
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    from cogmap.stages.network import build_network

    with torch.random.fork_rng(devices=[]):
        try:
            instantiate(cfg.stage.module, net=build_network(cfg.model.net, cfg.seed), seed=cfg.seed)
        except InstantiationException as err:
            if isinstance(err.__cause__, CogmapError):
                raise err.__cause__ from None
            raise


MODALITY_KEYS = ("sense", "learnt_by", "encoder", "decoder", "datamodule")


def validate_modalities(cfg: DictConfig) -> None:
    """Each modality is complete, and its encoder and decoder fit what its sense gives."""
    modalities = cfg.get("modalities") or {}
    if not modalities:
        raise CogmapError("modalities=[]: a run needs at least one modality (conf/modalities/)")
    for m, spec in modalities.items():
        missing = [k for k in MODALITY_KEYS if not isinstance(spec, DictConfig) or k not in spec]
        if missing:
            raise CogmapError(f"modalities.{m}: {', '.join(missing)} missing (each modality "
                              f"declares {', '.join(MODALITY_KEYS)}; conf/modalities/)")
        _choice(cfg, f"modalities.{m}.learnt_by", LEARNT_BY)
        _boolean(cfg, f"modalities.{m}.encode_all")
        if spec.learnt_by in ("pretrain", "extend") and "encode_all" not in spec:
            raise CogmapError(f"modalities.{m}.encode_all missing: a modality learnt by "
                              f"{spec.learnt_by} says whether its encoder sees every frame")
    for stage in ("pretrain", "map"):
        found = learnt_by(modalities, stage)
        if len(found) > 1:
            raise CogmapError(f"modalities: {' and '.join(found)} are both learnt by {stage}; "
                              f"one modality is (its summary key is `{stage}`)")
    learnt = learnt_by(modalities, "pretrain", "extend") if cfg.modality == "joint" else \
        [m for m in modalities if m == cfg.modality]
    for m in learnt:  # the stage's own: a pipeline checks each stage before the first trains
        check_shapes(cfg, m)


def validate_trainer(cfg: DictConfig) -> None:
    """The trainer.* values (conf/trainer/): typed by lightning.Trainer's signature, and the
    ranges and choices its types do not say. Lightning's own messages for these are tracebacks,
    some only after the first epoch."""
    check_types(cfg, "trainer")
    _number(cfg, "trainer.max_epochs", lo=0, integer=True)
    _number(cfg, "trainer.log_every_n_steps", lo=1, integer=True)
    _number(cfg, "trainer.check_val_every_n_epoch", lo=1, integer=True)
    _number(cfg, "trainer.num_sanity_val_steps", lo=0, integer=True)
    _choice(cfg, "trainer.accelerator", ("cpu", "gpu", "cuda", "mps", "auto"))
    limit = _get(cfg, "trainer.limit_val_batches")
    if isinstance(limit, float):
        _number(cfg, "trainer.limit_val_batches", 0, 1)
    else:
        _number(cfg, "trainer.limit_val_batches", lo=0, integer=True)
    devices = _get(cfg, "trainer.devices")
    index = lambda d: isinstance(d, Integral) and not isinstance(d, bool)   # noqa: E731
    listed = isinstance(devices, ListConfig) and len(devices) and all(
        index(d) and d >= 0 for d in devices)
    if devices is not None and not (devices == "auto" or listed or (index(devices)
                                                                    and devices >= 1)):
        raise CogmapError(f"trainer.devices={devices!r}: must be a count >= 1, a list of device "
                          f"indices such as [1], or auto")
