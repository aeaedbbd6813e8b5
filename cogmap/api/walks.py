"""Internal states along walks: walks the user gives (positions and motions), or random-
destination walks the run's room draws, sensed by one modality and masked at a given rate.

A sensing modality runs the stages' own definition of h_t (cogmap.stages.prediction); the map
runs the map stage's forward pass, so the LSTM moves with Gen^m's motions, read from the map
frames, as it did in training (the walk's own motions are never shown to it)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch
from omegaconf import OmegaConf

from cogmap.api import inputs
from cogmap.config.walks import shipped_walk
from cogmap.data import generate
from cogmap.data.generate import CHUNK
from cogmap.errors import CogmapError
from cogmap.models import sample_keep_mask
from cogmap.runs.trusted import build
from cogmap.stages.held_out import Gathered
from cogmap.stages.prediction import predict_batch

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


def draw_walks(run: LoadedRun, n: int, steps: int | None = None, seed: int = 0,
               start="uniform", walk=None) -> tuple[np.ndarray, np.ndarray]:
    """n walks of `steps` steps (default: the run's data.steps), from `start`: "uniform",
    "bump" (on a floor bump, as touch walks start) or positions (n, 2). walk: how the robot
    moves, the run's own (data.walk: the paper's random-destination walk unless it trained on
    another) if None, a shipped walk's name (conf/walk/: "variable_speed", "smooth_turning",
    "wall_following", "random_destination") or a walk model (cogmap.sim.walk_models).
    Returns positions (n, steps + 1, 2) and motions (n, steps, 2), float32."""
    for name, value in (("n", n), ("steps", steps), ("seed", seed)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                                  or value < (0 if name == "seed" else 1)):
            raise CogmapError(f"{name}={value!r}: must be a whole number "
                              f"{'>= 0' if name == 'seed' else '>= 1'}")
    steps = int(steps or run.config.data.steps)
    drawn = generate.walks(run.room, n, steps, np.random.default_rng(seed), start,
                           walk_model(run, walk))
    return drawn["positions"], drawn["motions"]


def walk_model(run: LoadedRun, walk=None):
    """The walk model draw_walks takes `walk` for."""
    if walk is None:
        node = OmegaConf.select(run.config, "data.walk")
        return None if node is None else build(node, f"{run.path}: data.walk")
    if isinstance(walk, str):
        return shipped_walk(walk)
    if not callable(walk):
        raise CogmapError(f"walk={walk!r}: a shipped walk's name or a walk model "
                          f"(cogmap.sim.walk_models)")
    return walk


def learnt_in(run: LoadedRun, modality: str) -> str | None:
    """The stage (summary key) that learnt `modality`, None where this run holds none."""
    for stage in run.stages:
        cfg = run.saved.stage_config(stage)
        if modality == cfg.modality or modality in OmegaConf.select(
                cfg, "stage.module.modalities", default=[]):
            return stage
    return None


def mask_rate(run: LoadedRun, modality: str) -> float:
    """The rate at which the modality's inputs were hidden while it was learnt."""
    stage = learnt_in(run, modality)
    if stage is None:
        raise CogmapError(f"no stage of this run learnt {modality}: pass mask= (a rate in [0, 1] "
                          f"or which steps see their input, (N, T) bool)")
    return float(run.saved.stage_config(stage).stage.module.prob_mask)


@torch.no_grad()
def walk_states(run: LoadedRun, modality: str, positions=None, motions=None, mask=None,
                seed: int = 0, n: int = 100, steps: int | None = None,
                predictions: bool = False) -> dict[str, np.ndarray]:
    """The internal states of `modality` along walks: positions (N, T + 1, 2) and motions
    (N, T, 2) (None: the walk's own displacements); positions None draws n walks of `steps`
    steps from `seed`, starting where the modality's training walks start.

    mask: None, the rate the modality was trained with; a rate in [0, 1] (each step's input
    hidden with that probability, step 0 always seen, drawn from `seed`); or keep (N, T) bool,
    True where a step's input reaches the LSTM.

    Returns h (N, T, H), the state after x_t and m_t that predicts x_{t+1}; positions (N, T, 2),
    the place each h_t stands for (p_{t+1}); keep (N, T); motions (N, T, 2), what moved the LSTM
    (for the map, Gen^m's); walk (N, T + 1, 2); actual and predicted (T, *shape), the next
    inputs along the first walk, or with predictions=True along every walk, (N, T, *shape)
    (not by default: 100 walks of 100 map frames are 490 MB of floats)."""
    inputs.modality(run, modality)
    if positions is None:
        start = OmegaConf.select(run.config, f"modalities.{modality}.datamodule.start",
                                 default="uniform")
        positions, motions = draw_walks(run, n, steps, seed, start)
    positions, motions = inputs.walks(positions, motions, run.room)
    keep = keep_mask(run, modality, mask, motions.shape[:2], seed)
    gathered = Gathered()
    for lo in range(0, len(positions), CHUNK):
        part = slice(lo, lo + CHUNK)
        batch = {"obs": inputs.sensed(run, modality, positions[part]),
                 "positions": torch.as_tensor(positions[part]),
                 "motions": torch.as_tensor(motions[part]), "keep": keep[part]}
        if run.config.modalities[modality].learnt_by == "map":   # as MapStage.test_step gathers
            out = run.module("map")(batch, None, corr=correspondence_frames(run))
            gathered.add(h=out["h"], keep=out["keep"], positions=batch["positions"][:, 1:],
                         motions=out["motions"])
            gathered.show(batch["obs"][0, 1:], out["pred"][0])
        else:
            out, _ = predict_batch(run.net, modality, batch, 0.0, None)
            gathered.add(h=out["h"], keep=out["keep"], positions=batch["positions"][:, 1:],
                         motions=batch["motions"])
            gathered.show(batch["obs"][0, 1:], out["pred"][0])
        if predictions:
            gathered.add(actual=batch["obs"][:, 1:], predicted=out["pred"])
    states = {k: gathered.cat(k) for k in ("h", "positions", "keep", "motions")}
    actual, predicted = (gathered.cat("actual"), gathered.cat("predicted")) if predictions \
        else gathered.example
    return {**states, "walk": positions, "actual": actual, "predicted": predicted}


def keep_mask(run: LoadedRun, modality: str, mask, shape: tuple[int, int],
              seed: int) -> torch.Tensor:
    """Which steps see their input, (N, T) bool, from `mask` as walk_states takes it."""
    if mask is None or np.ndim(mask) == 0:
        rate = mask_rate(run, modality) if mask is None else float(mask)
        if not 0.0 <= rate <= 1.0:
            raise CogmapError(f"mask={mask}: a rate must be in [0, 1]")
        return sample_keep_mask(*shape, rate, generator=torch.Generator().manual_seed(seed))
    keep = torch.as_tensor(np.asarray(mask, dtype=bool))
    if tuple(keep.shape) != tuple(shape):
        raise CogmapError(f"mask: keep (N, T) = {tuple(shape)} bool, got shape {tuple(keep.shape)}")
    return keep


def correspondence_frames(run: LoadedRun) -> tuple[torch.Tensor, torch.Tensor]:
    """Vision (K, 3, 16, 64) and map (K, 3, 64, 64) frames at the K places L_corr was told: the
    map stage's forward pass reads them beside every walk (they change its losses, never its
    states in eval mode)."""
    where = run.saved.correspondence_places()
    return inputs.sensed(run, "vision", where), inputs.sensed(run, "map", where)
