"""cogmap-train: run one stage (`cogmap-train stage=extend modality=touch init_from=...`).

A stage directory ends up holding checkpoints/ (last and best, to resume), model.pt (the
network for the next stage's init_from), metrics.json (written last: the stage is finished),
states.npz (the held-out internal states the analyses use) and tb/ (TensorBoard)."""
from __future__ import annotations

import functools
import json
import logging
import pickle
import signal
import sys
from pathlib import Path

import hydra
import lightning as L
import numpy as np
import torch
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from lightning.pytorch.utilities.exceptions import SIGTERMException
from omegaconf import DictConfig, OmegaConf

from cogmap.checkpoints import load_into, save_model
from cogmap.config import (CONF_DIR, check_group_choices, check_output_dir, check_same_run,
                           stage_result_free, stage_result_keys, validate)
from cogmap.errors import CogmapError
from cogmap.io import is_disk_full, save_npz, write_json, write_text
from cogmap.override_keys import check_override_keys
from cogmap.quiet import silence_library_noise
from cogmap.resume import resume_command
from cogmap.run_lock import holding

log = logging.getLogger("cogmap")
CONFIG_PATH = str(CONF_DIR)


def datamodule(cfg: DictConfig, node: DictConfig, room, steps: int, **given):
    # partial first: the Room object itself cannot be merged into a config
    make = instantiate(node, _partial_=True)
    return make(room=room, data_dir=cfg.paths.data_dir, steps=steps, seed=cfg.data.seed,
                batch_size=cfg.data.batch_size, num_workers=cfg.data.num_workers, **given)


def stage_datamodule(cfg: DictConfig, room):
    """The stage's data: its own where it has some (stage.datamodule: the navigation pairs, the
    joint stage's walks), else its modality's (modalities.<m>.datamodule, given the modality's
    name and sense); with the held-out vision walks of stage.reference, where the stage has one,
    for its final evaluation."""
    steps = cfg.schedule[cfg.stage.schedule_key].steps
    given = {}
    if "reference" in cfg.stage:
        given["reference"] = datamodule(cfg, cfg.stage.reference, room, cfg.data.steps)
    if "datamodule" in cfg.stage:
        return datamodule(cfg, cfg.stage.datamodule, room, steps, **given)
    if cfg.stage.get("anchored_walks"):   # the map stage's walks that start at a pair place
        given["anchored"] = cfg.stage.anchored_walks
    spec = cfg.modalities[cfg.modality]
    return datamodule(cfg, spec.datamodule, room, steps, modality=cfg.modality,
                      sense=instantiate(spec.sense), **given)


def run_stage(cfg: DictConfig, validated: bool = False) -> dict:
    """Train one stage into cfg.paths.stage_dir, evaluate it, return its metrics. A finished
    stage (metrics.json present) is not trained again; an interrupted one resumes from its
    last checkpoint. One job at a time in a stage directory. validated: cfg has passed
    config.validate already (cogmap-pipeline checks every stage before the first)."""
    if not validated:
        validate(cfg)
    with holding(Path(cfg.paths.stage_dir)):
        return _run_stage(cfg)


