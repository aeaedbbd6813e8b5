"""What each modality senses: one function per modality, (room, positions (N, 2) float64, inside
the walls) -> frames (N, *shape) float32 in [0, 1]. A modality's config names its function
(conf/modalities/<m>.yaml: `sense`); the frames' shape is the modality's shape, and 3-D frames
are images (stored as uint8).

Vision and the external map draw the room (Section 3.2, 4.1; cogmap/sim/vision.py,
external_map.py).

Hearing: one channel per audio source (each has its own frequency, so the robot tells
them apart). Sound pressure decays exponentially with distance, so every channel
carries information everywhere in the room.

Touch: one channel per floor bump. A bump is small: it is felt only within
`bump_radius` of its centre, with a smooth dome profile that is 1 on the centre and
exactly 0 from the radius on.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cogmap.sim.external_map import render_external_map
from cogmap.sim.vision import render_vision

if TYPE_CHECKING:
    from cogmap.sim.room import Room


def vision(room: Room, pos: np.ndarray, azimuth_offset: float = 0.0) -> np.ndarray:
    """Omnidirectional camera images (N, 3, image_height, image_width)."""
    return render_vision(room, pos, azimuth_offset)


def external_map(room: Room, pos: np.ndarray) -> np.ndarray:
    """Top view with the gray square at each position (N, 3, map_size, map_size)."""
    return render_external_map(room, pos)


def hearing(room: Room, pos: np.ndarray) -> np.ndarray:
    """Sound intensity of each source at positions (N, 2) -> (N, n_sources) float32 in (0, 1]."""
    dist = _distances(pos, room.sound_sources)
    return np.exp(-dist / room.sound_decay).astype(np.float32)


def touch(room: Room, pos: np.ndarray) -> np.ndarray:
    """Bump height felt at positions (N, 2) -> (N, n_bumps) float32 in [0, 1]."""
    r = _distances(pos, room.bumps) / room.bump_radius
    # (1 - r^2)^2: smooth dome whose value and slope both vanish at the rim.
    return np.square(np.clip(1.0 - np.square(r), 0.0, None)).astype(np.float32)


def _distances(pos: np.ndarray, points) -> np.ndarray:
    """Euclidean distances (N, K) from each position to each of K points."""
    diff = pos[:, None, :] - np.asarray(points, dtype=np.float64)[None, :, :]
    return np.sqrt(np.sum(np.square(diff), axis=-1))
