"""The simulated room (Section 3.2, Figure 2(b), (c)): geometry, landmarks and every sensor setting.

Every number is a field, so a config can override it; the defaults are the paper's room,
with our own choices where the paper gives no number (marked "ours"). The room is a
20 x 20 square centred at the origin, walls at +-half_size.

The sensor methods are conveniences for analysis and figures: take positions (N, 2), return
float32 arrays in [0, 1]. What a modality senses is its sense function (cogmap/sim/senses.py,
named by its config), so a new modality needs nothing here.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from cogmap.sim import colors, senses

Point = tuple[float, float]
Color = tuple[float, float, float]


@dataclass(frozen=True)
class Room:
    # --- geometry (Section 3.2: a 20 x 20 room surrounded by walls) ---
    half_size: float = 10.0

    # --- vision (Section 3.2: omnidirectional RGB camera, 16 x 64 images) ---
    image_height: int = 16
    image_width: int = 64
    camera_height: float = 1.0  # ours: a small robot, so walls rise mostly above its horizon
    wall_height: float = 4.0  # ours: walls stand 4 units tall, 3 above the camera
    vertical_fov_deg: float = 80.0  # ours: elevation span of the 16 rows (5 deg per row)
    # ours: elevation of the image's middle; the camera sits low, so walls rise higher above the
    # horizon (atan(3/d)) than they reach below it (atan(1/d)): rows span +45 deg .. -35 deg.
    view_center_deg: float = 5.0
    supersample: int = 4  # ours: rays averaged per column (anti-aliasing across azimuth)
    corner_width: float = 3.0  # ours: length of wall from each corner painted in its landmark color
    wall_shading: float = 0.4  # ours: fraction of wall brightness lost at the room's diagonal (depth cue)
    # Corner landmarks, in the order of `corners` (Figure 4(a): red, blue, green, yellow).
    corners: tuple[Point, ...] = ((-10.0, 10.0), (10.0, 10.0), (-10.0, -10.0), (10.0, -10.0))
    corner_colors: tuple[Color, ...] = (colors.RED, colors.BLUE, colors.GREEN, colors.YELLOW)
    wall_color: Color = colors.WALL
    floor_color: Color = colors.FLOOR
    sky_color: Color = colors.SKY

    # --- hearing (Section 3.2, Figure 2(c), (e): one audio source per corner) ---
    # The Figure 2 caption lists (-10, 10) twice; the text puts one source on each corner.
    sound_sources: tuple[Point, ...] = ((10.0, 10.0), (10.0, -10.0), (-10.0, 10.0), (-10.0, -10.0))
    sound_decay: float = 10.0  # ours: intensity exp(-d / sound_decay), 0.06 across the diagonal

    # --- touch (Section 3.2, Figure 2(c), (f): 16 bumps, four near each corner) ---
    bumps: tuple[Point, ...] = (
        (9.0, 9.0), (7.0, 9.0), (9.0, 7.0), (7.0, 7.0),
        (-9.0, 9.0), (-7.0, 9.0), (-9.0, 7.0), (-7.0, 7.0),
        (-9.0, -9.0), (-7.0, -9.0), (-9.0, -7.0), (-7.0, -7.0),
        (9.0, -9.0), (7.0, -9.0), (9.0, -7.0), (7.0, -7.0),
    )  # fmt: skip
    bump_radius: float = 3.0  # ours (the paper: "small"); conf/room/paper.yaml says why

    # --- external map (Section 4.1, Figure 5(a): 64 x 64 RGB top view with a gray square) ---
    map_size: int = 64
    map_border_px: int = 3  # ours: wall thickness in the drawing
    map_corner_px: int = 12  # ours: length of each landmark-colored wall stretch, from the image corner
    map_square_size: float = 2.0  # ours: side of the gray square in room units (about 6 pixels)
    map_floor_color: Color = colors.MAP_FLOOR
    map_wall_color: Color = colors.MAP_WALL
    map_square_color: Color = colors.MAP_SQUARE

    # --- walk (Section 3.3: straight to random destinations, one unit per step) ---
    walk_margin: float = 1.0  # ours: starts and destinations keep this far from the walls
    step_length: float = 1.0
    wall_clearance: float = 1e-3  # ours: how close `move` (and any sensed position) gets to a wall

    # --- correspondence pairs (Section 4.2.1, Figure 6) ---
    correspondence_positions: tuple[Point, ...] = ((5.0, 5.0), (5.0, -5.0), (-5.0, 5.0), (-5.0, -5.0))

    def __post_init__(self):
        # Configs hand over lists; store tuples so the room stays hashable and immutable.
        for f in fields(self):
            if isinstance(f.default, tuple):
                object.__setattr__(self, f.name, _to_tuple(getattr(self, f.name)))
        if len(self.corners) != 4 or len(self.corner_colors) != 4:
            raise ValueError("the room has exactly four corners, each with one landmark color")
        if not self.step_length < self.half_size - self.walk_margin:
            # Otherwise a walk could wait forever for a destination more than one step away.
            raise ValueError("the area inside walk_margin must be wider than two steps")

    # --- sensors ---
    def vision(self, pos, azimuth_offset: float = 0.0) -> np.ndarray:
        """Omnidirectional camera images (N, 3, image_height, image_width)."""
        return senses.vision(self, self.inside(pos), azimuth_offset)

    def hearing(self, pos) -> np.ndarray:
        """Sound intensity of each source (N, len(sound_sources))."""
        return senses.hearing(self, self.inside(pos))

    def touch(self, pos) -> np.ndarray:
        """Bump intensity of each bump (N, len(bumps))."""
        return senses.touch(self, self.inside(pos))

    def external_map(self, pos) -> np.ndarray:
        """Top view with the gray square at each position (N, 3, map_size, map_size)."""
        return senses.external_map(self, self.inside(pos))

    # --- positions and motion ---
    def sample_positions(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n positions uniform in the room, at least walk_margin from every wall: (n, 2)."""
        reach = self.half_size - self.walk_margin
        return rng.uniform(-reach, reach, size=(n, 2))

    def sample_bump_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n positions, each uniform over the disc of a random bump (Section 3.3: touch
        sequences start on a bump so the robot knows where it is): (n, 2)."""
        bumps = np.asarray(self.bumps, dtype=np.float64)
        which = rng.integers(len(bumps), size=n)
        # sqrt makes the radius uniform over the disc's area; u < 1 keeps it strictly inside.
        radius = self.bump_radius * np.sqrt(rng.uniform(0.0, 1.0, size=n))
        angle = rng.uniform(0.0, 2 * np.pi, size=n)
        offset = radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        return self.inside(bumps[which] + offset).astype(np.float64)

    def move(self, pos, motion) -> np.ndarray:
        """Physically execute a displacement: the walls stop the robot. Returns (N, 2) float32."""
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 2)
        target = pos + np.asarray(motion, dtype=np.float64).reshape(-1, 2)
        reach = self.half_size - self.wall_clearance
        return np.clip(target, -reach, reach).astype(np.float32)

    def inside(self, pos) -> np.ndarray:
        """Positions as an (N, 2) float64 array, pulled inside the walls so sensors stay defined."""
        reach = self.half_size - self.wall_clearance
        return np.clip(np.asarray(pos, dtype=np.float64).reshape(-1, 2), -reach, reach)


def _to_tuple(value):
    """Nested lists (or config list nodes) -> nested tuples of floats."""
    if hasattr(value, "__len__") and not isinstance(value, str):
        return tuple(_to_tuple(v) for v in value)
    return float(value)
