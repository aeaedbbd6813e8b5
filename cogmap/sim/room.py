"""The simulated room (Section 3.2, Figure 2(b), (c)): geometry, landmarks and every sensor setting.

Every number is a field, so a config can override it (conf/room/<name>.yaml, `room=<name>`);
the defaults are the paper's room, with our own choices where the paper gives no number
(marked "ours"), and nothing restates them. The room is a square centred at the origin, walls
at +-half_size (20 x 20 in the paper). A room may also hold inner walls and solid obstacles (the
paper's has none): vision, the external map, the walk and the robot's motion follow them
(cogmap/sim/walls.py, motion.py). Sound passes walls and the bumps lie on the floor: hearing and
touch are the paper's, read where the room puts its sources and bumps.

Positions are in room units. The landmarks stand at the room's corners; the audio sources,
the bumps and the correspondence positions, when a room leaves them unset, are the paper's
layout in proportion to its half_size (the paper's room gets the paper's numbers exactly), so a
larger room with the same layout is one field. Lengths (bump radius, sound decay, steps,
margins) stay in room units: a bump is as small and a step as long in any room.

The sensor methods are conveniences for analysis and figures: take positions (N, 2), return
float32 arrays in [0, 1]. What a modality senses is its sense function (cogmap/sim/senses.py,
named by its config), so a new modality needs nothing here.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import math

import numpy as np

from cogmap.errors import CogmapError
from cogmap.sim import colors, senses
from cogmap.sim.motion import move as _move
from cogmap.sim.walls import (blocked, distance_to_walls, inside_rectangles, lengthened,
                              outer_walls, rectangle_sides)

Point = tuple[float, float]
Color = tuple[float, float, float]

# The paper's layout, in the units of its room (half_size 10); scaled to a room's half_size where
# the room leaves the field unset.
PAPER_HALF_SIZE = 10.0
# Hearing (Section 3.2, Figure 2(c), (e)): one audio source per corner. The Figure 2 caption
# lists (-10, 10) twice; the text puts one source on each corner.
PAPER_SOUND_SOURCES = ((10.0, 10.0), (10.0, -10.0), (-10.0, 10.0), (-10.0, -10.0))
# Touch (Section 3.2, Figure 2(c), (f)): 16 bumps, four near each corner.
PAPER_BUMPS = (
    (9.0, 9.0), (7.0, 9.0), (9.0, 7.0), (7.0, 7.0),
    (-9.0, 9.0), (-7.0, 9.0), (-9.0, 7.0), (-7.0, 7.0),
    (-9.0, -9.0), (-7.0, -9.0), (-9.0, -7.0), (-7.0, -7.0),
    (9.0, -9.0), (7.0, -9.0), (9.0, -7.0), (7.0, -7.0),
)  # fmt: skip
# Correspondence pairs (Section 4.2.1, Figure 6): halfway from the centre to each corner.
PAPER_CORRESPONDENCE_POSITIONS = ((5.0, 5.0), (5.0, -5.0), (-5.0, 5.0), (-5.0, -5.0))
PAPER_LAYOUT = {"sound_sources": PAPER_SOUND_SOURCES, "bumps": PAPER_BUMPS,
                "correspondence_positions": PAPER_CORRESPONDENCE_POSITIONS}
# The fields a room that leaves them unset gets from its half_size (default_layout).
LAYOUT_FIELDS = ("corners", *PAPER_LAYOUT)


def default_layout(name: str, half_size: float) -> tuple[Point, ...]:
    """Where a room of this half_size puts its corners, audio sources, bumps or correspondence
    positions when it leaves the field unset: the corners of its walls, and the paper's layout in
    proportion to its size (exactly the paper's numbers at half_size 10, the scale being 1.0)."""
    h = float(half_size)
    if name == "corners":
        return ((-h, h), (h, h), (-h, -h), (h, -h))
    scale = h / PAPER_HALF_SIZE
    return tuple((x * scale, y * scale) for x, y in PAPER_LAYOUT[name])


# The most inner walls and obstacles a room may hold: vision casts every ray against every wall
# and the shortest path round them (cogmap/sim/shortest_path.py) is cubic in their ends, so a
# room far above this would take hours to sense and measure.
MAX_WALLS = 100


@dataclass(frozen=True)
class Room:
    # --- geometry (Section 3.2: a 20 x 20 room surrounded by walls) ---
    half_size: float = 10.0
    # Inner walls, each a segment [[x0, y0], [x1, y1]] as tall as the outer walls, and solid
    # obstacles, each a rectangle [x_min, y_min, x_max, y_max]. Each may have a landmark color
    # (one per wall, one per obstacle), seen and drawn on the map all along it; else wall_color.
    inner_walls: tuple[tuple[Point, Point], ...] = ()
    inner_wall_colors: tuple[Color, ...] = ()
    obstacles: tuple[tuple[float, float, float, float], ...] = ()
    obstacle_colors: tuple[Color, ...] = ()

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
    # Unset: (-h, h), (h, h), (-h, -h), (h, -h); set, a reordering of those (which color where).
    corners: tuple[Point, ...] | None = None
    corner_colors: tuple[Color, ...] = (colors.RED, colors.BLUE, colors.GREEN, colors.YELLOW)
    wall_color: Color = colors.WALL
    floor_color: Color = colors.FLOOR
    sky_color: Color = colors.SKY

    # --- hearing (Section 3.2, Figure 2(c), (e)); unset: the paper's, to scale ---
    sound_sources: tuple[Point, ...] | None = None
    sound_decay: float = 10.0  # ours: intensity exp(-d / sound_decay), 0.06 across the paper's diagonal

    # --- touch (Section 3.2, Figure 2(c), (f)); unset: the paper's, to scale ---
    bumps: tuple[Point, ...] | None = None
    # ours (the paper: "small"): at the paper's lr 0.001 touch stalls at radius 1.0, creeps at
    # 2.0 and learns at 3.0 (docs/findings.md, "Touch").
    bump_radius: float = 3.0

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
    # ours (the paper's room has no inner walls): the share of destinations drawn without regard
    # to the inner walls. The robot heads straight for one, a wall stops it (`move`), and its
    # motion input is the step it commanded (the paper's motor command), so that the LSTM meets
    # motions a wall absorbed. 0: every destination in sight, every motion the displacement.
    walk_into_walls: float = 0.0
    # ours: how many steps in a row a walk sent into the walls presses against one (a wall took
    # part of its commanded step) before it gets a new destination; 0: until the wall holds it
    # to less than half a step. A short push still shows the LSTM a motion a wall absorbed, with
    # fewer such steps in a row for its place code to lose its way on.
    wall_push_steps: int = 0

    # --- correspondence pairs (Section 4.2.1, Figure 6); unset: the paper's, to scale ---
    correspondence_positions: tuple[Point, ...] | None = None

    def __post_init__(self):
        # Configs hand over lists; store tuples so the room stays hashable and immutable.
        for f in fields(self):
            value = getattr(self, f.name)
            if hasattr(value, "__len__") and not isinstance(value, str):
                try:
                    object.__setattr__(self, f.name, _to_tuple(value))
                except (TypeError, ValueError):
                    raise CogmapError(f"room.{f.name}={list(value)}: must be numbers") from None
            # (NaN and infinity pass every inside-the-room comparison: refused by name first)
            numbers = np.ravel(np.asarray(getattr(self, f.name), dtype=object)).tolist() \
                if hasattr(value, "__len__") and not isinstance(value, str) else [value]
            if any(isinstance(v, float) and not math.isfinite(v) for v in numbers):
                raise CogmapError(f"room.{f.name}={_show(getattr(self, f.name))}: must be finite "
                                  f"numbers (no nan or inf)")
        if isinstance(self.half_size, bool) or not isinstance(self.half_size, (int, float)) \
                or not self.half_size > 0:
            raise CogmapError(f"room.half_size={self.half_size!r}: must be a number > 0")
        h = float(self.half_size)
        object.__setattr__(self, "half_size", h)
        for name in LAYOUT_FIELDS:
            if getattr(self, name) is None:
                object.__setattr__(self, name, default_layout(name, h))
        self._check()

    def _check(self) -> None:
        """Refuse a room the sensors would draw wrongly, in one line naming the field."""
        h = self.half_size
        for name in ("corners", "sound_sources", "bumps", "correspondence_positions"):
            points = getattr(self, name)
            if not isinstance(points, tuple) or not points \
                    or any(not isinstance(p, tuple) or len(p) != 2 for p in points):
                raise CogmapError(f"room.{name}={_show(points)}: must be a list of [x, y] points")
            outside = [p for p in points if max(abs(p[0]), abs(p[1])) > h]
            if outside:
                raise CogmapError(f"room.{name}: {_show(outside[0])} is outside the room "
                                  f"(|x|, |y| <= half_size = {h:g})")
        if not isinstance(self.corner_colors, tuple) or len(self.corner_colors) != 4 \
                or any(not isinstance(c, tuple) or len(c) != 3 for c in self.corner_colors):
            raise CogmapError(f"room.corner_colors={_show(self.corner_colors)}: must be four "
                              f"[r, g, b] colors, one per corner")
        # Vision and the external map paint each corner's walls by the signs of its x and y.
        if len(self.corners) != 4 or any(abs(x) != h or abs(y) != h for x, y in self.corners) \
                or len(set(self.corners)) != 4:
            raise CogmapError(f"room.corners={_show(self.corners)}: must be the room's four "
                              f"corners (+-{h:g}, +-{h:g}), each once; leave it unset for "
                              f"(-h, h), (h, h), (-h, -h), (h, -h)")
        # The external map draws the floor in map_size pixels less its border: in a larger
        # room the robot's square would cover less than a pixel and the map show nothing, so
        # the map stage and every figure after it would be meaningless.
        largest = self.map_square_size * (self.map_size - 2 * self.map_border_px) / 2
        if h > largest:
            raise CogmapError(f"room.half_size={h:g}: at most {largest:g}, or the external map's "
                              f"square (room.map_square_size={self.map_square_size:g}) covers "
                              f"less than one of its pixels (room.map_size={self.map_size})")
        if isinstance(self.walk_into_walls, bool) or not isinstance(self.walk_into_walls, (int, float)) \
                or not 0.0 <= self.walk_into_walls <= 1.0:
            raise CogmapError(f"room.walk_into_walls={self.walk_into_walls!r}: must be a share "
                              f"between 0 and 1")
        if isinstance(self.wall_push_steps, bool) or not isinstance(self.wall_push_steps, int) \
                or self.wall_push_steps < 0:
            raise CogmapError(f"room.wall_push_steps={self.wall_push_steps!r}: must be a whole "
                              f"number of steps >= 0 (0: until the wall holds the robot)")
        if not self.step_length < h - self.walk_margin:
            # Otherwise a walk could wait forever for a destination more than one step away.
            raise CogmapError(f"room.walk_margin={self.walk_margin:g}: the area inside it must be "
                              f"wider than two steps (half_size - walk_margin > step_length)")
        self._check_walls()

    def _check_walls(self) -> None:
        """Refuse inner walls and obstacles that do not fit the room, or cover its points."""
        h = self.half_size
        count = len(self.inner_walls) + len(self.obstacles)
        if count > MAX_WALLS:
            raise CogmapError(f"room: {count} inner walls and obstacles; at most {MAX_WALLS} "
                              f"(every ray of vision meets each, and the shortest path's graph "
                              f"grows with the cube of their ends)")
        numbers = lambda item, n: isinstance(item, tuple) and len(item) == n and all(
            isinstance(v, float) for v in item)
        segment = lambda w: isinstance(w, tuple) and len(w) == 2 and all(numbers(p, 2) for p in w)
        rectangle = lambda r: numbers(r, 4)
        for name, fits, what in (("inner_walls", segment, "[[x0, y0], [x1, y1]] segments"),
                                 ("obstacles", rectangle, "[x_min, y_min, x_max, y_max] rectangles")):
            items = getattr(self, name)
            if not isinstance(items, tuple) or not all(fits(item) for item in items):
                raise CogmapError(f"room.{name}={_show(items)}: must be a list of {what}")
            for item in items:
                if max(abs(v) for v in np.ravel(item)) > h:
                    raise CogmapError(f"room.{name}: {_show(item)} reaches outside the room "
                                      f"(|x|, |y| <= half_size = {h:g})")
        for wall in self.inner_walls:
            if wall[0] == wall[1]:
                raise CogmapError(f"room.inner_walls: {_show(wall)} has no length")
        for x0, y0, x1, y1 in self.obstacles:
            if not (x0 < x1 and y0 < y1):
                raise CogmapError(f"room.obstacles: {_show((x0, y0, x1, y1))} must have "
                                  f"x_min < x_max and y_min < y_max")
        for name, owners in (("inner_wall_colors", "inner_walls"), ("obstacle_colors", "obstacles")):
            given, n = getattr(self, name), len(getattr(self, owners))
            if given and (len(given) != n or any(not isinstance(c, tuple) or len(c) != 3 for c in given)):
                raise CogmapError(f"room.{name}={_show(given)}: must be one [r, g, b] color per "
                                  f"entry of room.{owners} ({n}), or none")
        for name in ("sound_sources", "bumps", "correspondence_positions"):
            for obstacle in self.obstacles:
                inside = [p for p in getattr(self, name) if inside_rectangles([p], [obstacle])[0]]
                if inside:
                    raise CogmapError(f"room.{name}: {_show(inside[0])} is inside the obstacle "
                                      f"{_show(obstacle)}")
        on_wall = ~self.clear(self.correspondence_positions, self.wall_clearance)
        if on_wall.any():
            raise CogmapError(f"room.correspondence_positions: "
                              f"{_show(self.correspondence_positions[int(on_wall.argmax())])} is on "
                              f"an inner wall")
        axis = np.linspace(-1.0, 1.0, 101) * (h - self.walk_margin)
        if not self.clear(np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2), self.walk_margin).any():
            raise CogmapError(f"room: its inner walls and obstacles leave no floor "
                              f"room.walk_margin={self.walk_margin:g} away from them")

    # --- walls ---
    @property
    def walls(self) -> np.ndarray:
        """Every wall as a segment, (N, 2, 2) in room units: the four outer walls (counterclockwise
        from the east one), the inner walls, then the four sides of each obstacle."""
        return np.concatenate([outer_walls(self.half_size), self.inner_segments])

    @property
    def inner_segments(self) -> np.ndarray:
        """The walls inside the room: the inner walls, then the four sides of each obstacle (K, 2, 2)."""
        inner = np.asarray(self.inner_walls, np.float64).reshape(-1, 2, 2)
        return np.concatenate([inner, *(rectangle_sides(r) for r in self.obstacles)])

    def inner_colors(self, default: Color) -> np.ndarray:
        """The landmark color of each of inner_segments, `default` where the room gives none: (K, 3)."""
        per_wall = self.inner_wall_colors or (default,) * len(self.inner_walls)
        per_obstacle = self.obstacle_colors or (default,) * len(self.obstacles)
        sides = [c for c in per_obstacle for _ in range(4)]
        return np.asarray([*per_wall, *sides], np.float32).reshape(-1, 3)

    def clear(self, pos, margin: float) -> np.ndarray:
        """Whether each position (N, 2) lies outside every obstacle and at least `margin` from
        every inner wall: (N,) bool."""
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 2)
        segments = self.inner_segments
        if not len(segments):
            return np.ones(len(pos), dtype=bool)
        return (distance_to_walls(pos, segments) >= margin) & ~inside_rectangles(pos, self.obstacles)

    def in_sight(self, start, end) -> np.ndarray:
        """Whether the straight line from each start (N, 2) to its end passes no inner wall, nor
        within about wall_clearance of one's end: (N,) bool."""
        return ~blocked(start, end, lengthened(self.inner_segments, self.wall_clearance))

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
        """n positions uniform over the floor, at least walk_margin from every wall and outside
        every obstacle: (n, 2). Those drawn too near an inner wall are drawn again."""
        reach = self.half_size - self.walk_margin
        draw = lambda k: rng.uniform(-reach, reach, size=(k, 2))
        return self._redraw_uncleared(draw(n), self.walk_margin, draw)

    def sample_bump_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n positions, each uniform over the disc of a random bump (Section 3.3: touch
        sequences start on a bump so the robot knows where it is), none on a wall or in an
        obstacle: (n, 2)."""
        draw = lambda k: self._bump_starts(rng, k)
        return self._redraw_uncleared(draw(n), self.wall_clearance, draw)

    def _redraw_uncleared(self, pos: np.ndarray, margin: float, draw) -> np.ndarray:
        """pos with every position that is not clear of the walls by `margin` replaced by draw(k)."""
        redraw = ~self.clear(pos, margin)
        while redraw.any():
            pos[redraw] = draw(int(redraw.sum()))
            redraw[redraw] = ~self.clear(pos[redraw], margin)
        return pos

    def _bump_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        bumps = np.asarray(self.bumps, dtype=np.float64)
        which = rng.integers(len(bumps), size=n)
        # sqrt makes the radius uniform over the disc's area; u < 1 keeps it strictly inside.
        radius = self.bump_radius * np.sqrt(rng.uniform(0.0, 1.0, size=n))
        angle = rng.uniform(0.0, 2 * np.pi, size=n)
        offset = radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        return self.inside(bumps[which] + offset).astype(np.float64)

    def move(self, pos, motion) -> np.ndarray:
        """Physically execute a displacement: the walls stop the robot (cogmap/sim/motion.py).
        Returns (N, 2) float32."""
        return _move(self, pos, motion)

    def inside(self, pos) -> np.ndarray:
        """Positions as an (N, 2) float64 array, pulled inside the walls so sensors stay defined."""
        reach = self.half_size - self.wall_clearance
        return np.clip(np.asarray(pos, dtype=np.float64).reshape(-1, 2), -reach, reach)


def _show(value) -> str:
    """Points as a config writes them: (1.0, 2.0) -> [1, 2]."""
    if isinstance(value, tuple):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else repr(value)


def _to_tuple(value):
    """Nested lists (or config list nodes) -> nested tuples of floats."""
    if hasattr(value, "__len__") and not isinstance(value, str):
        return tuple(_to_tuple(v) for v in value)
    return float(value)
