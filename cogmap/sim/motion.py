"""How the robot moves (Section 3.3, 5.2): it executes a displacement, and the walls stop it.

A wall takes the part of a motion that points into it and leaves the part along it: the robot
slides along the wall, as the outer walls always made it (clipping each axis to the square is
exactly that). It stops wall_clearance short of a wall, never on it, so the next step starts on
the same side: a motion never crosses a wall, and every position it gives can be sensed.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cogmap.sim.walls import away_from, blocked, first_wall, lengthened

if TYPE_CHECKING:
    from cogmap.sim.room import Room

# Walls one motion may slide along before what is left of it is dropped (two meet in a corner).
SLIDES = 3


def move(room: Room, pos, motion) -> np.ndarray:
    """Positions (N, 2) after executing motions (N, 2), the walls stopping the robot: float32."""
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 2)
    target = pos + np.asarray(motion, dtype=np.float64).reshape(-1, 2)
    reach = room.half_size - room.wall_clearance
    if not len(room.inner_segments):
        return np.clip(target, -reach, reach).astype(np.float32)
    # Lengthened (see lengthened) by less than the clearance a stop keeps: a robot sliding along
    # one face of an obstacle, wall_clearance off it, then passes the corner of the next face
    # and slides round it. Lengthened by the clearance itself, the next face's end is exactly
    # on the sliding line, and the robot is caught in the corner for good.
    segments = lengthened(room.inner_segments, room.wall_clearance / 2)
    for _ in range(SLIDES):
        target = np.clip(target, -reach, reach)
        fraction, index = first_wall(pos, target, segments)
        hit = index >= 0
        pos, target = np.where(hit[:, None], pos, target), target.copy()
        for k in np.unique(index[hit]):
            rows = np.flatnonzero(index == k)
            start, end = pos[rows], target[rows]
            normal = away_from(segments[k], start)
            stop = start + fraction[rows, None] * (end - start) + room.wall_clearance * normal
            rest = end - stop
            along = rest - np.sum(rest * normal, axis=1, keepdims=True) * normal
            # Backing off along the normal could only pass another wall in a corner sharper than
            # a right angle: there the robot stays where it was.
            stuck = blocked(start, stop, segments)
            stop[stuck], along[stuck] = start[stuck], 0.0
            pos[rows], target[rows] = stop, stop + along
        if not hit.any():
            break
    return pos.astype(np.float32)
