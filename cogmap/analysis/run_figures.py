"""Which states go into which figure: builds the report's figures from the runs shown (one per
ablation), with a caption each. A figure whose runs or stages are missing is left out and its
caption says why, so a partial run still gets a report."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from cogmap.analysis import figures
from cogmap.analysis.claims import get
from cogmap.analysis.figures import StatePanel
from cogmap.analysis.measures import imagined_positions, reference_space, reference_vision
from cogmap.analysis.rundir import Run
from cogmap.measures import place_fields
from cogmap.measures.around_walls import planned_path
from cogmap.measures.navigation import (PAPER_ERROR_MEAN, PAPER_ERROR_STD, baseline_paths,
                                       nearest_distance)

ORIENTED = ("ICs ordered and signed once, on the vision states, so that IC 1 follows x and IC 2 "
            "follows y (the paper inverts its first IC's axis for the same purpose)")


def panel(space, states: dict, title: str, pair=(0, 1)) -> StatePanel:
    points = space.project(states["h"])[..., list(pair)]
    return StatePanel(title, points, states["positions"],
                      f"IC {pair[0] + 1}" + (" (x-like)" if pair[0] == 0 else ""),
                      f"IC {pair[1] + 1}" + (" (y-like)" if pair[1] == 1 else ""))


def words(names: list[str]) -> str:
    """["vision", "hearing", "touch"] -> "vision, hearing and touch"."""
    return " and ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)


def figure4(run: Run) -> tuple[Figure | None, str]:
    space = reference_space(run, "vision")
    if space is None:
        return None, "Figure 4: not run (no pretrain states)."
    # vision and every modality learnt on its LSTM (the paper's hearing and touch); the map's
    # states are Figure 8's
    shown = [m for m in run.modalities if m != "map"]
    panels = [panel(space, s, f"({chr(ord('b') + i)}) {m}")
              for i, m in enumerate(shown) if (s := run.modality(m)) is not None]
    others = [m for m in shown if m != "vision"]
    missing = [m for m in others if run.modality(m) is None]
    fig = figures.figure_states(run.room, panels, "Figure 4: internal states in the vision ICA space")
    projected = (f"; {words(others)} {'is' if len(others) == 1 else 'are'} projected into "
                 "that same space") if others else ""
    return fig, (f"Figure 4. (a) location color map; (b-{chr(ord('a') + len(shown))}) held-out "
                 f"internal states h_t of {words(shown)} (all steps, masked as in training), "
                 f"each point colored by the robot's position, in the 2 components of FastICA "
                 f"fitted on the vision states{projected}. {ORIENTED}."
                 + (f" Not run: {', '.join(missing)}." if missing else "")
                 + f" Run {run.name} (ablation {run.ablation}, seed {run.seed}).")


def figure8(shown: dict[str, Run]) -> tuple[Figure | None, str]:
    panels, room, used = [], None, []
    full = shown.get("none")
    if full is not None and full.modality("map") is not None:
        ref = reference_vision(full, "map")
        panels.append(panel(reference_space(full, "map"), ref, "vision, for comparison (Fig. 4 b)"))
    for letter, ablation, label in (("a", "none", "with L_corr"), ("b", "no_corr", "without L_corr")):
        run = shown.get(ablation)
        states = run.modality("map") if run is not None else None
        if states is None:
            continue
        panels.append(panel(reference_space(run, "map"), states, f"({letter}) map, {label}"))
        room = run.room
        used.append(f"({letter}) {run.name} seed {run.seed}")
    if not used:
        return None, "Figure 8: not run (no map stage of a none or no_corr run)."
    fig = figures.figure_states(room, panels, "Figure 8: map states in the vision ICA space",
                                color_map="location color map (Fig. 4 a)")
    missing = [lbl for ab, lbl in (("none", "(a) with L_corr"), ("no_corr", "(b) without L_corr"))
               if shown.get(ab) is None or shown[ab].modality("map") is None]
    return fig, ("Figure 8. Internal states h_t^map of the external-map prediction, projected into "
                 "the 2-IC space fitted on the same run's vision states, colored by the gray "
                 f"square's position; each map panel in its own run's vision space. {ORIENTED}. "
                 "First panel: the full model's vision states, for comparison (Figure 4 (b)). "
                 + (f"Not run: {', '.join(missing)}. " if missing else "")
                 + f"Runs: {'; '.join(used)}.")


def figure9(run: Run | None) -> tuple[Figure | None, str]:
    states = run.modality("map") if run is not None else None
    if states is None:
        return None, "Figure 9: not run (needs a run with ablation=random_lstm)."
    space = reference_space(run, "map", n_components=4)
    fig = figures.figure_states(run.room, [panel(space, states, "(a) IC 1 vs IC 2", (0, 1)),
                                           panel(space, states, "(b) IC 3 vs IC 4", (2, 3))],
                                "Figure 9: map states, LSTM not pretrained on vision",
                                color_map="location color map (Fig. 4 a)", share=False)
    return fig, ("Figure 9. Map states of the random_lstm run (shared LSTM re-initialised and "
                 "trained with the map parts), in 4 components of FastICA fitted on that run's "
                 "vision states (through its map-trained LSTM); ICs 1-2 oriented to x, y as "
                 f"above, ICs 3-4 unordered. Run {run.name}, seed {run.seed}.")


def figure11(run: Run | None, endpoints: dict | None, trials: int = 5,
             nav: dict | None = None) -> tuple[Figure | None, str]:
    """nav: the trials drawn (nav_path, nav_goal, nav_h as in navigate/states.npz), by default
    the run's held-out ones; endpoints: their h_start and h_goal."""
    if nav is None:
        nav = run.states("navigate") if run is not None else None
    space = reference_space(run, "map") if nav is not None else None
    if nav is None or space is None:
        return None, "Figure 11: not run (no navigate stage)."
    ref = reference_vision(run, "map")
    project = space.project
    fig = figures.figure_navigation(
        run.room, nav["nav_path"], nav["nav_goal"], project(nav["nav_h"]),
        project(endpoints["h_start"]) if endpoints else None,
        project(endpoints["h_goal"]) if endpoints else None,
        StatePanel("vision", project(ref["h"]), ref["positions"]), trials)
    return fig, (f"Figure 11. The first {trials} held-out trials. (a) The robot's path in the "
                 "room executing the motions Gen^nav generated by internal simulation (circle: "
                 "start, square: after 30 steps, star: goal). (b) The same trials' internal "
                 "states h_0..h_30 in the vision 2-IC space (h_0 from the start vision), the "
                 "goal state h_goal from the goal map (star); faint: the vision states colored "
                 f"by location. Run {run.name}, seed {run.seed}."
                 + ("" if endpoints else " Start and goal states could not be computed."))


