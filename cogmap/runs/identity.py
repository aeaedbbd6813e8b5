"""What makes two runs the same run: the resolved config less what changes no result
(`result_config`), compared key by key (`first_difference`), so that a run directory is resumed,
or a finished stage shared, only by the config that made it."""
from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from cogmap.config.schedule import entry_key, schema_default
from cogmap.config.schema import arguments, config_value, find_target
from cogmap.errors import CogmapError
from cogmap.runs.saved_layout import in_todays_layout


# What one stage's result depends on, besides its schedule entry and its starting weights.
STAGE_RESULT_KEYS = ("seed", "room", "model", "modality", "modalities", "stage", "data",
                     "trainer")


def stage_result_keys(cfg: DictConfig) -> tuple[str, ...]:
    return (*STAGE_RESULT_KEYS, f"schedule.{cfg.stage.schedule_key}")


def unread_schedule(cfg: DictConfig) -> tuple[str, ...]:
    """The schedule entries no step of the run's pipeline reads (an experiment's entry for a
    modality the run leaves out, the `extend` entry where every extend modality has its own):
    they change none of its results."""
    read = {entry_key(cfg.schedule, key) for key, _, _ in cfg.pipeline}
    return tuple(f"schedule.{key}" for key in cfg.schedule if key not in read)


# Parts of the network that only the stage training them uses, or that start from it: what they
# are cannot change another stage's result (a pretrained LSTM is the same whichever Gen^m the map
# stage will use; the outcome of a motion is not called before the walls stage teaches it, and a
# later stage's is what that stage's weights hold, refused where they do not fit).
OWN_STAGE_PARTS = ("motion_generator", "navigator", "outcome")


def untrained_own_parts(cfg: DictConfig) -> tuple[str, ...]:
    """The OWN_STAGE_PARTS this stage does not train: its model.pt may hold them as another
    run built them (a stage shared by runs that differ only there)."""
    trained = set(OmegaConf.select(cfg, "stage.module.trainable") or ())
    return tuple(part for part in OWN_STAGE_PARTS if part not in trained)


# The method's fields that only the navigate stage reads: what they are cannot change another
# stage's result (a map stage is the same whichever start navigation will read from it).
NAVIGATION_ONLY = ("start_feed_steps", "start_settle_steps")


def navigation_only(cfg: DictConfig) -> tuple[str, ...]:
    """The stage's method fields in NAVIGATION_ONLY, unless the stage is the navigate stage."""
    if cfg.stage.name == "navigate":
        return ()
    return tuple(f"stage.module.method.{field}" for field in NAVIGATION_ONLY)


def stage_result_free(cfg: DictConfig) -> tuple[str, ...]:
    return (*(f"model.net.{part}" for part in untrained_own_parts(cfg)), *navigation_only(cfg))


# What a run's results do not depend on: where it writes, how it logs and shows progress, how
# many threads and which devices compute it, how checkpoints are written, where its starting
# weights lie, whether the map stage also measures how its motions were learnt (more figures,
# the same results), whether the pipeline ends with the report, and whether the method learns
# walls (which says only whether the pipeline has a walls stage: its `pipeline` says that).
RESULT_FREE = ("paths", "hydra", "logger", "callbacks", "threads", "share_stages_dir", "report",
               "method.learn_walls", "stage.module.method.learn_walls",
               "init_from", "ckpt_path", "trainer.accelerator", "trainer.devices",
               "trainer.strategy", "trainer.num_nodes", "trainer.plugins",
               "diagnostic.map_diagnostics", "stage.module.diagnostic.map_diagnostics")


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
                if isinstance(value, DictConfig):   # a node interpolated whole (${method})
                    out[key] = walk(value, path + ".")
                else:
                    out[key] = OmegaConf.to_container(value, resolve=True) \
                        if isinstance(value, ListConfig) else value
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
    passes **kwargs on, its base's (cogmap/config/schema.py)."""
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
    (cogmap/config/schedule.py), inside a node with a _target_ at that target's default, or that
    _target_ itself."""
    if old == "<unset>" and prefix.endswith("._target_."):
        return None   # a node now typed by the class it configures: its values say the run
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
        old = result_config(OmegaConf.create(in_todays_layout(OmegaConf.to_container(
            OmegaConf.load(saved)))), keep, drop)
    except Exception:
        raise CogmapError(f"{saved} is unreadable; delete {saved.parent} to start the {what} "
                          f"afresh") from None
    found = first_difference(old, now)
    if found:
        key, was, is_now = found
        raise CogmapError(f"{saved.parent} holds a {what} of another config: {key} is {was!r} "
                          f"there and {is_now!r} now; run it with its own config to resume it, "
                          f"or give this one a new directory")
