"""cogmap-world: pictures of the simulated world (Figure 2 (b)-(f), Figure 4(a), Figure 5 (a)/(b), Figure 6).

    cogmap-world --out outputs/world [--room large]

Draws the room from above with its landmarks and an example walk, the robot's
omnidirectional views at a few labelled places, the hearing and touch intensities
as heatmaps over the room, the location color map, the external map and a
virtual-walk sequence of external maps, and example paths of every walk model (conf/walk/),
with the helpers of cogmap/analysis/plotting.py.

Figures are built with matplotlib.figure.Figure, which renders with Agg and needs no
display or pyplot state.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.utils import instantiate
from matplotlib.figure import Figure

from cogmap.analysis.plotting import (plot_heatmap, plot_location_colors, plot_room, plot_walk,
                             room_grid, show_image)
import cogmap.commands.validate  # noqa: F401  (registers the config nodes conf/config.yaml builds on)
from cogmap.config import CONF_DIR
from cogmap.config.room import check_room_file, validate_room
from cogmap.config.walks import shipped_walk, shipped_walk_names
from cogmap.errors import CogmapError
from cogmap.runs.io import save_figure
from cogmap.runs.owned_files import OwnedFiles
from cogmap.sim import Room, random_destination_walk

# Places whose views Figure 2(d) shows, in units of half_size (the paper's room: (7, 0), ...):
# centre, near each wall, near a corner. Where an inner wall or an obstacle stands on one of
# them, the next of the spares takes its place.
VIEW_POSITIONS = ((0.0, 0.0), (0.7, 0.0), (0.0, -0.7), (-0.7, 0.7), (0.4, 0.4))
SPARE_VIEW_POSITIONS = ((-0.4, -0.4), (0.4, -0.4), (-0.4, 0.4), (-0.7, 0.0), (0.0, 0.7))
# Where Figure 5(a) puts the gray square, in units of half_size ((5, -5) in the paper's room).
MAP_EXAMPLE = (0.5, -0.5)


def figure_room_and_walk(room: Room, rng: np.random.Generator) -> Figure:
    """Figure 2 (b), (c): the room with its corner landmarks and an example walk; sources and bumps."""
    fig = Figure(figsize=(10, 5))
    ax_b, ax_c = fig.subplots(1, 2)
    plot_room(ax_b, room)
    positions, _ = random_destination_walk(room, rng, n_sequences=1, n_steps=100)
    plot_walk(ax_b, positions[0], label="walk (100 steps)")
    ax_b.legend(loc="center", fontsize=7)
    ax_b.set_title("(b) room, corner landmarks, a random-destination walk", fontsize=9)
    plot_room(ax_c, room, sources=True, bumps=True)
    ax_c.set_title("(c) audio sources (stars) and floor bumps (discs)", fontsize=9)
    fig.tight_layout()
    return fig


def figure_walk_models(room: Room, seed: int) -> Figure:
    """Example paths of every shipped walk model (conf/walk/, data.walk): three walks of 100
    steps each, with their mean step length."""
    names = shipped_walk_names()
    fig = Figure(figsize=(3.3 * len(names), 3.6))
    for ax, name in zip(fig.subplots(1, len(names), squeeze=False)[0], names):
        plot_room(ax, room)
        try:
            positions, motions = shipped_walk(name)(room, np.random.default_rng(seed), 3, 100)
        except CogmapError as err:
            ax.set_title(f"{name}: not in this room", fontsize=8)
            ax.text(0, 0, str(err).split(";")[0], ha="center", va="center", wrap=True, fontsize=6)
            continue
        for path, color in zip(positions, ("k", "tab:blue", "tab:red")):
            plot_walk(ax, path, color=color)
        step = np.linalg.norm(motions, axis=-1)
        ax.set_title(f"{name}\nsteps {step.mean():.2f} ± {step.std():.2f} units", fontsize=8)
    fig.suptitle("walk models (walk=<name>): three walks of 100 steps each", fontsize=9)
    fig.tight_layout()
    return fig


def figure_views(room: Room) -> Figure:
    """Figure 2 (d): omnidirectional views at labelled places, and where those places are."""
    pos = np.asarray(VIEW_POSITIONS + SPARE_VIEW_POSITIONS) * room.half_size
    pos = pos[room.clear(pos, room.walk_margin)][:len(VIEW_POSITIONS)]
    views = room.vision(pos)
    fig = Figure(figsize=(10, 1.4 * len(pos)))
    grid = fig.add_gridspec(len(pos), 2, width_ratios=(4, 5.5))
    ax_room = fig.add_subplot(grid[:, 0])
    plot_room(ax_room, room)
    for i, (x, y) in enumerate(pos):
        ax_room.plot(x, y, "ko", markersize=4)
        ax_room.annotate(f"P{i}", (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8)
        ax = fig.add_subplot(grid[i, 1])
        show_image(ax, views[i], f"P{i} = ({x:g}, {y:g})")
        # Columns are azimuths, counterclockwise from +x (east).
        w = room.image_width
        ax.set_xticks([-0.5, w / 4 - 0.5, w / 2 - 0.5, 3 * w / 4 - 0.5, w - 0.5])
        ax.set_xticklabels(["E", "N", "W", "S", "E"], fontsize=7)
    ax_room.set_title("(d) robot views at P0..P4", fontsize=9)
    fig.tight_layout()
    return fig


def figure_hearing(room: Room, resolution: int = 101) -> Figure:
    """Figure 2 (e): intensity of each audio source over the room."""
    grid, _ = room_grid(room, resolution)
    intensity = room.hearing(grid)
    n = intensity.shape[1]
    fig = Figure(figsize=(3.2 * n + 1, 3.4), layout="constrained")
    axes = fig.subplots(1, n)
    for i, ax in enumerate(axes):
        im = plot_heatmap(ax, room, intensity[:, i], resolution, f"(e) source S{i} at {room.sound_sources[i]}", 1.0)
        ax.plot(*room.sound_sources[i], "r*", markersize=12, clip_on=False)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.colorbar(im, ax=list(axes), shrink=0.8)
    return fig


def figure_touch(room: Room, resolution: int = 201) -> Figure:
    """Figure 2 (f): bump heights over the room: one bump, and all of them together."""
    grid, _ = room_grid(room, resolution)
    intensity = room.touch(grid)
    fig = Figure(figsize=(7.5, 3.4), layout="constrained")
    ax_one, ax_all = fig.subplots(1, 2)
    plot_heatmap(ax_one, room, intensity[:, 0], resolution, f"(f) bump 0 at {room.bumps[0]}", 1.0)
    im = plot_heatmap(ax_all, room, intensity.max(axis=1), resolution,
                      f"(f) all {len(room.bumps)} bumps (max)", 1.0)
    fig.colorbar(im, ax=[ax_one, ax_all], shrink=0.8)
    return fig


def figure_location_colors(room: Room, resolution: int = 101) -> Figure:
    """Figure 4 (a): the color of each location, used to color internal states."""
    fig = Figure(figsize=(3.5, 3.5))
    ax = fig.subplots()
    plot_location_colors(ax, room, resolution)
    ax.set_title("(4a) location color map", fontsize=9)
    return fig


def figure_external_maps(room: Room, rng: np.random.Generator, n_frames: int = 10) -> tuple[Figure, Figure]:
    """Figure 5 (a): one external map; (b): the external maps along a virtual walk."""
    fig_a = Figure(figsize=(3.5, 3.7))
    x, y = np.asarray(MAP_EXAMPLE) * room.half_size
    show_image(fig_a.subplots(), room.external_map([(x, y)])[0],
               f"(5a) external map, square at ({x:g}, {y:g})")

    positions, _ = random_destination_walk(room, rng, n_sequences=1, n_steps=n_frames - 1)
    maps = room.external_map(positions[0])
    n_cols = (n_frames + 1) // 2
    fig_b = Figure(figsize=(2.2 * n_cols, 5.0))
    for t, ax in enumerate(fig_b.subplots(2, n_cols).ravel()):
        x, y = positions[0, t]
        show_image(ax, maps[t], f"t={t} ({x:.1f}, {y:.1f})")
    fig_b.suptitle("(5b) external map sequence of a virtual walk (one unit per step)", fontsize=9)
    fig_b.tight_layout()
    return fig_a, fig_b


def figure_correspondence(room: Room) -> Figure:
    """Figure 6: external map (top) and vision (bottom) at the four correspondence locations."""
    pos = np.asarray(room.correspondence_positions)
    maps, views = room.external_map(pos), room.vision(pos)
    fig = Figure(figsize=(3.2 * len(pos), 4.2))
    grid = fig.add_gridspec(2, len(pos), height_ratios=(4, 1.2))
    for i, (x, y) in enumerate(pos):
        show_image(fig.add_subplot(grid[0, i]), maps[i], f"p = ({x:g}, {y:g})")
        show_image(fig.add_subplot(grid[1, i]), views[i])
    fig.suptitle("(6) correspondence pairs: external map (top) and vision (bottom)", fontsize=9)
    return fig


FIGURES = ("fig2bc_room.png", "fig2d_vision.png", "fig2e_hearing.png", "fig2f_touch.png",
           "fig4a_location_colors.png", "fig5a_external_map.png", "fig5b_map_sequence.png",
           "fig6_correspondence.png", "walk_models.png")


def seed_number(text: str) -> int:
    """--seed: a whole number >= 0 (what numpy's generators take), else argparse's one line."""
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"{text!r}: a whole number >= 0")
    return int(text)


def draw_world(room: Room, out_dir: Path, seed: int = 0) -> list[Path]:
    """Save every figure as PNG under out_dir; returns the paths. out_dir may be the user's
    folder: a file of the same name that cogmap did not write there is refused, not replaced."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CogmapError(f"--out {out_dir}: cannot make it ({err.strerror}); choose another "
                          f"with --out DIR") from None
    owned = OwnedFiles(out_dir, FIGURES)
    paths = [owned.claim(name) for name in FIGURES]   # all refused or claimed before any work
    owned.record()
    rng = np.random.default_rng(seed)
    map_a, map_b = figure_external_maps(room, rng)
    figures = [figure_room_and_walk(room, rng), figure_views(room), figure_hearing(room),
               figure_touch(room), figure_location_colors(room), map_a, map_b,
               figure_correspondence(room), figure_walk_models(room, seed)]
    for path, fig in zip(paths, figures):
        save_figure(path, fig, dpi=120)
    owned.commit()
    return paths


