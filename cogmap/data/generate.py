"""Generating the datasets of the paper from the simulator: sensorimotor sequences of a random-
destination walk (Sections 3.3, 4.3) and navigation pairs (Section 5.2)."""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from cogmap.sim import Room
from cogmap.sim.walk_models import RandomDestinationWalk, Walk

# Bump this when the generated data would change for the same config, so old caches are not reused.
GENERATOR_VERSION = 1
# The same for how the robot moves round an obstacle's corners: only a room with obstacles keys it,
# so the data of every other room keep their keys.
OBSTACLE_MOTION_VERSION = 2
# Sequences rendered at once: bounds the float32 frames held before they are quantised.
CHUNK = 50
SPLITS = {"train": 0, "val": 1, "test": 2}


# A modality's sense (cogmap/sim/senses.py): (room, positions (N, 2) float64) -> (N, *shape).
Sense = Callable[[Room, np.ndarray], np.ndarray]


def sense_at(sense: Sense, room: Room, positions) -> np.ndarray:
    """What `sense` gives at any positions: handed over as senses take them, (N, 2) float64
    inside the walls."""
    return sense(room, room.inside(positions))


def sense_name(sense: Sense) -> str:
    """The sense function's qualified name (through a partial), for cache keys: a changed sense
    is a new data set."""
    func = getattr(sense, "func", sense)
    return f"{func.__module__}.{func.__qualname__}"


def is_image(frames: np.ndarray) -> bool:
    """Frames (N, *shape) of images (C, H, W), as against vectors (N, K)."""
    return frames.ndim == 4


def to_storage(frames: np.ndarray, image: bool) -> np.ndarray:
    """Images are stored as uint8 (a quarter of float32; the paper-scale map data set would be
    5 GB as float32), low-dimensional senses as float32. Datasets convert back per item.
    Scales `frames` in place (they are fresh renders): cheaper than np.round on a copy."""
    if image:
        np.multiply(frames, 255.0, out=frames)
        np.add(frames, 0.5, out=frames)  # round to nearest when the cast truncates
        return frames.astype(np.uint8)
    return frames.astype(np.float32)


def from_storage(frames: np.ndarray) -> np.ndarray:
    if frames.dtype == np.uint8:
        return frames.astype(np.float32) / 255.0
    return frames


def rng_for(seed: int, modality: str, split: str) -> np.random.Generator:
    """Independent streams per (seed, modality, split), the same in any process."""
    code = [int(b) for b in modality.encode()]
    return np.random.default_rng([seed, SPLITS[split], *code])


# Fields whose value here changes no walk of a room that leaves them so.
OFF = {"walk_into_walls": 0.0, "wall_push_steps": 0}


def room_spec(room: Room) -> dict:
    """What of the room determines its data. Fields left empty (no inner walls, no obstacles)
    or off are left out: a room's key names what it holds, so a room without walls keys its
    data as the square room always has."""
    fields = {k: v for k, v in dataclasses.asdict(room).items()
              if v != () and not (k in OFF and v == OFF[k])}
    versions = {"obstacle_motion": OBSTACLE_MOTION_VERSION} if room.obstacles else {}
    return {"version": GENERATOR_VERSION, **versions, "room": fields}


def walk_spec(walk: Walk | None) -> dict:
    """What of the walk model determines the data: nothing for the paper's walk, so that its
    data keys as it always has."""
    if walk is None or isinstance(walk, RandomDestinationWalk):
        return {}
    return {"walk": walk.spec()}


def sequences(room: Room, sense: Sense, n: int, steps: int, rng: np.random.Generator,
              start: str = "uniform", walk: Walk | None = None) -> dict[str, np.ndarray]:
    """n walks of `steps` steps (the walk model `walk`; None: the paper's) and what `sense`
    senses along them.

    Returns obs (n, steps+1, *shape), positions (n, steps+1, 2), motions (n, steps, 2)."""
    walk = walks(room, n, steps, rng, start, walk)
    positions = walk["positions"]
    obs = None
    for lo in range(0, n, CHUNK):
        chunk = positions[lo:lo + CHUNK]
        frames = sense_at(sense, room, chunk.reshape(-1, 2))
        image = is_image(frames)
        frames = frames.reshape(len(chunk), steps + 1, *frames.shape[1:])
        if obs is None:  # the shape and kind of frames are what the sense gives
            obs = np.empty((n, *frames.shape[1:]), np.uint8 if image else np.float32)
        obs[lo:lo + CHUNK] = to_storage(frames, image)
    return {"obs": obs, **walk}


def walks(room: Room, n: int, steps: int, rng: np.random.Generator,
          start: str = "uniform", walk: Walk | None = None) -> dict[str, np.ndarray]:
    """The walks alone: positions (n, steps+1, 2), motions (n, steps, 2), float32. Frames that
    are cheap to draw (the external map) are rendered from these per item instead of stored."""
    positions, motions = (walk or RandomDestinationWalk())(room, rng, n, steps, start)
    return {"positions": positions.astype(np.float32), "motions": motions.astype(np.float32)}


def navigation_pairs(room: Room, n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Start vision and goal map, their positions drawn independently (Section 5.2)."""
    start = room.sample_positions(rng, n)
    goal = room.sample_positions(rng, n)
    return {"start_vision": to_storage(room.vision(start), True),
            "goal_map": to_storage(room.external_map(goal), True),
            "start": start.astype(np.float32), "goal": goal.astype(np.float32)}
