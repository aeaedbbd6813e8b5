"""How the robot moves: the walk models a run's data can be drawn from (`data.walk`,
conf/walk/<name>.yaml; `cogmap-world --walks` draws example paths of each).

- random_destination (the paper's, Section 3.3): straight to a random destination at one unit a
  step (cogmap/sim/walk.py);
- variable_speed: the same walk, each step's length drawn uniformly from [min_step, max_step];
- smooth_turning: a heading that drifts (its turn rate an Ornstein-Uhlenbeck process, as rodent
  motion models such as RatInABox draw it) at a speed that varies about a mean, turning away
  from a wall it would otherwise walk into;
- wall_following: along the room's outer walls at a distance that wanders within a band,
  reversing now and then (thigmotaxis);
- mixed: each walk one of the above, at random.

Each is called as walk(room, rng, n, steps, start) -> positions (n, steps + 1, 2) and motions
(n, steps, 2), float32, motions[:, t] = positions[:, t + 1] - positions[:, t] exactly, and
described by its parameters alone (`spec`, a part of the data cache's key)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cogmap.errors import CogmapError
from cogmap.sim.walk import _start_positions, random_destination_walk

if TYPE_CHECKING:
    from cogmap.sim.room import Room


@dataclass(frozen=True)
class Walk:
    """A walk model, described by its parameters."""

    def spec(self) -> dict:
        return {"walk": type(self).__name__, **dataclasses.asdict(self)}

    def refusal(self, room: Room) -> str | None:
        """Why this walk model cannot walk `room` (None: it can)."""
        return None

    def __call__(self, room: Room, rng: np.random.Generator, n: int, steps: int,
                 start="uniform") -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


@dataclass(frozen=True)
class RandomDestinationWalk(Walk):
    """The paper's walk: room.step_length a step, straight to random destinations."""

    def __call__(self, room, rng, n, steps, start="uniform"):
        return random_destination_walk(room, rng, n, steps, start=start)


@dataclass(frozen=True)
class VariableSpeedWalk(Walk):
    min_step: float = 0.25   # room units a step, the least
    max_step: float = 2.0    # and the most

    def __post_init__(self):
        if not 0 < self.min_step <= self.max_step:
            raise CogmapError(f"data.walk: min_step={self.min_step:g}, max_step="
                              f"{self.max_step:g}: must be 0 < min_step <= max_step")

    def __call__(self, room, rng, n, steps, start="uniform"):
        if not self.max_step < room.half_size - room.walk_margin:
            raise CogmapError(f"data.walk.max_step={self.max_step:g}: must be less than the "
                              f"room's half_size - walk_margin "
                              f"({room.half_size - room.walk_margin:g})")
        return random_destination_walk(
            room, rng, n, steps, start=start,
            draw_steps=lambda r, k: r.uniform(self.min_step, self.max_step, size=k))


@dataclass(frozen=True)
class SmoothTurningWalk(Walk):
    speed: float = 1.0        # mean step length (room units)
    speed_sd: float = 0.4     # its spread from step to step,
    min_speed: float = 0.2    # held within these
    max_speed: float = 2.0
    turn_sd: float = 0.5      # the turn rate's stationary spread (radians a step)
    turn_memory: float = 0.7  # how much of a step's turn rate the next keeps (0: none)

    def __call__(self, room, rng, n, steps, start="uniform"):
        pos = _start_positions(room, rng, n, start)
        heading = rng.uniform(-np.pi, np.pi, n)
        turn = rng.normal(0.0, self.turn_sd, n)
        kick = self.turn_sd * np.sqrt(1.0 - self.turn_memory ** 2)
        path = np.empty((n, steps + 1, 2))
        path[:, 0] = pos
        for t in range(steps):
            turn = self.turn_memory * turn + rng.normal(0.0, kick, n)
            heading = heading + turn
            length = np.clip(rng.normal(self.speed, self.speed_sd, n), self.min_speed,
                             self.max_speed)
            heading, length = _away_from_walls(room, pos, heading, length)
            pos = pos + length[:, None] * np.stack([np.cos(heading), np.sin(heading)], 1)
            path[:, t + 1] = pos
        return _positions_and_motions(path)


# Headings tried, in turn, when a step would end within walk_margin of a wall or pass one:
# ever wider turns either way, then straight back.
TURNS = np.deg2rad([30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180])


