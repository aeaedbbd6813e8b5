"""Omnidirectional camera of the robot (Section 3.2, Figure 2(d)).

The robot never turns, so its view is a fixed panorama: column j looks along azimuth
2*pi*(j + 0.5)/W, counterclockwise from +x, and the last column neighbours the first
(the loop structure that loop padding in Section 3.3 relies on). Rows are elevations,
equally spaced from view_center + fov/2 (row 0, up) to view_center - fov/2 (last
row, down).

Each column averages `supersample` rays cast against the square room, and against each
inner wall and obstacle side, if the room has any; a ray stops at the nearest. Inner walls are
as tall as the outer ones, so the nearest wall hides whatever stands behind it. A ray that hits
a wall at distance d sees the wall between elevations -atan(camera_height / d) and
atan((wall_height - camera_height) / d): perspective, so a near wall looks taller.
Below the wall is floor, above it sky. Each pixel gets the exact fraction of its
elevation band that each ray sees as floor, wall and sky, averaged over the column's
rays, so the image changes smoothly (no stair steps) as the robot moves. The wall's
color in a column is the average over its rays (one color per column keeps the
rendering cheap; it differs from per-ray coloring only where a landmark edge and a
steep change of wall height share a column). An inner wall shows its landmark color all
along, or the wall color.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cogmap.sim.walls import ray_distance

if TYPE_CHECKING:
    from cogmap.sim.room import Room

# Positions per chunk: small enough that the temporaries stay in cache (fastest on our 2 cores).
CHUNK = 256


def render_vision(room: Room, pos: np.ndarray, azimuth_offset: float = 0.0) -> np.ndarray:
    """Camera images at positions (N, 2) -> (N, 3, H, W) float32 in [0, 1].

    `azimuth_offset` turns the camera by that many columns (counterclockwise); an
    integer offset k is the same as rolling the image by -k columns.
    """
    n = len(pos)
    out = np.empty((n, 3, room.image_height, room.image_width), dtype=np.float32)
    rays = _ray_directions(room, azimuth_offset)
    for start in range(0, n, CHUNK):
        _render_chunk(room, pos[start : start + CHUNK], rays, out[start : start + CHUNK])
    return out


def _ray_directions(room: Room, azimuth_offset: float) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of every ray, shape (S, W): S rays spread evenly across each of the W columns."""
    w, s = room.image_width, room.supersample
    column_fraction = np.arange(w)[None, :] + (np.arange(s)[:, None] + 0.5) / s + azimuth_offset
    azimuth = 2 * np.pi * column_fraction / w
    return np.cos(azimuth).astype(np.float32), np.sin(azimuth).astype(np.float32)


def _render_chunk(room: Room, pos: np.ndarray, rays, out: np.ndarray) -> None:
    """Render positions (n, 2) into out (n, 3, H, W). Arrays are laid out (n, ray, [row,] column)
    so that numpy's inner loops run along the 64 columns."""
    cos, sin = rays
    h = np.float32(room.half_size)
    x = pos[:, 0, None, None].astype(np.float32)
    y = pos[:, 1, None, None].astype(np.float32)

    # Distance along each ray to the vertical (x = +-h) and horizontal (y = +-h) walls;
    # the ray stops at the nearer one. Rays parallel to a wall never reach it.
    with np.errstate(divide="ignore", invalid="ignore"):
        to_x_wall = np.where(cos != 0, (np.copysign(h, cos) - x) / cos, np.inf)
        to_y_wall = np.where(sin != 0, (np.copysign(h, sin) - y) / sin, np.inf)
    dist = np.minimum(to_x_wall, to_y_wall)  # (n, S, W)
    inner = _nearest_inner_wall(room, x, y, cos, sin, dist)
    dist = np.maximum(dist, np.float32(1e-6))
    wall = _wall_color_per_column(room, x + dist * cos, y + dist * sin, dist, inner)  # (n, 3, W)

    # Wall top and bottom edges in row units (row i spans [i, i + 1], row 0 at the top),
    # then the share of each row that each ray sees above the floor / as sky.
    image_top = np.float32(np.deg2rad(room.view_center_deg + room.vertical_fov_deg / 2))
    rows_per_radian = np.float32(room.image_height / np.deg2rad(room.vertical_fov_deg))
    top_edge = (image_top - np.arctan((room.wall_height - room.camera_height) / dist)) * rows_per_radian
    bottom_edge = (image_top + np.arctan(room.camera_height / dist)) * rows_per_radian
    row = np.arange(room.image_height, dtype=np.float32)[:, None]
    not_floor = _band_share(bottom_edge[:, :, None, :] - row)  # (n, H, W)
    sky_share = _band_share(top_edge[:, :, None, :] - row)

    # Pixel = floor + (not floor) * (wall - floor) + sky * (sky - wall).
    floor = np.asarray(room.floor_color, dtype=np.float32)
    sky = np.asarray(room.sky_color, dtype=np.float32)
    for c in range(3):
        wall_c = wall[:, c, None, :]
        channel = out[:, c]
        np.multiply(not_floor, wall_c - floor[c], out=channel)
        channel += sky_share * (sky[c] - wall_c)
        channel += floor[c]
        np.clip(channel, 0.0, 1.0, out=channel)