def _run_stage(cfg: DictConfig) -> dict:
    name = cfg.stage.name
    stage_dir = Path(cfg.paths.stage_dir)
    done = stage_dir / "metrics.json"
    check_same_run(stage_dir / "config.yaml", cfg, f"stage {name}", stage_result_keys(cfg),
                   stage_result_free(cfg))
    if done.exists():
        if (stage_dir / "model.pt").is_file() and not (stage_dir / "states.npz").is_file():
            return evaluate_again(cfg)   # e.g. a run restored from a snapshot
        log.info("stage %s already finished in %s", name, stage_dir)
        return json.loads(done.read_text())
    set_up_process(cfg)

    last = stage_dir / "checkpoints" / "last.ckpt"
    resume = cfg.ckpt_path or (str(last) if last.exists() else None)
    if resume:
        check_resumable(resume)
        log.info("resuming stage %s from %s", name, resume)

    room = instantiate(cfg.room)
    data = stage_datamodule(cfg, room)
    net = instantiate(cfg.model.net)
    if cfg.init_from:
        for part in load_into(net, cfg.init_from, cfg.stage.requires,
                              tuple(cfg.stage.get("fresh") or ())):
            log.info("%s: the checkpoint's weights do not fit this model's %s; it starts "
                     "from its own initialisation", cfg.init_from, part)
    elif cfg.stage.requires:
        raise CogmapError(f"stage={name} starts from the weights of stage "
                          f"'{cfg.stage.requires}': run it first and set init_from=<its "
                          f"model.pt>, or run cogmap-pipeline")
    module = instantiate(cfg.stage.module, net=net, seed=cfg.seed)
    logger = instantiate(cfg.logger)
    callbacks = [instantiate(c) for c in cfg.callbacks.values() if c is not None]
    trainer = instantiate(cfg.trainer, logger=logger, callbacks=callbacks,
                          default_root_dir=str(stage_dir))
    write_text(stage_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    try:
        trainer.fit(module, datamodule=data, ckpt_path=resume, weights_only=True)
    except FloatingPointError as err:
        raise FloatingPointError(f"stage {name} diverged: {err}; {kept_checkpoint(last)}") from None
    except SystemExit:
        # Lightning turns a Ctrl-C during fit into its own message and sys.exit(1), ignoring
        # any further Ctrl-C: given back as the interrupt it was, so that cogmap says how to
        # resume (report_errors), and Ctrl-C works again.
        if not trainer.interrupted:
            raise
        signal.signal(signal.SIGINT, signal.default_int_handler)
        raise KeyboardInterrupt from None
    if trainer.interrupted:
        raise CogmapError(f"stage {name} was interrupted; run the same command on the same "
                          f"run directory ({stage_dir}) to resume it")

    if not trainer.is_global_zero:  # under DDP, one process saves and evaluates
        return {}
    if torch.distributed.is_initialized():
        # the evaluation is this process's alone: Lightning would wait on the others there
        torch.distributed.destroy_process_group()
    save_model(net, stage_dir / "model.pt", name, OmegaConf.to_container(cfg.model.net, resolve=True))
    metrics, arrays = evaluate(module, data, trainer)
    save_npz(stage_dir / "states.npz", **arrays)
    logger.log_metrics({f"final/{k}": v for k, v in metrics.items()}, trainer.global_step)
    logger.log_hyperparams(flat_params(cfg), {f"final/{k}": v for k, v in metrics.items()})
    logger.finalize("success")
    write_json(done, metrics)
    log.info("stage %s: %s", name, ", ".join(f"{k}={v:.4g}" for k, v in metrics.items()))
    return metrics


def set_up_process(cfg: DictConfig) -> None:
    silence_library_noise()
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    # Real frames hold many exact zeros, and the gradients through them become subnormal
    # floats, which x86 CPUs process up to ~20x slower: measured 6.6 s vs 0.4 s per pretrain
    # batch. Flushing them to zero changes nothing visible in the losses.
    torch.set_flush_denormal(True)
    # (cogmap/__init__.py also asks torch for huge pages: 2.2x on the map stage.)
    L.seed_everything(cfg.seed, workers=True, verbose=False)


def evaluate(module: L.LightningModule, data, trainer: L.Trainer) -> tuple[dict, dict]:
    """The stage's final figures and held-out arrays, from Lightning's test loop: eval mode
    throughout, batch norm on its running statistics."""
    evaluation_trainer(trainer).test(module, datamodule=data, verbose=False)
    return module.figures, module.arrays


def evaluate_again(cfg: DictConfig) -> dict:
    """A finished stage whose states.npz is missing (a snapshot carries none: they are the
    largest files, and a deterministic evaluation gives them back): its model.pt evaluated
    again, states.npz written, and the figures checked against its metrics.json."""
    stage_dir = Path(cfg.paths.stage_dir)
    recorded = json.loads((stage_dir / "metrics.json").read_text())
    log.info("stage %s: finished; evaluating its model.pt again for states.npz", cfg.stage.name)
    set_up_process(cfg)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net), seed=cfg.seed)
    load_into(module.net, stage_dir / "model.pt")   # after the stage's own re-initialisations
    trainer = instantiate(cfg.trainer, logger=False, callbacks=[], enable_checkpointing=False,
                          default_root_dir=str(stage_dir))
    metrics, arrays = evaluate(module, data, trainer)
    off = {k: (recorded[k], v) for k, v in metrics.items()
           if isinstance(v, float) and k in recorded and not np.isclose(v, recorded[k], rtol=1e-4,
                                                                        atol=1e-6, equal_nan=True)}
    if off:
        key, (was, now) = next(iter(off.items()))
        log.warning("stage %s evaluated again: %d figures differ from metrics.json (%s: %.6g "
                    "recorded, %.6g now); metrics.json is kept", cfg.stage.name, len(off), key,
                    was, now)
    save_npz(stage_dir / "states.npz", **arrays)
    return recorded


