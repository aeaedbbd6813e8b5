"""The paper's figures from a run's states: internal states in the ICA space (Figures 4, 8, 9),
navigation (Figure 11), prediction examples, and the navigation error histogram.

Every function returns a matplotlib Figure (Agg, no pyplot state); callers save it as PNG and
log it to TensorBoard. The ICA projections are done by the caller (cogmap.analysis.ica), so a
panel here is only points, their positions (for the location colors) and labels."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from cogmap.analysis.plotting import plot_location_colors, plot_room, plot_walls, show_image
from cogmap.measures.place_fields import spatial_information
from cogmap.measures.probe import flat
from cogmap.sim import Room, location_colors

PANEL_SIZE = 3.4  # inches per panel


@dataclass
class StatePanel:
    """One scatter of internal states: points (…, 2) in two components, colored by position."""
    title: str
    points: np.ndarray
    positions: np.ndarray
    xlabel: str = "IC 1 (x-like)"
    ylabel: str = "IC 2 (y-like)"


def plot_states(ax: Axes, room: Room, panel: StatePanel) -> None:
    ax.scatter(*flat(panel.points).T, c=location_colors(room, flat(panel.positions)), s=2,
               linewidths=0, rasterized=True)
    ax.set_title(panel.title, fontsize=9)
    ax.set_xlabel(panel.xlabel, fontsize=8)
    ax.set_ylabel(panel.ylabel, fontsize=8)
    ax.tick_params(labelsize=7)


def figure_states(room: Room, panels: list[StatePanel], title: str,
                  color_map: str | None = "(a) location color map", share: bool = True) -> Figure:
    """Figures 4, 8 and 9: the location color map (titled color_map; None leaves it out), then
    one scatter per panel. share: the panels are one space, so they get the same axis limits
    (a modality squeezed into a corner of the vision space shows as such)."""
    n = len(panels) + (color_map is not None)
    fig = Figure(figsize=(PANEL_SIZE * n, PANEL_SIZE + 0.6), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(1, n)))
    if color_map is not None:
        plot_location_colors(axes[0], room)
        axes[0].set_title(color_map, fontsize=9)
        axes = axes[1:]
    for ax, panel in zip(axes, panels):
        plot_states(ax, room, panel)
    if share and len(axes) > 1:
        for get, put in (("get_xlim", "set_xlim"), ("get_ylim", "set_ylim")):
            limits = np.array([getattr(ax, get)() for ax in axes])
            for ax in axes:
                getattr(ax, put)(limits[:, 0].min(), limits[:, 1].max())
    fig.suptitle(title, fontsize=10)
    return fig


def figure_navigation(room: Room, path: np.ndarray, goal: np.ndarray, h_ics: np.ndarray,
                      start_ics: np.ndarray | None, goal_ics: np.ndarray | None,
                      background: StatePanel | None = None, trials: int = 5) -> Figure:
    """Figure 11: (a) the robot's executed paths (circle: start, square: end) towards the goals
    (stars) in the room; (b) the internal states of the same trials in the ICA space, from the
    start state through the 30 simulated steps, with the goal state (star) from the goal map."""
    fig = Figure(figsize=(2 * PANEL_SIZE + 1, PANEL_SIZE + 0.6), layout="constrained")
    ax_room, ax_ics = fig.subplots(1, 2)
    plot_room(ax_room, room)
    if background is not None:
        ax_ics.scatter(*flat(background.points).T, s=1, linewidths=0, alpha=0.25,
                       c=location_colors(room, flat(background.positions)), rasterized=True)
    colors = [f"C{k}" for k in range(trials)]
    for k, color in zip(range(min(trials, len(path))), colors):
        ax_room.plot(*path[k].T, "-", color=color, linewidth=1)
        ax_room.plot(*path[k, 0], "o", color=color, markersize=5)
        ax_room.plot(*path[k, -1], "s", color=color, markersize=5)
        ax_room.plot(*goal[k], "*", color=color, markersize=13, markeredgecolor="k")
        trace = h_ics[k] if start_ics is None else np.vstack([start_ics[k], h_ics[k]])
        ax_ics.plot(*trace.T, "-", color=color, linewidth=1)
        ax_ics.plot(*trace[0], "o", color=color, markersize=5)
        ax_ics.plot(*trace[-1], "s", color=color, markersize=5)
        if goal_ics is not None:
            ax_ics.plot(*goal_ics[k], "*", color=color, markersize=13, markeredgecolor="k")
    ax_room.set_title("(a) robot paths in the room (star: goal)", fontsize=9)
    ax_ics.set_title("(b) internal states in the vision ICA space"
                     + ("" if goal_ics is not None else " (goal states unavailable)"), fontsize=9)
    ax_ics.set_xlabel("IC 1 (x-like)", fontsize=8)
    ax_ics.set_ylabel("IC 2 (y-like)", fontsize=8)
    fig.suptitle("Figure 11: navigation by reading the map", fontsize=10)
    return fig


def figure_around_walls(room: Room, paths: dict[str, np.ndarray], goal: np.ndarray,
                        trials: int = 5) -> Figure:
    """The first trials whose straight line meets a wall, one panel per controller (title ->
    paths (N, T + 1, 2), the same pairs): each path (circle: start, square: end) and its goal
    (star) in the room with its walls."""
    fig = Figure(figsize=(PANEL_SIZE * len(paths), PANEL_SIZE + 0.6), layout="constrained")
    for ax, (title, path) in zip(np.atleast_1d(fig.subplots(1, len(paths))), paths.items()):
        plot_room(ax, room)
        for k in range(min(trials, len(path))):
            ax.plot(*path[k].T, "-", color=f"C{k}", linewidth=1)
            ax.plot(*path[k, 0], "o", color=f"C{k}", markersize=5)
            ax.plot(*path[k, -1], "s", color=f"C{k}", markersize=5)
            ax.plot(*goal[k], "*", color=f"C{k}", markersize=13, markeredgecolor="k")
        ax.set_title(title, fontsize=9)
    fig.suptitle("Navigation round the walls: pairs whose straight line meets a wall", fontsize=10)
    return fig


def figure_prediction_images(actual: np.ndarray, predicted: np.ndarray, title: str,
                             given: np.ndarray | None = None, frames: int = 6) -> Figure:
    """Vision or map: actual and predicted frames x_{t+1} at evenly spaced t of the first
    held-out sequence; given (T,) marks the steps whose input x_t reached the LSTM. Wide
    panoramas (vision) stack the steps as rows; square maps lay them out as columns."""
    steps = np.linspace(0, len(actual) - 1, frames).round().astype(int)
    aspect = actual.shape[-1] / actual.shape[-2]
    wide = aspect >= 2
    size = (2 * 1.0 * aspect + 0.6, frames * 1.0 + 0.6) if wide else (frames * 1.6, 2 * 1.6 + 0.9)
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(frames, 2) if wide else fig.subplots(2, frames).T
    for k, t in enumerate(steps):
        note = "\n(x_t given)" if given is not None and given[t] else ""
        show_image(axes[k, 0], np.clip(actual[t], 0, 1), f"actual, t+1 = {t + 1}{note}")
        show_image(axes[k, 1], np.clip(predicted[t], 0, 1), "predicted")
    fig.suptitle(title, fontsize=10)
    return fig


def figure_prediction_signals(actual: np.ndarray, predicted: np.ndarray, title: str,
                              given: np.ndarray | None = None) -> Figure:
    """Hearing or touch along the first held-out sequence: a few channels (hearing's 4 sources)
    as lines, actual solid and predicted dashed; many (touch's 16 bumps) as time × channel
    heatmaps, actual left and predicted right. given (T,): steps whose input x_t reached the
    LSTM, marked by gray vertical lines at t+1."""
    t = np.arange(1, len(actual) + 1)
    marks = t[np.asarray(given, bool)] if given is not None else []
    if actual.shape[1] <= 4:
        fig = Figure(figsize=(7, 3.2), layout="constrained")
        ax = fig.subplots()
        for c in range(actual.shape[1]):
            ax.plot(t, actual[:, c], "-", color=f"C{c}", label=f"channel {c} actual")
            ax.plot(t, predicted[:, c], "--", color=f"C{c}", label=f"channel {c} predicted")
        for m in marks:
            ax.axvline(m, color="0.6", linewidth=0.8, zorder=0)
        ax.set_xlabel("step t+1 (gray: x_t given)", fontsize=8)
        ax.set_ylabel("intensity", fontsize=8)
        ax.legend(fontsize=6, ncol=2)
    else:
        fig = Figure(figsize=(8, 1.5 + 0.12 * actual.shape[1]), layout="constrained")
        axes = fig.subplots(1, 2, sharey=True)
        for ax, values, name in zip(axes, (actual, predicted), ("actual", "predicted")):
            im = ax.imshow(values.T, aspect="auto", interpolation="nearest", cmap="viridis",
                           vmin=0.0, vmax=1.0, origin="lower",
                           extent=(0.5, len(values) + 0.5, -0.5, values.shape[1] - 0.5))
            for m in marks:
                ax.axvline(m, color="w", linewidth=0.8, linestyle=":")
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("step t+1 (dotted: x_t given)", fontsize=8)
        axes[0].set_ylabel("channel", fontsize=8)
        fig.colorbar(im, ax=list(axes), shrink=0.8)
    fig.suptitle(title, fontsize=10)
    return fig


def figure_error_histogram(errors: np.ndarray, paper_mean: float, paper_std: float,
                           bin_width: float = 0.5) -> Figure:
    """Final distance to the goal over the held-out trials, with the paper's mean ± std."""
    fig = Figure(figsize=(5, 3.4), layout="constrained")
    ax = fig.subplots()
    top = max(bin_width, float(np.max(errors)) + bin_width)
    ax.hist(errors, bins=np.arange(0.0, top + bin_width, bin_width), color="C0", edgecolor="k")
    ax.axvline(np.mean(errors), color="k", linestyle="-",
               label=f"this run {np.mean(errors):.2f} ± {np.std(errors):.2f}")
    ax.axvspan(paper_mean - paper_std, paper_mean + paper_std, color="C3", alpha=0.15)
    ax.axvline(paper_mean, color="C3", linestyle="--", label=f"paper {paper_mean} ± {paper_std}")
    ax.set_xlabel("final distance to goal (room units)")
    ax.set_ylabel("trials")
    ax.legend(fontsize=8)
    ax.set_title("Navigation error after T_nav steps", fontsize=10)
    return fig


def figure_error_by_corr_distance(distances: np.ndarray, errors: np.ndarray, binned: dict,
                                  places: np.ndarray, room: Room, goals: np.ndarray) -> Figure:
    """(a) each trial's final error against its goal's distance to the nearest correspondence
    place, with the binned means; (b) where the places and the goals lie, each goal colored by
    its trial's error."""
    fig = Figure(figsize=(9, 3.6), layout="constrained")
    ax, where = fig.subplots(1, 2, width_ratios=[1.4, 1])
    ax.scatter(distances, errors, s=5, color="C0", alpha=0.4, label="trials")
    mids = [(b["from"] + b["to"]) / 2 for b in binned["bins"]]
    ax.errorbar(mids, [b["error_mean"] for b in binned["bins"]],
                yerr=[b["error_sem"] for b in binned["bins"]], color="k", marker="o",
                label="mean per unit of distance (± standard error)")
    ax.set_xlabel("goal's distance to the nearest correspondence place (room units)")
    ax.set_ylabel("final distance to goal (room units)")
    ax.set_title("(a) navigation error against the labelled places", fontsize=10)
    ax.legend(fontsize=8)
    plot_room(where, room)
    dots = where.scatter(goals[:, 0], goals[:, 1], c=errors, s=6, cmap="viridis", zorder=3)
    where.scatter(places[:, 0], places[:, 1], marker="x", color="C3", s=30,
                  label=f"{len(places)} correspondence places")
    fig.colorbar(dots, ax=where, label="final error")
    where.legend(fontsize=7, loc="upper right")
    where.set_title("(b) goals, colored by their error", fontsize=10)
    return fig


def figure_error_vs_steps(curves: dict[str, dict]) -> Figure:
    """Position probe error against steps since the last unmasked input, one line per modality
    (curves from error_by_steps_since_input): how long the states keep track without sensation."""
    bins = sorted({(lo, hi) for c in curves.values() for lo, hi in zip(c["from_step"], c["to_step"])})
    where = {b: k for k, b in enumerate(bins)}
    fig = Figure(figsize=(6, 3.6), layout="constrained")
    ax = fig.subplots()
    for name, c in curves.items():
        ax.plot([where[b] for b in zip(c["from_step"], c["to_step"])], c["error"], "o-", label=name)
    ax.set_xticks(range(len(bins)), [str(lo) if hi == lo + 1 else f"{lo}–{hi - 1}" for lo, hi in bins])
    ax.set_xlabel("steps since the last unmasked input")
    ax.set_ylabel("probe error (room units)")
    ax.legend(fontsize=8)
    ax.set_title("Position read-out without sensation", fontsize=10)
    return fig


def figure_rate_maps(room: Room, maps: np.ndarray, occupancy: np.ndarray, extent, units,
                     title: str, columns: int | None = None) -> Figure:
    """A grid of rate maps (U, bins, bins), [unit, y, x]: of the `units` most spatially
    informative (an int), or of the units given (indices), the most informative first, each
    titled with its unit and bits. Each map has its own colour scale, its lowest to its highest
    bin (the tuning's shape, not its amplitude: the title gives the information); unvisited
    bins blank."""
    info = np.atleast_1d(spatial_information(maps, occupancy))
    if isinstance(units, (int, np.integer)):
        shown = np.argsort(-info, kind="stable")[:units]
    else:
        chosen = np.asarray(units, int)
        shown = chosen[np.argsort(-info[chosen], kind="stable")]
    columns = columns or math.ceil(math.sqrt(len(shown)))
    rows = math.ceil(len(shown) / columns)
    fig = Figure(figsize=(max(1.7 * columns, 4.0), 1.8 * rows + 0.4), layout="constrained")
    for k, unit in enumerate(shown):
        ax = fig.add_subplot(rows, columns, k + 1)
        ax.imshow(maps[unit], origin="lower", extent=extent, cmap="viridis",
                  interpolation="nearest")
        plot_walls(ax, room)
        ax.set_title(f"unit {unit}: {info[unit]:.2f} bits", fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title, fontsize=8)
    return fig
