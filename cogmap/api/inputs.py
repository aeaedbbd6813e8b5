"""What the Python API takes: places and walks as numpy arrays in room units, checked so that a
wrong shape is one line, and the frames a modality senses at them (its config's sense)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch

from cogmap.data.generate import sense_at
from cogmap.errors import CogmapError
from cogmap.runs.trusted import build

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


def places(name: str, positions, room) -> np.ndarray:
    """positions (N, 2) (or one (2,)) inside the room's walls -> (N, 2) float32."""
    p = numbers(name, positions)
    p = p[None] if p.shape == (2,) else p
    if p.ndim != 2 or p.shape[1] != 2 or not len(p):
        raise CogmapError(f"{name}: positions (N, 2) in room units, got shape {p.shape}")
    inside(name, p, room)
    return p


def walks(positions, motions, room) -> tuple[np.ndarray, np.ndarray]:
    """positions (N, T + 1, 2) inside the walls and motions (N, T, 2) (None: the walk's own
    displacements) -> both float32."""
    p = numbers("positions", positions)
    if p.ndim != 3 or p.shape[2] != 2 or p.shape[1] < 2:
        raise CogmapError(f"positions: walks (N, T + 1, 2) in room units, T >= 1, got shape {p.shape}")
    m = np.diff(p, axis=1) if motions is None else numbers("motions", motions)
    if m.shape != (p.shape[0], p.shape[1] - 1, 2):
        raise CogmapError(f"motions: (N, T, 2) for positions {p.shape}, got shape {m.shape}")
    inside("positions", p, room)
    if not np.isfinite(m).all():
        raise CogmapError("motions: every motion must be a finite number (no nan or inf)")
    return p, m


def numbers(name: str, values) -> np.ndarray:
    """values as a float32 array, refused in one line where they are not numbers in a
    rectangular array (strings, ragged lists)."""
    try:
        return np.asarray(values, dtype=np.float32)
    except (TypeError, ValueError):
        raise CogmapError(f"{name}: numbers in room units, in an array of one shape "
                          f"(got {type(values).__name__} {str(values)[:60]})") from None


def inside(name: str, positions: np.ndarray, room) -> None:
    """Refuse positions (..., 2) that are not finite or lie outside the room's walls."""
    if not np.isfinite(positions).all():
        raise CogmapError(f"{name}: every position must be a finite number (no nan or inf)")
    if np.abs(positions).max() > room.half_size:
        raise CogmapError(f"{name}: every position must lie inside the room's walls "
                          f"(|x|, |y| <= {room.half_size:g}); the largest is "
                          f"{np.abs(positions).max():.3g}")


def modality(run: LoadedRun, name: str) -> str:
    """`name`, refused unless it is one of the run's modalities."""
    if name not in run.modalities:
        raise CogmapError(f"modality {name!r} is not one of this run's: "
                          f"{', '.join(run.modalities)}")
    return name


def sensed(run: LoadedRun, name: str, positions: np.ndarray) -> torch.Tensor:
    """What modality `name` senses at positions (..., 2): frames (..., *shape), float32."""
    sense = build(run.config.modalities[modality(run, name)].sense, f"{run.path}: {name}'s sense")
    frames = sense_at(sense, run.room, positions.reshape(-1, 2))
    return torch.as_tensor(frames.reshape(*positions.shape[:-1], *frames.shape[1:]))