def load_room(name: str, config_dir: str | Path | None = None) -> Room:
    """The room of conf/room/<name>.yaml, or of <config_dir>/room/<name>.yaml (a room of the
    user's own), or of the room file `name` is the path of, as a run with room=<name> builds it."""
    if name.endswith((".yaml", ".yml")) or "/" in name:
        path = Path(name).expanduser()
        if not path.is_file():
            raise CogmapError(f"--room {name}: no such room file")
        name, config_dir = path.stem, path.parent.parent
        if path.parent.name != "room":
            raise CogmapError(f"--room {path}: a room file lies in a config directory's room/ "
                              f"folder (<dir>/room/{path.name}), as Hydra finds it")
    dirs = [CONF_DIR, *([Path(config_dir).expanduser().resolve()] if config_dir else [])]
    rooms = sorted({p.stem for d in dirs for p in (d / "room").glob("*.yaml")})
    if name not in rooms:
        raise CogmapError(f"--room {name}: unknown room; choose one of {', '.join(rooms)}"
                          + ("" if config_dir else " (a room of your own: --config-dir DIR)"))
    check_room_file([f"room={name}"], dirs)
    overrides = [f"room={name}"] + ([f"hydra.searchpath=[file://{dirs[1]}]"] if config_dir else [])
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=overrides)
    GlobalHydra.instance().clear()
    validate_room(cfg)
    return instantiate(cfg.room)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("outputs/world"), help="directory for the PNGs")
    parser.add_argument("--seed", type=seed_number, default=0, help="seed of the example walks")
    parser.add_argument("--room", default="paper",
                        help="the room: conf/room/<ROOM>.yaml, <DIR>/room/<ROOM>.yaml with "
                             "--config-dir DIR, or the path of a room file")
    parser.add_argument("--config-dir", default=None, help="a config directory of your own")
    args = parser.parse_args(argv)
    try:
        for path in draw_world(load_room(args.room, args.config_dir), args.out, args.seed):
            print(path)
    except CogmapError as err:
        parser.exit(2, f"cogmap: error: {err}\n")
    except OSError as err:   # a read-only disk, ...
        parser.exit(2, f"cogmap: error: cannot write the figures into {args.out} "
                       f"({err.strerror}); choose another with --out DIR\n")


if __name__ == "__main__":
    main()
