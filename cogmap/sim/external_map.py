"""External map: a top view of the room with a gray square at one location (Section 4.1, Figure 5(a)).

The same plan is drawn for every location: floor inside, walls as the image border,
each corner's stretch of wall in its landmark color; inner walls as lines as thick as the
border, obstacles filled, each in its landmark color or the wall color. Only the gray square
moves. It is anti-aliased: each pixel is blended with the square by the fraction of the pixel
the square covers, which factorises into a coverage along x times a coverage along y, so a
sub-pixel move of the square still changes the image.

Orientation: +x to the right, +y up (row 0 is the north wall, y = +half_size).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cogmap.sim.walls import distance_to_walls, inside_rectangles

if TYPE_CHECKING:
    from cogmap.sim.room import Room

# Positions per chunk: keeps the per-chunk temporaries small and cache-friendly.
CHUNK = 256


def render_external_map(room: Room, pos: np.ndarray) -> np.ndarray:
    """External maps with the gray square at positions (N, 2) -> (N, 3, size, size) float32 in [0, 1]."""
    size = room.map_size
    background = map_background(room)
    square = np.asarray(room.map_square_color, dtype=np.float32)[:, None, None]
    towards_square = square - background  # (3, size, size)
    out = np.empty((len(pos), 3, size, size), dtype=np.float32)
    for start in range(0, len(pos), CHUNK):
        chunk = pos[start : start + CHUNK]
        cover_cols = _coverage_1d(room, map_pixel_coords(room, chunk[:, 0], axis="x"))
        cover_rows = _coverage_1d(room, map_pixel_coords(room, chunk[:, 1], axis="y"))
        cover = cover_rows[:, :, None] * cover_cols[:, None, :]  # (n, size, size)
        # In place, so no chunk-sized temporaries: out = background + cover * (square - background).
        target = out[start : start + CHUNK]
        np.multiply(cover[:, None], towards_square, out=target)
        target += background
    return out


def map_background(room: Room) -> np.ndarray:
    """The plan without the square: (3, size, size) float32."""
    size, border = room.map_size, room.map_border_px
    idx = np.arange(size)
    to_edge = np.minimum(idx, size - 1 - idx)  # pixels to the nearest image edge
    in_wall_1d = to_edge < border
    in_wall = in_wall_1d[:, None] | in_wall_1d[None, :]
    near_corner_1d = to_edge < room.map_corner_px
    in_corner = in_wall & near_corner_1d[:, None] & near_corner_1d[None, :]

    image = np.empty((size, size, 3), dtype=np.float32)
    image[:] = room.map_floor_color
    image[in_wall] = room.map_wall_color
    north = idx < size / 2  # upper half of the image is y > 0
    east = idx >= size / 2  # right half is x > 0
    for (cx, cy), color in zip(room.corners, room.corner_colors):
        this_corner = in_corner & (north[:, None] == (cy > 0)) & (east[None, :] == (cx > 0))
        image[this_corner] = color
    _draw_inner_walls(room, image)
    return image.transpose(2, 0, 1).copy()


def map_pixel_coords(room: Room, coord: np.ndarray, axis: str) -> np.ndarray:
    """Room coordinate -> continuous image coordinate (pixel p spans [p, p + 1]).

    axis 'x' gives the column coordinate, axis 'y' the row coordinate (y grows upwards,
    rows grow downwards). The floor [-half_size, half_size] fills the image inside the border.
    """
    scale = map_pixels_per_unit(room)
    if axis == "x":
        return room.map_border_px + (coord + room.half_size) * scale
    if axis == "y":
        return room.map_border_px + (room.half_size - coord) * scale
    raise ValueError(f"axis must be 'x' or 'y', got {axis!r}")


def map_pixels_per_unit(room: Room) -> float:
    return (room.map_size - 2 * room.map_border_px) / (2 * room.half_size)


def _coverage_1d(room: Room, centre: np.ndarray) -> np.ndarray:
    """Fraction of each pixel [p, p + 1] covered by the interval centre +- half the square: (n, size)."""
    half = room.map_square_size * map_pixels_per_unit(room) / 2
    lo = (centre - half)[:, None].astype(np.float32)
    hi = (centre + half)[:, None].astype(np.float32)
    pixel_lo = np.arange(room.map_size, dtype=np.float32)[None, :]
    return np.clip(np.minimum(hi, pixel_lo + 1) - np.maximum(lo, pixel_lo), 0.0, 1.0)


def _draw_inner_walls(room: Room, image: np.ndarray) -> None:
    """Paint each inner wall and obstacle into the plan (size, size, 3): the pixels whose centre
    lies within half the border's thickness of a wall, and those inside an obstacle."""
    segments = room.inner_segments
    if not len(segments):
        return
    colors = room.inner_colors(room.map_wall_color)
    centre = np.arange(room.map_size) + 0.5
    cols, rows = np.meshgrid(centre, centre)
    pixels = np.stack([cols.ravel(), rows.ravel()], axis=1)  # image coordinates (column, row)
    column = lambda x: map_pixel_coords(room, np.asarray(x, np.float64), "x")
    row = lambda y: map_pixel_coords(room, np.asarray(y, np.float64), "y")
    flat = image.reshape(-1, 3)
    for segment, color in zip(segments, colors):
        line = np.stack([column(segment[:, 0]), row(segment[:, 1])], axis=1)
        flat[distance_to_walls(pixels, line[None]) <= room.map_border_px / 2] = color
    # Rows grow downwards, so an obstacle's top row is that of its y_max.
    for (x0, y0, x1, y1), color in zip(room.obstacles, colors[len(room.inner_walls)::4]):
        flat[inside_rectangles(pixels, [column(x0), row(y1), column(x1), row(y0)])] = color
