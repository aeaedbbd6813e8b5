"""Every number of the report for one run: per-modality probes with their controls, how
two-dimensional the states are, cross-modal alignment, and navigation. Missing stages give
None, so a partial run is measured as far as it got.

The reference space of a modality is the vision states of the same network: pretrain's for
vision and every modality learnt after it (the LSTM is frozen after pretraining), the map stage's own vision
states for map (the same LSTM, except with ablation=random_lstm, where it was retrained)."""
from __future__ import annotations

import logging

import numpy as np
from omegaconf import OmegaConf

from cogmap.analysis.dimensionality import participation_ratio
from cogmap.analysis.ica import ICASpace, fit_ica
from cogmap.analysis.labels import option_label
from cogmap.analysis.network import navigation_endpoint_states, untrained_vision_states
from cogmap.analysis.rundir import Run
from cogmap.measures import navigation
from cogmap.measures.around_walls import around_walls
from cogmap.measures.probe import (cross_probe, error_by_steps_since_input, fit_probe, halves,
                                   score_probe, shuffled_probe, split_probe)

log = logging.getLogger("cogmap")


def reference_vision(run: Run, modality: str) -> dict | None:
    """The vision states a modality is compared with (see module docstring)."""
    if modality == "map":
        states = run.states("map")
        if states is not None and "vision_h" in states:
            return {"h": states["vision_h"], "positions": states["vision_positions"]}
    return run.modality("vision")


def reference_space(run: Run, modality: str, n_components: int = 2) -> ICASpace | None:
    ref = reference_vision(run, modality)
    return None if ref is None else fit_ica(ref["h"], ref["positions"], n_components, run.seed)


def measure_modality(run: Run, modality: str) -> dict | None:
    s = run.modality(modality)
    if s is None:
        return None
    h, pos = s["h"], s["positions"]
    out = {"probe": split_probe(h, pos),
           "shuffled_probe": shuffled_probe(h, pos, run.seed),
           "participation_ratio": participation_ratio(h),
           # its own ICA: is there a 2-D sheet at all, wherever it lies
           "own_ica_axes": _axes(fit_ica(h, pos, 2, run.seed))}
    if "keep" in s:
        out["error_by_steps_since_input"] = error_by_steps_since_input(h, pos, s["keep"])
    space = reference_space(run, modality)
    if space is not None and modality != "vision":
        # in the vision space, oriented on vision: does it lie where vision's states do
        out["vision_ica_axes"] = space.axis_correlations(h, pos)
        ref = reference_vision(run, modality)
        out["vision_probe"] = cross_probe(ref["h"], ref["positions"], h, pos)
    return out


def _axes(space: ICASpace) -> dict:
    return {"corr_x": space.axes["corr_x"], "corr_y": space.axes["corr_y"],
            "converged": space.converged}


def measure_untrained(run: Run) -> dict | None:
    """The vision probe on a freshly initialised network: the score without learning."""
    try:
        states = untrained_vision_states(run)
    except Exception as err:  # a control must not sink the report; say why it is missing
        return {"unavailable": f"{type(err).__name__}: {err}"}
    if states is None:
        return {"unavailable": "no pretrain/config.yaml to rebuild the network from"}
    return {"probe": split_probe(states["h"], states["positions"]),
            "participation_ratio": participation_ratio(states["h"])}


STEERING_KEYS = ("nav_loss", "steered_nav_loss", "steered_error_mean", "steered_error_std")