def _band_share(edge_minus_row: np.ndarray) -> np.ndarray:
    """Mean over rays (axis 1) of how much of each row lies above an edge: (n, S, H, W) -> (n, H, W)."""
    np.clip(edge_minus_row, 0.0, 1.0, out=edge_minus_row)
    return edge_minus_row.mean(axis=1)


def _nearest_inner_wall(room: Room, x, y, cos, sin, dist: np.ndarray) -> np.ndarray | None:
    """Cast every ray against each inner wall in turn, shortening `dist` (n, S, W) in place where
    one is nearer than the outer walls: which inner wall each ray stops at (-1: an outer wall),
    or None in a room without inner walls."""
    segments = room.inner_segments
    if not len(segments):
        return None
    inner = np.full(dist.shape, -1, dtype=np.int16)
    for k, segment in enumerate(segments):
        t = ray_distance(x, y, cos, sin, segment)
        nearer = t < dist
        dist[nearer], inner[nearer] = t[nearer], k
    return inner


def _wall_color_per_column(room: Room, hit_x, hit_y, dist, inner=None) -> np.ndarray:
    """Color of the wall where the rays hit it, averaged over each column's rays: (n, 3, W).

    Landmark color near a corner, else the wall color; an inner wall's own color where a ray
    stopped at one (`inner`, from _nearest_inner_wall); dimmed with distance (a depth cue)."""
    h = room.half_size
    # On the boundary one of |hit_x|, |hit_y| equals h; the other says how far along the
    # wall the hit is from the nearest corner.
    near_corner = h - np.minimum(np.abs(hit_x), np.abs(hit_y)) < room.corner_width
    corner_index = 2 * (hit_x > 0) + (hit_y > 0)
    # Linear dimming, by wall_shading at the room's diagonal, the farthest a wall can be.
    shade = 1.0 - np.float32(room.wall_shading / (2 * np.sqrt(2) * h)) * dist
    table = _corner_color_table(room)
    inner_colors = room.inner_colors(room.wall_color)
    color = np.empty((len(hit_x), 3, hit_x.shape[-1]), dtype=np.float32)
    for c in range(3):
        per_ray = np.where(near_corner, np.take(table[:, c], corner_index), np.float32(room.wall_color[c]))
        if inner is not None:
            per_ray = np.where(inner >= 0, np.take(inner_colors[:, c], inner), per_ray)
        color[:, c] = (per_ray * shade).mean(axis=1)
    return color


def _corner_color_table(room: Room) -> np.ndarray:
    """Landmark colors indexed by 2 * (x > 0) + (y > 0), whatever order `room.corners` lists them in."""
    table = np.zeros((4, 3), dtype=np.float32)
    for (cx, cy), color in zip(room.corners, room.corner_colors):
        table[2 * (cx > 0) + (cy > 0)] = color
    return table
