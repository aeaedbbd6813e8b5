"""A route read off the external map's drawing, for navigating round walls.

Gen^nav plans by internal simulation, and the shared LSTM, which only ever walked where the robot
could go, integrates a motion through a wall as through open floor: its plan to a goal behind a
wall runs straight into the wall (docs/findings.md, "Rooms with walls"). The external map shows
the walls, though. Read as a drawing, with its legend (floor, the gray square, anything else a
wall), it gives a route round them: the floor pixels at least `clearance` from every drawn wall,
the shortest 8-connected path over them from the start's pixel to the goal's, and that path
pulled straight into the few places where it bends. Gen^nav then navigates leg by leg, to each
bend as a goal drawn on the map, from the robot's own vision where the last leg left it.

The reading is the hand-written part: which pixels are floor, and the search over them. Where on
the map the robot starts is read by the network (`locate`), the goals' places from the map frame.
"""
from __future__ import annotations

import heapq

import numpy as np

from cogmap.sim.external_map import map_pixel_coords, map_pixels_per_unit

NEIGHBOURS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]


def floor_pixels(room, frame: np.ndarray, tolerance: float = 0.1) -> np.ndarray:
    """Which pixels of a map frame (3, S, S) show floor, the gray square (drawn over floor)
    included: their colour lies on the blend from the floor's colour to the square's. (S, S)."""
    floor = np.asarray(room.map_floor_color, np.float64)[:, None, None]
    square = np.asarray(room.map_square_color, np.float64)[:, None, None]
    towards = square - floor
    t = np.clip(((frame - floor) * towards).sum(0) / (towards ** 2).sum(), 0.0, 1.0)
    return np.linalg.norm(frame - (floor + t * towards), axis=0) <= tolerance


def drawn_floor_at(room, positions: np.ndarray) -> np.ndarray:
    """Whether the map's drawing shows floor at each position (N, 2): (N,) bool. Read off two
    frames whose squares lie in opposite corners of the room, so that no wall is hidden under
    the square in both."""
    corner = room.half_size - room.walk_margin
    frames = room.external_map(np.array([[-corner, -corner], [corner, corner]]))
    floor = floor_pixels(room, frames[0]) & floor_pixels(room, frames[1])
    pixels = to_pixel(room, positions)
    return floor[pixels[:, 0], pixels[:, 1]]


def clear_pixels(floor: np.ndarray, margin_px: int) -> np.ndarray:
    """The floor pixels (S, S) at least margin_px pixels (in the chessboard sense) from every
    other pixel: the floor eroded margin_px times."""
    clear = floor.copy()
    for _ in range(margin_px):
        padded = np.pad(clear, 1, constant_values=False)
        shifted = [padded[1 + dr: 1 + dr + clear.shape[0], 1 + dc: 1 + dc + clear.shape[1]]
                   for dr, dc in NEIGHBOURS]
        clear &= np.logical_and.reduce(shifted)
    return clear


def to_pixel(room, positions: np.ndarray) -> np.ndarray:
    """Room positions (N, 2) -> (row, column) map pixels (N, 2) int."""
    p = np.asarray(positions, np.float64).reshape(-1, 2)
    rows = map_pixel_coords(room, p[:, 1], "y")
    cols = map_pixel_coords(room, p[:, 0], "x")
    top = room.map_size - 1
    return np.clip(np.floor(np.stack([rows, cols], 1)), 0, top).astype(int)


def to_position(room, pixels: np.ndarray) -> np.ndarray:
    """(row, column) map pixels (N, 2) -> room positions of their centres (N, 2)."""
    px = np.asarray(pixels, np.float64).reshape(-1, 2) + 0.5
    scale = map_pixels_per_unit(room)
    x = (px[:, 1] - room.map_border_px) / scale - room.half_size
    y = room.half_size - (px[:, 0] - room.map_border_px) / scale
    return np.stack([x, y], 1)


def nearest_clear(clear: np.ndarray, pixel) -> tuple[int, int]:
    """The clear pixel nearest `pixel` (itself where it is clear)."""
    if clear[tuple(pixel)]:
        return tuple(int(v) for v in pixel)
    cells = np.argwhere(clear)
    return tuple(int(v) for v in cells[np.argmin(((cells - pixel) ** 2).sum(1))])


def shortest_pixel_path(clear: np.ndarray, start, goal) -> list[tuple[int, int]] | None:
    """The shortest 8-connected path over clear pixels from start to goal (Dijkstra, diagonal
    steps sqrt 2 long): the pixels from start to goal, or None where none connects them."""
    start, goal = tuple(start), tuple(goal)
    dist, before = {start: 0.0}, {}
    queue = [(0.0, start)]
    while queue:
        d, here = heapq.heappop(queue)
        if here == goal:
            break
        if d > dist[here]:
            continue
        for dr, dc in NEIGHBOURS:
            there = (here[0] + dr, here[1] + dc)
            if not (0 <= there[0] < clear.shape[0] and 0 <= there[1] < clear.shape[1]):
                continue
            if not clear[there]:
                continue
            step = d + (1.4142135623730951 if dr and dc else 1.0)
            if step < dist.get(there, np.inf):
                dist[there], before[there] = step, here
                heapq.heappush(queue, (step, there))
    if goal not in dist:
        return None
    path = [goal]
    while path[-1] != start:
        path.append(before[path[-1]])
    return path[::-1]