def prediction_figure(modality: str, s: dict | None, name: str,
                      walks: str = "held-out") -> tuple[Figure | None, str]:
    """Actual and predicted inputs along the first of the walks whose states are `s` (actual,
    predicted (T, *shape) and keep (N, T), as states_of gives them), of run `name`."""
    if s is None or "actual" not in s:
        why = "not run" if s is None else f"not saved (states.npz has no {modality}_actual)"
        return None, f"Predictions of {modality}: {why}."
    title = f"{modality}: actual vs predicted x_(t+1), first {walks} sequence"
    draw = figures.figure_prediction_images if s["actual"].ndim == 4 else figures.figure_prediction_signals
    given = s["keep"][0] if "keep" in s else None  # the example is the first sequence
    return (draw(s["actual"], s["predicted"], title, given),
            f"Prediction example, {modality}: actual and predicted next inputs along the first "
            "held-out sequence (inputs masked as in training, so most predictions come "
            f"from the internal state alone). Run {name}.")


def prediction_figures(run: Run) -> dict[str, tuple[Figure | None, str]]:
    return {f"predictions_{m}": prediction_figure(m, run.modality(m), run.name)
            for m in run.modalities}


def navigation_histogram(run: Run | None) -> tuple[Figure | None, str]:
    nav = run.states("navigate") if run is not None else None
    if nav is None:
        return None, "Navigation error histogram: not run."
    return (figures.figure_error_histogram(nav["nav_error"], PAPER_ERROR_MEAN, PAPER_ERROR_STD),
            f"Final distance to the goal of the {len(nav['nav_error'])} held-out navigation "
            f"trials; shaded: the paper's {PAPER_ERROR_MEAN} ± {PAPER_ERROR_STD}. Run {run.name}.")


RATE_MAP_UNITS = 16   # the units a report's rate-map figure shows


def rate_map_figure(run: Run, modality: str) -> tuple[Figure | None, str]:
    """The rate maps of the modality's most spatially informative units, from the held-out
    walks' states the run saved (test split): a unit's mean activity over the room."""
    states = run.modality(modality)
    if states is None:
        return None, f"Rate maps of {modality}'s states: not run."
    half = run.room.half_size
    maps, occupancy = place_fields.rate_maps(states["h"], states["positions"], 20, half)
    stats = place_fields.tuning_statistics(states["h"], states["positions"], 20, half)
    return (figures.figure_rate_maps(run.room, maps, occupancy, place_fields.extent(half),
                                     RATE_MAP_UNITS, f"{modality}: the {RATE_MAP_UNITS} most "
                                     f"spatially informative units (20 x 20 bins)"),
            f"Rate maps of the shared LSTM's units along {modality}'s held-out walks (test split, "
            f"masked as in training): each unit's mean h over the room, the most informative "
            f"first. Units more informative than 95 % of their own time-shuffles: "
            f"{stats['share_tuned']:.0%}; with a place field: {stats['share_with_field']:.0%} "
            f"({stats['shuffle_share_with_field']:.0%} shuffled). Run {run.name}.")


