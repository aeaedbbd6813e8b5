"""A stage's final evaluation: its test loop over every held-out walk, then the figures
(metrics.json) and held-out arrays (states.npz) the stage returns from it (Stage.results)."""
from __future__ import annotations

import json
import logging
from pathlib import Path

import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from cogmap.runs.checkpoints import load_into
from cogmap.runs.identity import untrained_own_parts
from cogmap.runs.io import save_npz
from cogmap.stages.data import stage_datamodule
from cogmap.stages.network import build_network
from cogmap.stages.process import set_up_process

log = logging.getLogger("cogmap")


def evaluate(module: L.LightningModule, data, trainer: L.Trainer) -> tuple[dict, dict]:
    """The stage's final figures and held-out arrays, from Lightning's test loop: eval mode
    throughout, batch norm on its running statistics."""
    evaluation_trainer(trainer).test(module, datamodule=data, verbose=False)
    # Lightning hands the module back in train mode: the results read the network as the test
    # loop did, in eval mode (batch norm on its running statistics) and without gradients.
    module.eval()
    with torch.no_grad():
        return module.results()


def evaluate_again(cfg: DictConfig) -> dict:
    """A finished stage whose states.npz is missing (a snapshot carries none: they are the
    largest files, and a deterministic evaluation gives them back): its model.pt evaluated
    again, states.npz written, and the figures checked against its metrics.json."""
    stage_dir = Path(cfg.paths.stage_dir)
    recorded = json.loads((stage_dir / "metrics.json").read_text())
    log.info("stage %s: finished; evaluating its model.pt again for states.npz", cfg.stage.name)
    set_up_process(cfg)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    module = instantiate(cfg.stage.module, net=build_network(cfg.model.net, cfg.seed), seed=cfg.seed)
    # After the stage's own re-initialisations. A part the stage does not train may have been
    # built otherwise by the run that wrote model.pt (a shared stage): it keeps this model's.
    load_into(module.net, stage_dir / "model.pt", fresh=untrained_own_parts(cfg))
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
