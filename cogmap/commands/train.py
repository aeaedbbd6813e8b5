"""cogmap-train: run one stage (`cogmap-train stage=extend modality=touch init_from=...`).

The recipe: build the stage's data, network (from init_from's weights), LightningModule,
logger and trainer from the config; fit; evaluate on the test split; save and return the
metrics. A stage directory ends up holding checkpoints/ (last and best, to resume), model.pt
(the network for the next stage's init_from), metrics.json (written last: the stage is
finished), states.npz (the held-out internal states the analyses use) and tb/ (TensorBoard).
The command line around it (one-line errors, resuming after an interrupt) is cogmap/commands/cli.py."""
from __future__ import annotations

import json
import logging
import signal
from pathlib import Path

import hydra
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from cogmap.commands.cli import CONFIG_PATH, checked_group_choices, report_errors
from cogmap.commands.validate import validate
from cogmap.errors import CogmapError
from cogmap.runs.checkpoints import check_resumable, kept_checkpoint, load_into, save_model
from cogmap.runs.identity import check_same_run, stage_result_free, stage_result_keys
from cogmap.runs.io import save_npz, write_json, write_text
from cogmap.runs.lock import holding
from cogmap.stages.data import stage_datamodule
from cogmap.stages.evaluation import evaluate, evaluate_again
from cogmap.stages.network import build_network
from cogmap.stages.process import set_up_process

log = logging.getLogger("cogmap")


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
    net = build_network(cfg.model.net, cfg.seed)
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
    metrics, arrays = evaluate(module, data, trainer)   # the stage's results, returned
    save_npz(stage_dir / "states.npz", **arrays)
    # (TensorBoard takes numbers: a table of figures, such as errors by distance, stays in
    # metrics.json)
    scalars = {k: v for k, v in metrics.items()
               if isinstance(v, (int, float)) and not isinstance(v, bool)}
    # (the hyper-parameters with the final figures, which it writes as scalars too: once)
    logger.log_hyperparams(flat_params(cfg), {f"final/{k}": v for k, v in scalars.items()})
    logger.finalize("success")
    write_json(done, metrics)
    log.info("stage %s: %s", name, ", ".join(f"{k}={v:.4g}" for k, v in scalars.items()))
    return metrics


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


@checked_group_choices
@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="config")
@report_errors
def main(cfg: DictConfig) -> dict:
    return run_stage(cfg)


if __name__ == "__main__":
    main()