def around_walls(run: Run, trials: int = 5) -> tuple[Figure | None, str]:
    nav = run.states("navigate")
    if nav is None:
        return None, "Navigation round the walls: not run."
    path, goal = nav["nav_path"], nav["nav_goal"]
    blocked = ~run.room.in_sight(path[:, 0], goal)
    if not blocked.any():
        return None, "Navigation round the walls: no test pair's straight line meets a wall."
    start, goal = path[blocked, 0], goal[blocked]
    panels = {"(a) Gen^nav, executed in the room": path[blocked],
              "(b) straight to the goal": baseline_paths(run.room, start, goal,
                                                         path.shape[1] - 1)["straight_line"]}
    imagined = imagined_positions(run)
    if imagined is not None:
        panels["(c) imagined: h_t read by vision's probe"] = np.concatenate(
            [start[:, None], imagined[blocked]], axis=1)
    if "nav_motions" in nav:
        panels["(d) planned: the motions, no inner walls"] = planned_path(
            run.room, start, nav["nav_motions"][blocked])
    if "nav_route_path" in nav:
        panels["(e) Gen^nav along the map's route"] = nav["nav_route_path"][blocked]
    if "nav_imagined_route_path" in nav:
        panels["(f) Gen^nav along the imagined route"] = nav["nav_imagined_route_path"][blocked]
    return (figures.figure_around_walls(run.room, panels, goal, trials),
            f"The first {min(trials, len(goal))} of the {len(goal)} test pairs whose straight "
            "line meets a wall (circle: start, square: after T_nav steps, star: goal): (a) the "
            "robot executing Gen^nav's motions, (b) the straight-line controller on the same "
            "pairs, which the wall stops; (c) the path internal simulation imagined (the "
            "simulated states read as positions by vision's probe); (d) Gen^nav's motions "
            "walked with nothing in the way. A plan in (c, d) through the wall is a navigator "
            "that does not know the wall. (e) Gen^nav leg by leg along the route read off the "
            "map's drawing, (f) along the route planned by internal simulation, chains of "
            f"imagined legs between the map's places (where the run has them). Run {run.name}, seed {run.seed}.")


def error_by_corr_distance(run: Run | None, analysis: dict) -> tuple[Figure | None, str]:
    nav = run.states("navigate") if run is not None else None
    places = run.correspondence_places() if run is not None else None
    binned = get(analysis, "navigation", "by_corr_distance")
    if nav is None or places is None or not len(places) or not binned:
        return None, "Navigation error against the correspondence places: not run."
    distances = nearest_distance(nav["nav_goal"], places)
    return (figures.figure_error_by_corr_distance(distances, nav["nav_error"], binned, places,
                                                  run.room, nav["nav_goal"]),
            f"Final error of the {len(distances)} test navigation trials against the distance "
            f"from each goal to the nearest of the {len(places)} correspondence places that "
            f"L_corr was told (the paper: 4). A map that is read leaves the error flat; goal "
            f"states interpolated between labelled places make it rise. Run {run.name}.")


def error_vs_steps(analysis: dict) -> tuple[Figure | None, str]:
    curves = {m: a["error_by_steps_since_input"] for m, a in analysis["modalities"].items()
              if a is not None and "error_by_steps_since_input" in a}
    if not curves:
        ran = any(a is not None for a in analysis["modalities"].values())
        return None, ("Probe error vs steps since input: "
                      + ("not saved (states.npz has no keep mask)." if ran else "not run."))
    return (figures.figure_error_vs_steps(curves),
            "Position probe error (fitted on half the held-out sequences, scored on the other "
            "half) against the steps since the robot last received that modality's input.")


def lead(shown: dict[str, Run]) -> str:
    """The ablation whose run speaks for the full model: "none", else the first one shown."""
    return "none" if "none" in shown else next(iter(shown))


def all_figures(shown: dict[str, Run], analyses: dict[str, dict],
                endpoints: dict[str, dict | None]) -> dict[str, tuple[Figure | None, str]]:
    """shown: one run per ablation; the lead run speaks for Figures 4, 11 and the examples."""
    key = lead(shown)
    main = shown[key]
    return {"fig4_ica_modalities": figure4(main),
            "fig8_map_states": figure8(shown),
            "fig9_random_lstm": figure9(shown.get("random_lstm")),
            "fig11_navigation": figure11(main, endpoints.get(key)),
            "navigation_error_histogram": navigation_histogram(main),
            "navigation_error_by_corr_distance": error_by_corr_distance(main, analyses[key]),
            **({"navigation_around_walls": around_walls(main)}
               if len(main.room.inner_segments) else {}),
            "probe_error_vs_steps": error_vs_steps(analyses[key]),
            "rate_maps_vision": rate_map_figure(main, "vision"),
            "rate_maps_map": rate_map_figure(main, "map"),
            **prediction_figures(main)}
