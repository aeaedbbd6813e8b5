"""Walls as segments, as RatInABox describes them: each wall is [[x0, y0], [x1, y1]] in room
units, and an obstacle is a solid rectangle [x_min, y_min, x_max, y_max] whose four sides are
walls. This module is the geometry every part of the simulator asks of them: where a ray first
meets a wall, whether a straight line passes one, how far a point is from the nearest, whether a
point is inside an obstacle.

A wall stops a line that touches it, its end points included: what is "in sight" never grazes
a wall, so a robot that walks to it never passes through one, whatever the rounding.
"""
from __future__ import annotations

import numpy as np


def outer_walls(half_size: float) -> np.ndarray:
    """The square room's four walls, counterclockwise from the east one: (4, 2, 2)."""
    h = float(half_size)
    corners = np.array([(h, -h), (h, h), (-h, h), (-h, -h)])
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)


def rectangle_sides(rectangle) -> np.ndarray:
    """The four sides of [x_min, y_min, x_max, y_max], counterclockwise from the east one: (4, 2, 2)."""
    x0, y0, x1, y1 = (float(v) for v in rectangle)
    corners = np.array([(x1, y0), (x1, y1), (x0, y1), (x0, y0)])
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)


def ray_distance(ox, oy, dx, dy, segment: np.ndarray):
    """How far along each ray o + t d (t > 0, in units of |d|) it meets `segment` (2, 2); inf
    where it misses. Origins and directions broadcast against each other (any shapes, any float
    dtype), so one call casts every ray of a batch against one wall."""
    (ax, ay), (bx, by) = segment.astype(np.result_type(ox, dx))
    ex, ey = bx - ax, by - ay
    wx, wy = ax - ox, ay - oy
    with np.errstate(divide="ignore", invalid="ignore"):
        # o + t d = a + u e, solved by cross products with e and with d.
        denom = dx * ey - dy * ex
        t = (wx * ey - wy * ex) / denom
        u = (wx * dy - wy * dx) / denom
        hit = (denom != 0) & (t > 0) & (u >= 0) & (u <= 1)
    return np.where(hit, t, np.inf)


def first_wall(start: np.ndarray, end: np.ndarray, segments: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Along each straight line start -> end (N, 2): the fraction of the way (0, 1] at which it
    first meets one of `segments` (K, 2, 2), and that segment's index; (inf, -1) where it meets
    none."""
    d = end - start
    fraction = np.full(len(start), np.inf)
    index = np.full(len(start), -1)
    for k, segment in enumerate(segments):
        t = ray_distance(start[:, 0], start[:, 1], d[:, 0], d[:, 1], segment)
        nearer = (t <= 1) & (t < fraction)
        fraction[nearer], index[nearer] = t[nearer], k
    return fraction, index


def blocked(start: np.ndarray, end: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Whether each straight line start -> end (N, 2) meets a wall of `segments`: (N,) bool."""
    return first_wall(np.asarray(start, np.float64), np.asarray(end, np.float64), segments)[1] >= 0


def distance_to_walls(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Each point's (N, 2) distance to the nearest of `segments` (K, 2, 2); inf if there are none."""
    p = np.asarray(points, np.float64)[:, None]
    a, b = segments[None, :, 0], segments[None, :, 1]
    e = b - a
    u = np.clip(np.sum((p - a) * e, axis=-1) / np.sum(e * e, axis=-1), 0.0, 1.0)
    nearest = a + u[..., None] * e
    return np.linalg.norm(p - nearest, axis=-1).min(axis=1, initial=np.inf)


def inside_rectangles(points: np.ndarray, rectangles) -> np.ndarray:
    """Whether each point (N, 2) lies in one of the rectangles (closed): (N,) bool."""
    p = np.asarray(points, np.float64).reshape(-1, 2)
    r = np.asarray(rectangles, np.float64).reshape(-1, 4)
    x, y = p[:, None, 0], p[:, None, 1]
    return ((r[:, 0] <= x) & (x <= r[:, 2]) & (r[:, 1] <= y) & (y <= r[:, 3])).any(axis=1)


def away_from(segment: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The unit normal of `segment` (2, 2) on the side of each point (N, 2): (N, 2)."""
    e = segment[1] - segment[0]
    normal = np.array([-e[1], e[0]]) / np.hypot(*e)
    side = np.sign((points - segment[0]) @ normal)
    return np.where(side[:, None] < 0, -normal, normal)


def lengthened(segments: np.ndarray, by: float) -> np.ndarray:
    """Each segment (K, 2, 2) made `by` longer at both ends. What tests for walls in a path tests
    against these, so that a path in the clear passes a wall's end at least about `by` away, and
    stays in the clear however its positions are rounded."""
    e = segments[:, 1] - segments[:, 0]
    unit = e / np.linalg.norm(e, axis=1, keepdims=True)
    return np.stack([segments[:, 0] - by * unit, segments[:, 1] + by * unit], axis=1)
