"""The run's modalities, as its config lists them (`modalities`, each from
conf/modalities/<m>.yaml): what the rest of the config reads of them, through OmegaConf
resolvers, and the pipeline's steps that follow from them.

    ${cogmap_each:encoder}             {modality: its encoder}, every modality (model.net)
    ${cogmap_each:sense,pretrain,extend}  the same over those learnt by pretrain or extend
    ${cogmap_modalities:extend}        the names of those learnt by extend (a stage's modalities)
    ${cogmap_pipeline:sequential}      the pipeline's steps (`pipeline`; a walls stage where the
                                       method learns walls and the room has some)
"""
from __future__ import annotations

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, ListConfig, OmegaConf

from cogmap.errors import CogmapError

LEARNT_BY = ("pretrain", "extend", "map")   # the pipeline stages that learn a modality


def learnt_by(modalities: DictConfig, *stages: str) -> list[str]:
    """The modalities learnt by any of `stages` (all of them if none given), in list order."""
    return [m for m, spec in modalities.items() if not stages or spec.get("learnt_by") in stages]


def each_modality(field: str, *stages: str, _root_: DictConfig) -> DictConfig:
    """${cogmap_each:encoder} -> {modality: its encoder}, over the modalities learnt by `stages`
    (all if none given); values resolved, so a consumer needs no other key of the config."""
    def value(spec):
        node = OmegaConf.select(spec, field)
        return OmegaConf.to_container(node, resolve=True) \
            if isinstance(node, (DictConfig, ListConfig)) else node
    return OmegaConf.create({m: value(_root_.modalities[m])
                             for m in learnt_by(_root_.modalities, *stages)})


def pipeline_steps(modalities: DictConfig, pretraining: str,
                   walls: bool = False) -> list[list[str]]:
    """[summary key, stage, modality] of each pipeline step, in order: the pretrain modality,
    each extend modality (in list order), the map, with `walls` the walls stage (the pretrain
    modality's), navigation; joint pretraining learns the pretrain and extend modalities in one
    stage instead."""
    if pretraining == "joint":
        steps = [["pretrain", "pretrain_joint", "joint"]]
    else:
        steps = [["pretrain", "pretrain", m] for m in learnt_by(modalities, "pretrain")]
        steps += [[f"extend_{m}", "extend", m] for m in learnt_by(modalities, "extend")]
    steps += [["map", "map", m] for m in learnt_by(modalities, "map")]
    if walls:
        steps += [["walls", "walls", learnt_by(modalities, "pretrain")[0]]]
    return [*steps, ["navigate", "navigate", "navigation"]]


def learns_walls(root: DictConfig) -> bool:
    """Whether the run has a walls stage: a method that learns walls, in a room that has some
    besides its outer ones."""
    room = root.room
    return bool(OmegaConf.select(root, "method.learn_walls", default=False)) and bool(
        room.get("inner_walls") or room.get("obstacles"))


for _name, _resolver in {
        "cogmap_each": each_modality,
        "cogmap_modalities": lambda *stages, _root_: learnt_by(_root_.modalities, *stages),
        "cogmap_pipeline": lambda pretraining, *, _root_: pipeline_steps(
            _root_.modalities, pretraining, learns_walls(_root_))}.items():
    if not OmegaConf.has_resolver(_name):
        OmegaConf.register_new_resolver(_name, _resolver)


def check_shapes(cfg: DictConfig, modality: str) -> None:
    """The modality's sense gives (N, *shape) numbers in [0, 1], its encoder takes them to
    features of model.feature_size, and its decoder gives them back from a state: checked on a
    few frames, so that a mismatch is a line here, not a traceback in the first batch."""
    key = f"modalities.{modality}"
    spec = cfg.modalities[modality]
    room = instantiate(cfg.room)
    positions = room.sample_positions(np.random.default_rng(0), 3)
    try:
        frames = np.asarray(instantiate(spec.sense)(room, room.inside(positions)))
    except Exception as err:
        raise CogmapError(f"{key}.sense fails on positions (3, 2): {type(err).__name__}: "
                          f"{err}".splitlines()[0]) from None
    if frames.shape[:1] != (3,) or frames.ndim < 2 or not np.all((frames >= 0) & (frames <= 1)):
        raise CogmapError(f"{key}.sense must give (N, *shape) numbers in [0, 1] for positions "
                          f"(N, 2); it gives {frames.dtype} of shape {frames.shape} for N = 3")
    shape = tuple(frames.shape[1:])
    # On the meta device: shapes only, no weights drawn, nothing computed.
    with torch.device("meta"), torch.no_grad():
        encoder, decoder = instantiate(spec.encoder).eval(), instantiate(spec.decoder).eval()
        try:
            features = encoder(torch.empty(3, *shape))
        except Exception:
            raise CogmapError(f"{key}.encoder does not take what {key}.sense gives: frames of "
                              f"shape {shape}") from None
        if tuple(features.shape) != (3, cfg.model.feature_size):
            raise CogmapError(f"{key}.encoder gives features of shape {tuple(features.shape[1:])}"
                              f"; the shared LSTM takes model.feature_size={cfg.model.feature_size}")
        try:
            predicted = decoder(torch.empty(3, cfg.model.hidden_size))
        except Exception:
            raise CogmapError(f"{key}.decoder does not take states of model.hidden_size="
                              f"{cfg.model.hidden_size}") from None
        if tuple(predicted.shape[1:]) != shape:
            raise CogmapError(f"{key}.decoder gives frames of shape {tuple(predicted.shape[1:])}"
                              f"; {key}.sense gives {shape}")
