"""The shortest path between two places of a room that walks round its walls: what a navigator
that knows the room could at best walk, to measure a path against.

With walls as segments the shortest path is straight where the goal is in sight, and otherwise
bends only at the ends of walls (the visibility graph): it runs from the start to a wall's end,
from end to end, then to the goal, each leg in sight. The graph's nodes are the ends of the
inner walls and the corners of the obstacles, each moved a little away from its wall (twice
wall_clearance) so that a leg to it is in sight, and dropped where that leaves the room.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cogmap.sim.walls import rectangle_sides

if TYPE_CHECKING:
    from cogmap.sim.room import Room


def shortest_path_lengths(room: Room, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Length of the shortest wall-respecting path from each start (N, 2) to its goal: (N,);
    inf where no path exists."""
    start = np.asarray(start, np.float64).reshape(-1, 2)
    goal = np.asarray(goal, np.float64).reshape(-1, 2)
    direct = np.linalg.norm(goal - start, axis=1)
    nodes = _nodes(room)
    if not len(nodes):   # a path can bend nowhere: straight, or none (a sealed room)
        return np.where(room.in_sight(start, goal), direct, np.inf)
    between = _all_pairs(room, nodes)  # (K, K) shortest lengths between nodes
    from_start = _legs(room, start, nodes)  # (N, K), inf where a node is out of sight
    to_goal = _legs(room, goal, nodes)
    via = np.min(from_start[:, :, None] + between[None] + to_goal[:, None, :], axis=(1, 2))
    return np.where(room.in_sight(start, goal), direct, via)


def _nodes(room: Room) -> np.ndarray:
    """Where a shortest path may bend: each wall end moved 2 wall_clearance on along its wall,
    each obstacle corner as far out on its diagonal: (K, 2)."""
    away = 2 * room.wall_clearance
    ends = []
    for a, b in np.asarray(room.inner_walls, np.float64).reshape(-1, 2, 2):
        unit = (b - a) / np.linalg.norm(b - a)
        ends += [a - away * unit, b + away * unit]
    for rectangle in room.obstacles:
        corners = rectangle_sides(rectangle)[:, 0]
        ends += list(corners + away * np.sign(corners - corners.mean(axis=0)))
    nodes = np.asarray(ends, np.float64).reshape(-1, 2)
    reach = room.half_size - room.wall_clearance
    return nodes[np.all(np.abs(nodes) < reach, axis=1) & room.clear(nodes, room.wall_clearance)]


def _legs(room: Room, points: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """The straight distance from each point (N, 2) to each node (K, 2), inf where it is out of
    sight: (N, K)."""
    n, k = len(points), len(nodes)
    a, b = np.repeat(points, k, axis=0), np.tile(nodes, (n, 1))
    length = np.linalg.norm(b - a, axis=1)
    return np.where(room.in_sight(a, b), length, np.inf).reshape(n, k)


def _all_pairs(room: Room, nodes: np.ndarray) -> np.ndarray:
    """Shortest lengths between every two nodes along legs in sight (Floyd-Warshall): (K, K)."""
    length = _legs(room, nodes, nodes)
    np.fill_diagonal(length, 0.0)
    for k in range(len(nodes)):
        length = np.minimum(length, length[:, k, None] + length[None, k, :])
    return length
