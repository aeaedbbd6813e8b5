"""Checking a composed config before any work starts: each bad value is refused with one line
that names the key, the value and what is allowed."""
from __future__ import annotations

import functools
import hashlib
import math
from numbers import Integral, Real
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from cogmap.errors import CogmapError
from cogmap.modalities import LEARNT_BY, check_shapes, learnt_by  # (and the resolvers)
from cogmap.resources import check_fits
from cogmap.data.config import checked as checked_data  # (and the data_schema config node)
from cogmap.room_config import validate_room  # (and the room/fields config node)
from cogmap.schedule import checked as checked_entry, schema_default  # (and schedule_schema)
from cogmap.schema import arguments, check_types, config_value, find_target, register_schemas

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
register_schemas(CONF_DIR)   # the nodes the config files type by their classes (/schema@...)

GROUPS = ("stage", "modalities", "method", "pretraining", "ablation", "diagnostic", "experiment",
          "trainer", "room", "model", "logger", "callbacks", "paths")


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
    # Typed when composed (cogmap/schedule.py); the ranges of the run's stages' entries here (an
    # experiment's entry for a modality the run leaves out is never read).
    for key in dict.fromkeys([cfg.stage.schedule_key, *(k for k, _, _ in cfg.pipeline)]):
        checked_entry(cfg.schedule, key)
    _number(cfg, "stage.epochs", lo=0, integer=True)
    for key in ("pretrain", "extend", "map"):  # before the stage keys that read them
        _number(cfg, f"mask.{key}", 0, 1)
    _module_class(cfg, "method.motion_generator")
    _number(cfg, "stage.anchored_walks", lo=0, hi=1)
    checked_data(cfg.data)   # typed when composed (cogmap/data/config.py); its ranges here
    _number(cfg, "threads", lo=1, integer=True)
    _boolean(cfg, "report")
    _number(cfg, "model.hidden_size", lo=1, integer=True)
    _number(cfg, "model.feature_size", lo=1, integer=True)
    # Every node with a `_target_`, typed by its constructor (cogmap/schema.py): those a file
    # types by its class were checked as Hydra composed; this is for the rest (a class chosen by
    # an interpolation, a node written inline) and for the values interpolations resolve to.
    # The ranges are the constructors' own (check_stage_arguments, below). After the keys
    # above, which are what a user sets and these nodes read.
    for key in ("stage", "model", "modalities", "logger", "callbacks"):
        check_types(cfg, key)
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

    with torch.random.fork_rng(devices=[]):
        try:
            instantiate(cfg.stage.module, net=instantiate(cfg.model.net), seed=cfg.seed)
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


def option_values(group: str, name: str) -> dict:
    """The keys of conf/<group>/<name>.yaml, with those of the options it builds on (its
    defaults list) beneath them; {} for an option that does not exist (any more)."""
    return dict(_option_values(group, name))


@functools.cache  # the package's own files: a report labels every run with them
def _option_values(group: str, name: str) -> dict:
    path = CONF_DIR / group / f"{name}.yaml"
    if not path.is_file():
        return {}
    raw = OmegaConf.to_container(OmegaConf.load(path))
    values = {}
    for base in raw.pop("defaults", []):
        if isinstance(base, str) and base != "_self_":
            values.update(_option_values(group, base))
    return {**values, **raw}


def option_label(node: DictConfig | None, group: str, default: str,
                 measures_only: tuple[str, ...] = ()) -> str:
    """A run's option of `group` as reports name it: the option's name, with every key the run
    set otherwise than that option does ("cogmap+corr_grid=4"), so that a run with a key changed
    by hand never reads as the option itself; keys in `measures_only` add measurements and
    change no result, so they do not count."""
    values = {} if node is None else OmegaConf.to_container(node, resolve=True)
    name = str(values.get("name", default))
    option = option_values(group, name)
    changed = [f"{k}={v}" for k, v in values.items()
               if k != "name" and k not in measures_only and option.get(k, v) != v]
    return "+".join([name, *changed])


def method_label(cfg: DictConfig) -> str:
    """The run's method, any research probe on it, and joint pretraining if it had it:
    "cogmap", "paper+walk_motion", "cogmap+joint_pretraining", ... Runs made before the method
    group existed ran the paper's method."""
    method = option_label(OmegaConf.select(cfg, "method"), "method", "paper")
    probe = option_label(OmegaConf.select(cfg, "diagnostic"), "diagnostic", "none",
                         measures_only=tuple(k.removeprefix("diagnostic.") for k in RESULT_FREE
                                             if k.startswith("diagnostic.")))
    probe = probe.removeprefix("none+") if probe != "none" else ""
    steps = OmegaConf.select(cfg, "pipeline") or []   # (runs of any age keep their steps)
    joint = any(list(step)[1] == "pretrain_joint" for step in steps)
    return "+".join([method, *([probe] if probe else []), *(["joint_pretraining"] if joint else [])])


# What one stage's result depends on, besides its schedule entry and its starting weights.
STAGE_RESULT_KEYS = ("seed", "room", "model", "modality", "modalities", "stage", "data",
                     "trainer")


def stage_result_keys(cfg: DictConfig) -> tuple[str, ...]:
    return (*STAGE_RESULT_KEYS, f"schedule.{cfg.stage.schedule_key}")