def evaluation_trainer(trainer: L.Trainer) -> L.Trainer:
    """The trainer of a stage's final evaluation (its test loop): one process on the device that
    trained, every held-out batch, in full precision whatever the training's, without the
    training's logger and checkpoints (train.py logs the figures). Not in inference mode: a
    diagnostic of the map stage takes gradients (the loop still runs without them)."""
    device = trainer.strategy.root_device
    double = str(trainer.precision).startswith("64")
    return L.Trainer(accelerator=device.type, devices=[device.index or 0] if device.type == "cuda"
                     else 1, precision="64-true" if double else "32-true", logger=False,
                     enable_checkpointing=False, enable_progress_bar=False,
                     enable_model_summary=False, inference_mode=False)


def check_resumable(path: str) -> None:
    """A damaged checkpoint is reported, never half-used; one that holds anything but plain
    data (tensors, numbers, strings, containers) is refused unread, since unpickling it could
    run code of its author's choosing."""
    if not Path(path).is_file():
        raise CogmapError(f"ckpt_path={path} does not exist")
    try:
        torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise CogmapError(f"checkpoint {path} holds more than plain data (objects that would run "
                          f"code when loaded), so it is refused; cogmap writes no such file: "
                          f"delete it to restart this stage from scratch") from None
    except Exception as err:  # a truncated zip, ...
        raise CogmapError(f"checkpoint {path} is unreadable ({type(err).__name__}); delete it "
                          f"to restart this stage from scratch") from None


def kept_checkpoint(last: Path) -> str:
    """What a diverged stage leaves to resume from, said as it is."""
    if not last.is_file():
        return "no checkpoint had been saved yet"
    try:
        ckpt = torch.load(last, map_location="cpu", weights_only=True)
        finite = all(torch.isfinite(t).all() for t in ckpt["state_dict"].values()
                     if t.is_floating_point())
    except Exception:
        return f"the checkpoint {last} is unreadable"
    if not finite:
        return f"the checkpoint {last} holds non-finite values too: delete it"
    return (f"the last checkpoint ({last}, after epoch {ckpt['epoch'] + 1}) is finite and kept; "
            f"lower the learning rate before resuming from it")


def flat_params(cfg: DictConfig) -> dict:
    """The config as TensorBoard hyper-parameters (scalars and strings only)."""
    out = {}

    def walk(prefix, node):
        if isinstance(node, dict):
            for k, v in node.items():
                walk(f"{prefix}{k}.", v)
        else:
            out[prefix[:-1]] = node if isinstance(node, (int, float, str, bool)) else str(node)

    walk("", OmegaConf.to_container(cfg, resolve=True))
    return {k: v for k, v in out.items() if "_target_" not in k}


def report_errors(fn):
    """A user's mistake ends in one line, not a traceback."""
    @functools.wraps(fn)
    def wrapped(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (CogmapError, FloatingPointError) as err:
            print(f"cogmap: error: {err}", file=sys.stderr)
            sys.exit(2)
        except InstantiationException as err:
            # Hydra wraps what a stage's constructor raises; a CogmapError inside is the user's
            if not isinstance(err.__cause__, CogmapError):
                raise
            print(f"cogmap: error: {err.__cause__}", file=sys.stderr)
            sys.exit(2)
        except OSError as err:
            if not is_disk_full(err):
                raise
            # (cogmap's own writers say which file and how much: cogmap.io)
            print(f"cogmap: error: no space left on the device writing {err.filename or 'a file'}"
                  f"; free some space and run the same command again: it goes on from where it "
                  f"stopped", file=sys.stderr)
            sys.exit(2)
        except KeyboardInterrupt:
            print(f"cogmap: interrupted; to resume, run {resume_command(fn.__module__)}",
                  file=sys.stderr)
            sys.exit(130)
        except SIGTERMException:
            print(f"cogmap: interrupted by SIGTERM; to resume, run "
                  f"{resume_command(fn.__module__)}", file=sys.stderr)
            sys.exit(143)
    return wrapped


def checked_group_choices(hydra_main):
    """Console entry point: unknown config-group options, unknown keys and an output directory
    that cannot be made are refused in one line first."""
    @functools.wraps(hydra_main)
    def entry():
        try:
            check_group_choices(sys.argv[1:], CONFIG_PATH)
            check_override_keys(sys.argv[1:], CONFIG_PATH)
            check_output_dir(sys.argv[1:])
            return hydra_main()
        except CogmapError as err:
            print(f"cogmap: error: {err}", file=sys.stderr)
            sys.exit(2)
        except KeyboardInterrupt:  # before the job started: nothing to resume
            print("cogmap: interrupted before the job started", file=sys.stderr)
            sys.exit(130)
    return entry


@checked_group_choices
@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="config")
@report_errors
def main(cfg: DictConfig) -> dict:
    return run_stage(cfg)


if __name__ == "__main__":
    main()