def in_sight_on(clear: np.ndarray, a, b) -> bool:
    """Whether the straight line between pixels a and b passes clear pixels only."""
    n = int(np.ceil(4 * max(abs(b[0] - a[0]), abs(b[1] - a[1])))) + 1
    t = np.linspace(0.0, 1.0, n)[:, None]
    cells = np.rint(np.asarray(a) + t * (np.asarray(b) - np.asarray(a))).astype(int)
    return bool(clear[cells[:, 0], cells[:, 1]].all())


def bends(clear: np.ndarray, path: list) -> list:
    """The pixels where `path` must bend: from each, the farthest pixel of the path still in
    sight over clear pixels; ends with the path's last pixel."""
    out, here = [], 0
    while here < len(path) - 1:
        reach = max(j for j in range(here + 1, len(path)) if j == here + 1
                    or in_sight_on(clear, path[here], path[j]))
        out.append(path[reach])
        here = reach
    return out


def map_route(room, goal_frame: np.ndarray, start: np.ndarray, goal: np.ndarray,
              clearance: float) -> np.ndarray:
    """The waypoints (K, 2) in room units from `start` to `goal` (each (2,), where the start was
    located and where the goal's square lies) over the floor that goal_frame (3, S, S) draws,
    keeping `clearance` units from its walls: each bend of the shortest route, the goal last.
    Just the goal where the drawing shows the straight line on floor, or connects no route."""
    floor = floor_pixels(room, goal_frame)
    clear = clear_pixels(floor, int(np.ceil(clearance * map_pixels_per_unit(room))))
    ends = to_pixel(room, np.stack([start, goal]))
    if not clear.any() or in_sight_on(floor, *ends):
        return np.asarray(goal, np.float64).reshape(1, 2)
    a, b = (nearest_clear(clear, p) for p in ends)
    path = shortest_pixel_path(clear, a, b)
    if path is None or len(path) < 2:
        return np.asarray(goal, np.float64).reshape(1, 2)
    return np.concatenate([to_position(room, bends(clear, path)[:-1]),
                           np.asarray(goal, np.float64).reshape(1, 2)])


def square_centre(room, frame: np.ndarray) -> np.ndarray:
    """Where the gray square of a map frame (3, S, S) lies, in room units (2,): the centre of its
    pixels, each weighted by how much of it the square covers (its colour's blend from floor)."""
    floor = np.asarray(room.map_floor_color, np.float64)[:, None, None]
    towards = np.asarray(room.map_square_color, np.float64)[:, None, None] - floor
    cover = np.clip(((frame - floor) * towards).sum(0) / (towards ** 2).sum(), 0.0, 1.0)
    cover = cover * floor_pixels(room, frame)
    rows, cols = np.indices(cover.shape) + 0.5
    scale = map_pixels_per_unit(room)
    col, row = (cover * cols).sum() / cover.sum(), (cover * rows).sum() / cover.sum()
    return np.array([(col - room.map_border_px) / scale - room.half_size,
                     room.half_size - (row - room.map_border_px) / scale])


def leg_steps(start: np.ndarray, waypoints: np.ndarray, total: int) -> list[int]:
    """T_nav shared among the legs start -> waypoints[0] -> ... in proportion to their lengths,
    summing to `total`."""
    points = np.concatenate([np.asarray(start, np.float64)[None], waypoints])
    length = np.linalg.norm(np.diff(points, axis=0), axis=1)
    share = np.cumsum(length) / max(length.sum(), 1e-12)
    ends = np.rint(share * total).astype(int)
    ends[-1] = total
    return np.diff(np.concatenate([[0], ends])).tolist()


def walk_straight_along(room, start: np.ndarray, waypoints: np.ndarray, total: int) -> np.ndarray:
    """A perfect reader of the route: from start (2,), straight to each waypoint (K, 2) in turn
    (at most 1 unit per axis a step, as Gen^nav's tanh), the steps shared as `leg_steps` shares
    them, the walls stopping it: its path (total + 1, 2)."""
    path = [np.asarray(start, np.float32)[None]]
    for waypoint, steps in zip(waypoints, leg_steps(start, waypoints, total)):
        for _ in range(steps):
            path.append(room.move(path[-1], np.clip(waypoint - path[-1], -1.0, 1.0)))
    return np.concatenate(path)
