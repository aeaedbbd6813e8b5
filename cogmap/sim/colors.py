"""The room's palette and the Figure 4(a) location color map.

Colors are RGB triples in [0, 1]; images built from them stay in [0, 1], so they can
be stored as uint8 (round(255 * value)) at a cost of at most 1/510 per value.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from cogmap.sim.room import Room

# Landmark colors of the four corners (Figure 4(a): red, blue, green, yellow).
RED = (1.0, 0.0, 0.0)
BLUE = (0.0, 0.0, 1.0)
GREEN = (0.0, 0.8, 0.0)
YELLOW = (1.0, 0.9, 0.0)

# Surfaces of the robot's view; chosen apart from each other and from the landmarks.
WALL = (0.85, 0.85, 0.85)  # light gray
FLOOR = (0.45, 0.33, 0.22)  # wooden brown
SKY = (0.55, 0.75, 0.95)  # pale blue ("ceiling" in Section 3.2's words: whatever is above the walls)

# External map (Figure 5(a)): a plan drawing, so flatter colors than the camera view.
MAP_FLOOR = (1.0, 1.0, 1.0)
MAP_WALL = (0.0, 0.0, 0.0)
MAP_SQUARE = (0.5, 0.5, 0.5)  # the "gray square" marking the virtual-walk location (Section 4.1)


def location_colors(room: Room, pos) -> np.ndarray:
    """Color of each location: bilinear blend of the corner colors (Figure 4(a)).

    Used to color internal states by where the robot was. Returns (N, 3) float32.
    """
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 2)
    corners = np.asarray(room.corners, dtype=np.float64)
    colors = np.asarray(room.corner_colors, dtype=np.float64)
    # Fractions along x and y from the west/south wall; locations outside are clipped to the room.
    u = np.clip((pos[:, 0] + room.half_size) / (2 * room.half_size), 0.0, 1.0)
    v = np.clip((pos[:, 1] + room.half_size) / (2 * room.half_size), 0.0, 1.0)
    # Each corner's weight is the product of the 1-D "closeness" to its x side and y side,
    # so the weights sum to 1 and a corner gets weight 1 exactly at itself.
    wx = np.where(corners[None, :, 0] > 0, u[:, None], 1.0 - u[:, None])
    wy = np.where(corners[None, :, 1] > 0, v[:, None], 1.0 - v[:, None])
    return ((wx * wy) @ colors).astype(np.float32)