def measure_navigation(run: Run, endpoints: dict | None) -> dict | None:
    s = run.states("navigate")
    if s is None:
        return None
    e = endpoints or {}
    places = run.correspondence_places()   # none told: ablation no_corr
    told = places is not None and len(places) > 0
    out = {**navigation.navigation_stats(s["nav_error"]),
           "histogram": navigation.error_histogram(s["nav_error"]),
           "by_corr_distance": None if not told else navigation.error_by_distance(
               s["nav_error"], navigation.nearest_distance(s["nav_goal"], places)),
           **navigation.approach(s["nav_path"], s["nav_goal"], s["nav_h"], e.get("h_start"),
                                 e.get("h_goal"))}
    out["goal_source"] = e.get("goal_source", "map")
    out["goal_route"] = e.get("goal_route", "held")
    out["start_feed_steps"] = e.get("start_feed_steps", 1)
    out["start_settle_steps"] = e.get("start_settle_steps", 0)
    out["baselines"] = navigation.navigation_baselines(
        run.room, s["nav_path"][:, 0], s["nav_goal"], s["nav_path"].shape[1] - 1)
    probe = vision_probe(run)
    routes = {name: (s[f"nav_{name}_path"], s[f"nav_{name}_waypoints"])
              for name in ("route", "imagined_route") if f"nav_{name}_path" in s}
    walls = around_walls(run.room, s["nav_path"], s["nav_goal"], s.get("nav_motions"),
                         imagined_positions(run, probe), routes)
    if walls is not None:  # a room with inner walls or obstacles
        out["around_walls"] = walls
    taught = run.metrics("walls") if "walls" in run.stages else None
    if taught:   # the walls stage's pushes into a wall in the dark (cogmap.measures.pushes)
        out["pushes"] = {when: {k: taught[f"{prefix}push_{k}"] for k in
                                ("pushes", "at_wall", "through_wall", "robot_to_through_wall", "open")}
                         for when, prefix in (("taught", ""), ("untaught", "untaught_"))}
    stage = run.metrics("navigate") or {}
    out.update({k: stage[k] for k in STEERING_KEYS if k in stage})
    if endpoints and probe is not None:
        # Where the vision probe puts the states navigation starts from and steers to: a goal
        # state that does not encode its goal cannot lead the robot there.
        out["start_state_readout"] = score_probe(probe, e["h_start"], s["nav_path"][:, 0])
        out["goal_state_readout"] = score_probe(probe, e["h_goal"], s["nav_goal"])
    return out


def vision_probe(run: Run):
    """The position probe fitted on the first half of the vision states the map is compared
    with (the half cross_probe fits on); None without them."""
    ref = reference_vision(run, "map")
    if ref is None:
        return None
    fit, _ = halves(len(ref["h"]))
    return fit_probe(ref["h"][fit], ref["positions"][fit])


def imagined_positions(run: Run, probe=None) -> np.ndarray | None:
    """Where vision's probe puts navigation's simulated states h_1 .. h_T: (N, T, 2), the path
    internal simulation imagines; None without a navigate stage or vision states."""
    nav = run.states("navigate")
    probe = probe if probe is not None else vision_probe(run)
    if nav is None or probe is None:
        return None
    h = nav["nav_h"]
    return probe.predict(h.reshape(-1, h.shape[-1])).reshape(*h.shape[:2], 2)


def nav_endpoints(run: Run) -> dict | None:
    try:
        return navigation_endpoint_states(run)
    except Exception as err:  # Figure 11 (b) and one ratio go without goal states
        log.warning("navigation start/goal states not computed: %s: %s", type(err).__name__, err)
        return None


def analyse_run(run: Run, endpoints: dict | None = None, controls: bool = True) -> dict:
    """All numbers of one run, JSON-ready. endpoints: the navigation trials' start and goal
    states (nav_endpoints(run)), without which the state-distance ratio is left out;
    controls=False skips the untrained network."""
    vision = measure_modality(run, "vision") if "vision" in run.modalities else None
    if vision is not None and controls:
        vision["untrained"] = measure_untrained(run)
    return {
        "run": {"path": str(run.path), "name": run.name, "ablation": run.ablation, "seed": run.seed,
                "schedule": run.schedule, "diagnostic": option_label(OmegaConf.select(run.config, "diagnostic"),
                                           "diagnostic", "none")},
        "stages": {s: ("done" if run.done(s) else "not run") for s in run.stages},
        "corr_places": None if (places := run.correspondence_places()) is None else len(places),
        "metrics": {s: run.metrics(s) for s in run.stages},
        "modalities": {m: vision if m == "vision" else measure_modality(run, m)
                       for m in run.modalities},
        "navigation": measure_navigation(run, endpoints),
    }