# Parts of the network that only the stage training them uses: what they are cannot change
# another stage's result (a pretrained LSTM is the same whichever Gen^m the map stage will use).
OWN_STAGE_PARTS = ("motion_generator", "navigator")


def stage_result_free(cfg: DictConfig) -> tuple[str, ...]:
    trained = set(OmegaConf.select(cfg, "stage.module.trainable") or ())
    return tuple(f"model.net.{part}" for part in OWN_STAGE_PARTS if part not in trained)


# What a run's results do not depend on: where it writes, how it logs and shows progress, how
# many threads and which devices compute it, how checkpoints are written, where its starting
# weights lie, whether the map stage also measures how its motions were learnt (more figures,
# the same results), and whether the pipeline ends with the report.
RESULT_FREE = ("paths", "hydra", "logger", "callbacks", "threads", "share_stages_dir", "report",
               "init_from", "ckpt_path", "trainer.accelerator", "trainer.devices",
               "trainer.strategy", "trainer.num_nodes", "trainer.plugins",
               "diagnostic.map_diagnostics", "stage.module.diagnostics")


def result_config(cfg: DictConfig, keep: tuple[str, ...] | None = None,
                  drop: tuple[str, ...] = ()) -> dict:
    """The resolved config less RESULT_FREE (and only the dotted keys in `keep`, if given):
    what two runs must share to be the same run. The keys left out are never resolved (a
    Hydra-only path may not resolve outside a job)."""

    def wanted(key: str) -> bool:
        if key in RESULT_FREE or key in drop:
            return False
        return keep is None or any(key == k or key.startswith(k + ".") or k.startswith(key + ".")
                                   for k in keep)

    def walk(node: DictConfig, prefix: str) -> dict:
        out = {}
        for key in node.keys():
            path = f"{prefix}{key}"
            if not wanted(path):
                continue
            child = node._get_node(key)
            if isinstance(child, DictConfig) and not child._is_interpolation():
                out[key] = walk(child, path + ".")
            elif OmegaConf.is_missing(node, key):   # e.g. a schedule entry of a stage not run
                out[key] = "???"
            else:
                value = node[key]
                out[key] = OmegaConf.to_container(value, resolve=True) \
                    if isinstance(value, (DictConfig, ListConfig)) else value
        return out

    try:
        return walk(cfg, "")
    except Exception as err:  # an interpolation that points nowhere
        raise CogmapError(f"the config does not resolve: {err}".splitlines()[0]) from None


# An option added after a run was saved, left off (null, empty, false) or at the default of the
# class it configures, keeps the run what it was: a saved run still resumes.
OFF_VALUES = (None, [], {}, False)


def _is_off(value) -> bool:
    return any(value is v or (value == v and type(value) is type(v)) for v in OFF_VALUES)


def _default_of(target: object, key: str):
    """The default of argument `key` of the class or function named by `target` ("<unset>" if
    none), as a schema holds it (a tuple as a list); a class's own or, where its constructor
    passes **kwargs on, its base's (cogmap/schema.py)."""
    import inspect
    found = find_target(str(target))
    if isinstance(found, type):
        params = {name: p for name, p, _ in arguments(found)[0]}
    elif callable(found):
        params = dict(inspect.signature(found).parameters)
    else:
        return "<unset>"
    param = params.get(key)
    return "<unset>" if param is None or param.default is param.empty else \
        config_value(param.default)


def first_difference(old, new, prefix: str = "", target: object = None
                     ) -> tuple[str, object, object] | None:
    """(dotted key, old value, new value) of the first place where two plain configs differ; a
    key that only the new config has is no difference when it is off, at its schema's default
    (cogmap/schedule.py) or, inside a node with a _target_, at that target's default."""
    if old == "<unset>" and (_is_off(new) or schema_default(prefix[:-1]) == new or (
            target is not None and _default_of(target, prefix[:-1].rsplit(".", 1)[-1]) == new)):
        return None
    if isinstance(old, dict) and isinstance(new, dict):
        for key in [*old, *(k for k in new if k not in old)]:
            found = first_difference(old.get(key, "<unset>"), new.get(key, "<unset>"),
                                     f"{prefix}{key}.", new.get("_target_"))
            if found:
                return found
        return None
    return None if old == new else (prefix[:-1], old, new)


def check_same_run(saved: Path, cfg: DictConfig, what: str,
                   keep: tuple[str, ...] | None = None, drop: tuple[str, ...] = ()) -> None:
    """Refuse to go on in a directory whose saved config differs from `cfg` in what changes
    results (result_config)."""
    if not saved.is_file():
        return
    now = result_config(cfg, keep, drop)
    try:
        old = result_config(OmegaConf.load(saved), keep, drop)
    except Exception:
        raise CogmapError(f"{saved} is unreadable; delete {saved.parent} to start the {what} "
                          f"afresh") from None
    found = first_difference(old, now)
    if found:
        key, was, is_now = found
        raise CogmapError(f"{saved.parent} holds a {what} of another config: {key} is {was!r} "
                          f"there and {is_now!r} now; run it with its own config to resume it, "
                          f"or give this one a new directory")
