"""A stage's data, built from its config: the LightningDataModule of its modality (or its own)
over the run's room."""
from __future__ import annotations

import dataclasses

from hydra.utils import instantiate
from omegaconf import DictConfig


def datamodule(cfg: DictConfig, node: DictConfig, room, steps: int, **given):
    # partial first: the Room object itself cannot be merged into a config
    make = instantiate(node, _partial_=True)
    walk = instantiate(cfg.data.walk) if cfg.data.get("walk") is not None else None
    return make(room=room, data_dir=cfg.paths.data_dir, steps=steps, seed=cfg.data.seed,
                batch_size=cfg.data.batch_size, num_workers=cfg.data.num_workers, walk=walk,
                **given)


def modality_datamodule(cfg: DictConfig, modality: str, room, steps: int, **given):
    """A modality's data (modalities.<m>.datamodule), given the modality's name and sense."""
    spec = cfg.modalities[modality]
    return datamodule(cfg, spec.datamodule, room, steps, modality=modality,
                      sense=instantiate(spec.sense), **given)


def stage_datamodule(cfg: DictConfig, room):
    """The stage's data: its own where it has some (stage.datamodule: the navigation pairs; the
    joint stage's walks, one data module of each of its modalities, stage.parts), else its
    modality's; with the held-out vision walks of stage.reference, where the stage has one, for
    its final evaluation; walks sent into the walls as stage.walk_into_walls says, where the
    stage sets it."""
    steps = cfg.schedule[cfg.stage.schedule_key].steps
    if cfg.stage.get("walk_into_walls") is not None:   # the walls stage's walks press into walls
        room = dataclasses.replace(room, walk_into_walls=float(cfg.stage.walk_into_walls))
    given = {}
    if "reference" in cfg.stage:
        given["reference"] = datamodule(cfg, cfg.stage.reference, room, cfg.data.steps)
    if "parts" in cfg.stage:
        parts = {m: modality_datamodule(cfg, m, room, steps) for m in cfg.stage.parts}
        return instantiate(cfg.stage.datamodule, _partial_=True)(parts=parts, **given)
    if "datamodule" in cfg.stage:
        return datamodule(cfg, cfg.stage.datamodule, room, steps, **given)
    return modality_datamodule(cfg, cfg.modality, room, steps, **given)
