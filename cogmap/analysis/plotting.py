"""Drawing helpers that take a matplotlib Axes: the room from above, a walk, an image, a heatmap
over the room. cogmap-world's pictures of the world and the report's figures both use them."""
from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle, Rectangle

from cogmap.sim import Room, location_colors


def plot_room(ax: Axes, room: Room, sources: bool = False, bumps: bool = False) -> None:
    """Top view of the room: walls, the landmark-colored wall stretches at the corners, and
    optionally the audio sources and the floor bumps. Room coordinates, +y up."""
    h = room.half_size
    ax.add_patch(Rectangle((-h, -h), 2 * h, 2 * h, facecolor=room.floor_color, alpha=0.25, zorder=0))
    ax.add_patch(Rectangle((-h, -h), 2 * h, 2 * h, fill=False, edgecolor="k", linewidth=2, zorder=0))
    w = room.corner_width
    for (cx, cy), color in zip(room.corners, room.corner_colors):
        # The stretch of each wall within corner_width of the corner (as the camera sees it).
        ax.plot([cx, cx - np.sign(cx) * w], [cy, cy], color=color, linewidth=6, solid_capstyle="butt")
        ax.plot([cx, cx], [cy, cy - np.sign(cy) * w], color=color, linewidth=6, solid_capstyle="butt")
    plot_walls(ax, room)
    if bumps:
        for i, (bx, by) in enumerate(room.bumps):
            ax.add_patch(Circle((bx, by), room.bump_radius, facecolor="0.4", alpha=0.5, edgecolor="k"))
            ax.annotate(str(i), (bx, by), ha="center", va="center", fontsize=5)
    if sources:
        for i, (sx, sy) in enumerate(room.sound_sources):
            ax.plot(sx, sy, marker="*", markersize=14, color="m", markeredgecolor="k", clip_on=False)
            ax.annotate(f"S{i}", (sx, sy), xytext=(-np.sign(sx) * 14, -np.sign(sy) * 10),
                        textcoords="offset points", ha="center", va="center", fontsize=7, color="m")
    margin = 0.08 * h
    ax.set_xlim(-h - margin, h + margin)
    ax.set_ylim(-h - margin, h + margin)
    ax.set_aspect("equal")


def plot_walls(ax: Axes, room: Room) -> None:
    """The room's inner walls as thick lines and its obstacles filled, each in its landmark
    color, black where the room gives none (the outer walls are the plot's frame)."""
    colors = room.inner_colors((0.0, 0.0, 0.0))
    for (x0, y0, x1, y1), color in zip(room.obstacles, colors[len(room.inner_walls)::4]):
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=color, edgecolor="k", zorder=2))
    for (a, b), color in zip(room.inner_walls, colors):
        ax.plot(*np.transpose([a, b]), color=color, linewidth=4, solid_capstyle="butt", zorder=2)


def plot_location_colors(ax: Axes, room: Room, resolution: int = 101) -> None:
    """The color of every location (Figure 4 (a)): the key to the state scatters."""
    grid, extent = room_grid(room, resolution)
    ax.imshow(location_colors(room, grid).reshape(resolution, resolution, 3), origin="lower",
              extent=extent)
    plot_walls(ax, room)
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def plot_walk(ax: Axes, positions: np.ndarray, color="k", label: str | None = None) -> None:
    """One trajectory (T, 2) as a line with its start (circle) and end (square) marked."""
    ax.plot(positions[:, 0], positions[:, 1], "-", color=color, linewidth=0.8, label=label)
    ax.plot(positions[:, 0], positions[:, 1], ".", color=color, markersize=2)
    ax.plot(*positions[0], "o", color=color, markersize=6)
    ax.plot(*positions[-1], "s", color=color, markersize=6)


def show_image(ax: Axes, image: np.ndarray, title: str | None = None) -> None:
    """A (3, H, W) sensor image, upscaled with nearest neighbour so pixels stay visible."""
    ax.imshow(image.transpose(1, 2, 0), interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)


def room_grid(room: Room, resolution: int = 101) -> tuple[np.ndarray, np.ndarray]:
    """Positions on a regular grid over the room: (resolution**2, 2) and the plot extent."""
    h = room.half_size
    axis = np.linspace(-h, h, resolution)
    gx, gy = np.meshgrid(axis, axis)  # row index grows with y
    return np.stack([gx.ravel(), gy.ravel()], axis=1), np.array([-h, h, -h, h])


def plot_heatmap(ax: Axes, room: Room, values: np.ndarray, resolution: int, title: str, vmax=None):
    """Values on room_grid(room, resolution) as a heatmap over the room, +y up."""
    _, extent = room_grid(room, resolution)
    im = ax.imshow(values.reshape(resolution, resolution), origin="lower", extent=extent,
                   cmap="viridis", vmin=0.0, vmax=vmax)
    plot_walls(ax, room)
    ax.set_title(title, fontsize=8)
    ax.set_aspect("equal")
    return im


# --- the figures -----------------------------------------------------------------------