def _away_from_walls(room: Room, pos: np.ndarray, heading: np.ndarray,
                     length: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each heading, or the least turn of it that keeps the step on the floor (within the walk's
    margin of the outer walls, clear of the inner ones and in sight), and the step's length (0
    where no turn does)."""
    def fine(p, h, l):
        end = p + l[:, None] * np.stack([np.cos(h), np.sin(h)], 1)
        reach = room.half_size - room.walk_margin
        return (np.abs(end) <= reach).all(1) & room.clear(end, room.walk_margin) \
            & room.in_sight(p, end)
    heading = heading.copy()
    bad = ~fine(pos, heading, length)
    original = heading.copy()
    for turn in TURNS:
        if not bad.any():
            break
        heading[bad] = original[bad] + turn
        bad[bad] = ~fine(pos[bad], heading[bad], length[bad])
    # hemmed in on every side at this length: stands still this step
    return heading, np.where(bad, 0.0, length)


@dataclass(frozen=True)
class WallFollowingWalk(Walk):
    distance: float = 1.5   # from the outer walls, on average (room units)
    band: float = 0.5       # how far the distance wanders either way
    wander: float = 0.15    # its change a step (sd)
    step: float = 1.0       # along the walls, a step
    reverse: float = 0.02   # the chance a step turns back

    def refusal(self, room):
        if len(room.inner_segments):
            return ("walk=wall_following follows the outer walls of a room without inner walls "
                    "or obstacles; this room has some")
        return None

    def __call__(self, room, rng, n, steps, start="uniform"):
        if why := self.refusal(room):
            raise CogmapError(why)
        inset = room.half_size - self.distance   # the path: a square this far from the centre
        if not 0 <= self.band < min(self.distance - room.wall_clearance, inset):
            raise CogmapError(f"data.walk: distance={self.distance:g}, band={self.band:g}: the "
                              f"band must keep the walk inside the room and off its centre")
        if isinstance(start, str) and start == "uniform":
            s = rng.uniform(0.0, 8 * inset, n)
        else:   # the walk starts at the point of the path nearest to where it is put
            s = arc_length(_start_positions(room, rng, n, start), inset)
        direction = rng.choice([-1.0, 1.0], n)
        off = rng.uniform(-self.band, self.band, n)
        path = np.empty((n, steps + 1, 2))
        path[:, 0] = square_point(s, inset, inset - off)
        for t in range(steps):
            direction = np.where(rng.random(n) < self.reverse, -direction, direction)
            s = np.mod(s + direction * self.step, 8 * inset)
            off = np.clip(off + rng.normal(0.0, self.wander, n), -self.band, self.band)
            path[:, t + 1] = square_point(s, inset, inset - off)
        return _positions_and_motions(path)


def square_point(s: np.ndarray, inset: float, half: np.ndarray) -> np.ndarray:
    """The point at arc length s along the square of half-size `inset` (from its corner at
    (-inset, -inset), anticlockwise; s in [0, 8 inset)), on the square of half-size `half`
    (the same point moved in or out from the centre): (n, 2)."""
    edge = np.minimum((s // (2 * inset)).astype(int), 3)
    u = 2 * (s - edge * 2 * inset) / (2 * inset) - 1   # -1 .. 1 along the edge
    half = np.broadcast_to(half, np.shape(s))
    x = np.choose(edge, [u * half, half, -u * half, -half])
    y = np.choose(edge, [-half, u * half, half, -u * half])
    return np.stack([x, y], axis=-1)


def arc_length(points: np.ndarray, inset: float) -> np.ndarray:
    """Each point's nearest point on the square of half-size `inset`, as its arc length there
    (square_point's s)."""
    x, y = np.clip(points[:, 0], -inset, inset), np.clip(points[:, 1], -inset, inset)
    px, py = points[:, 0], points[:, 1]
    bottom, right, top = py <= -np.abs(px), px >= np.abs(py), py >= np.abs(px)
    return np.select([bottom, right, top],
                     [x + inset, 2 * inset + y + inset, 4 * inset + inset - x],
                     6 * inset + inset - y)


@dataclass(frozen=True)
class MixedWalk(Walk):
    """Each walk drawn by one of the shipped walk models named (conf/walk/<name>.yaml, their
    numbers there), chosen at random for it with equal chances among those that can walk the
    room (in a walled room, every one but wall_following)."""
    walks: tuple[str, ...] = ()

    def __post_init__(self):
        from cogmap.config.walks import shipped_walk   # (the config reads this module)
        object.__setattr__(self, "walks", tuple(self.walks))
        if not self.walks or "mixed" in self.walks:
            raise CogmapError("data.walk.walks: the names of shipped walk models (conf/walk/), "
                              "at least one, no mixture")
        object.__setattr__(self, "_models", tuple(shipped_walk(name) for name in self.walks))

    def spec(self) -> dict:
        return {"walk": type(self).__name__, "walks": [w.spec() for w in self._models]}

    def refusal(self, room):
        if all(walk.refusal(room) for walk in self._models):
            return f"data.walk.walks: none of {', '.join(self.walks)} can walk this room"
        return None

    def __call__(self, room, rng, n, steps, start="uniform"):
        models = [walk for walk in self._models if not walk.refusal(room)]
        if not models:
            raise CogmapError(self.refusal(room))
        which = rng.integers(len(models), size=n)
        starts = _start_positions(room, rng, n, start)
        positions = np.empty((n, steps + 1, 2), np.float32)
        motions = np.empty((n, steps, 2), np.float32)
        for i, walk in enumerate(models):
            mine = which == i
            if mine.any():
                positions[mine], motions[mine] = walk(room, rng, int(mine.sum()), steps,
                                                      starts[mine])
        return positions, motions


def _positions_and_motions(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    positions = path.astype(np.float32)
    # Differences of the stored float32 positions, so that the identity holds exactly.
    return positions, np.diff(positions, axis=1)


