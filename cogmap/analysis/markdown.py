"""Markdown pieces of the report: tables of the measured numbers, laid out for reading."""
from __future__ import annotations

import numpy as np

from cogmap.analysis.claims import get
from cogmap.analysis.rundir import MODALITIES

# (row label, path into a modality's measures)
MODALITY_ROWS = [
    ("probe R²", ("probe", "r2")),
    ("probe error (units)", ("probe", "error")),
    ("control: shuffled positions, R²", ("shuffled_probe", "r2")),
    ("control: untrained network, R²", ("untrained", "probe", "r2")),
    ("participation ratio of h_t", ("participation_ratio",)),
    ("own 2-IC ICA, |r| with x", ("own_ica_axes", "corr_x")),
    ("own 2-IC ICA, |r| with y", ("own_ica_axes", "corr_y")),
    ("in vision ICA space, r with x", ("vision_ica_axes", "corr_x")),
    ("in vision ICA space, r with y", ("vision_ica_axes", "corr_y")),
    ("vision-fitted probe, R²", ("vision_probe", "r2")),
    ("vision-fitted probe, error (units)", ("vision_probe", "error")),
]



def modalities_of(analyses: list[dict]) -> list[str]:
    """The modalities the runs measured, in the runs' order (each run lists its own); the
    paper's where there are no runs."""
    return list(dict.fromkeys(m for a in analyses for m in a["modalities"])) or list(MODALITIES)


def aggregate_rows(modalities: list[str]) -> list[tuple[str, tuple]]:
    """(row label, path into an analyse_run dict) for the sweep's aggregate table."""
    return [*[(f"{m}: {label}", ("modalities", m, *keys)) for m in modalities
              for label, keys in MODALITY_ROWS
              if not (m == "vision" and keys[0] in ("vision_ica_axes", "vision_probe"))
              and not (m != "vision" and keys[0] == "untrained")],
            *NAVIGATION_ROWS]


NAVIGATION_ROWS = [
    ("navigation: mean error (units)", ("navigation", "error_mean")),
    ("navigation: std of error", ("navigation", "error_std")),
    ("navigation: share within 2 units", ("navigation", "within_2")),
    ("navigation: h_T/h_0 distance to h_goal", ("navigation", "state_distance_ratio")),
    ("navigation: goal read from h_goal, error", ("navigation", "goal_state_readout", "error")),
]


def fmt(x) -> str:
    return "—" if x is None else f"{x:.3f}" if abs(x) < 100 else f"{x:.3g}"


def sig(x) -> str:
    """Three significant digits, for small numbers such as per-pixel errors."""
    return "—" if x is None else f"{x:.3g}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines)


def modality_table(analysis: dict) -> str:
    mods = analysis["modalities"]
    header = ["", *(m if mods.get(m) is not None else f"{m} (not run)" for m in mods)]
    rows = [[label, *(fmt(get(mods.get(m), *keys)) for m in mods)]
            for label, keys in MODALITY_ROWS]
    text = table(header, rows)
    missing = get(mods, "vision", "untrained", "unavailable")
    return text + (f"\n\nUntrained-network control unavailable: {missing}." if missing else "")


def steps_table(analysis: dict) -> str:
    curves = {m: get(analysis["modalities"], m, "error_by_steps_since_input")
              for m in analysis["modalities"]}
    curves = {m: c for m, c in curves.items() if c}
    if not curves:
        return "_not run_"
    bins = sorted({(lo, hi) for c in curves.values() for lo, hi in zip(c["from_step"], c["to_step"])})
    rows = []
    for lo, hi in bins:
        label = str(lo) if hi == lo + 1 else f"{lo}–{hi - 1}"
        cells = []
        for c in curves.values():
            pairs = dict(zip(zip(c["from_step"], c["to_step"]), zip(c["error"], c["count"])))
            cells.append(f"{pairs[(lo, hi)][0]:.2f} (n={pairs[(lo, hi)][1]})" if (lo, hi) in pairs else "—")
        rows.append([label, *cells])
    return table(["steps since input", *curves], rows)


def walks_tables(analysis: dict) -> str:
    """Per modality: the vision probe's error under each walk model and mask rate, and its drift
    over the walk at the rate the modality was trained with (cogmap/api/generalisation.py)."""
    parts = []
    for modality, found in (analysis.get("walks") or {}).items():
        rows = found["rows"]
        rates = sorted({r["mask"] for r in rows if "mask" in r})
        trained = min(rates, key=lambda r: abs(r - found["trained_mask"])) if rates else None
        lines = []
        for name in dict.fromkeys(r["walk"] for r in rows):
            mine = [r for r in rows if r["walk"] == name]
            if "unavailable" in mine[0]:
                lines.append([name, *(["—"] * (len(rates) + 1))])
                continue
            by_rate = {r["mask"]: r for r in mine}
            at = by_rate[trained]
            drift = " → ".join(fmt(at[k]) for k in ("error_step_1", "error_step_10",
                                                    "error_last_step") if k in at)
            lines.append([f"{name} ({mine[0]['mean_step']:.2f} a step)",
                          *(fmt(by_rate[r]["error"]) for r in rates), drift])
        header = ["walk", *(f"mask {r:g}" for r in rates),
                  f"drift at mask {trained:g}: step 1 → 10 → {found['steps']}"]
        parts.append(f"**{modality}** ({found['n']} walks of {found['steps']} steps each; "
                     f"trained at mask {found['trained_mask']:g})\n\n" + table(header, lines))
    return "\n\n".join(parts) if parts else "_not run_"


GOAL_FROM = {"map": "from the goal map's own state (its frame through Enc^map and the frozen LSTM)",
             "vision": "from the robot's vision at the goal: goal_source=vision, a diagnostic",
             "from_pair": "from the goal map by dead reckoning from the nearest correspondence "
                          "place (the map frame's own state does not enter it)"}


def goal_from(nav: dict) -> str:
    source = nav.get("goal_source", "map")
    return GOAL_FROM["from_pair" if source == "map" and nav.get("goal_route") == "from_pair"
                     else source]


def start_from(nav: dict) -> str:
    """How the navigate stage read its start (the method's start_feed_steps, start_settle_steps)."""
    held, settled = nav.get("start_feed_steps", 1), nav.get("start_settle_steps", 0)
    if (held, settled) == (1, 0):
        return "the start's vision frame seen once, the one-step state of Eq. 5"
    return f"the start's vision frame seen {held} steps" + (
        f", then run on {settled} steps without input" if settled else "")


def steering_verdict(nav: dict) -> str:
    """What the probe-steered reference says of the trained Gen^nav (cogmap.measures.steering)."""
    if nav["steered_error_mean"] >= nav["error_mean"]:
        return "not nearer the goal than the trained one"
    if nav["steered_nav_loss"] > nav["nav_loss"]:
        return "nearer the goal at a higher loss: L_nav's minimum is not at the goal"
    return "nearer the goal at no higher loss: the trained Gen^nav stopped short of the loss's minimum"


BASELINE_NAMES = {"stand_still": "standing still", "to_centre": "walking to the room's centre",
                  "straight_line": "walking straight to the goal (a perfect map reader)"}


def baseline_line(baselines: dict) -> str:
    """The controllers that need no map, on the same pairs (analysis.navigation)."""
    parts = [f"{label} {baselines[f'baseline_{key}_error_mean']:.2f} ± "
             f"{baselines[f'baseline_{key}_error_std']:.2f}" for key, label in BASELINE_NAMES.items()]
    return "- baselines on the same pairs, final error: " + "; ".join(parts)


AROUND_WALLS_NAMES = {"navigation": "Gen^nav (this run)",
                      "route": "Gen^nav along the route read off the map",
                      "straight_route": "straight along the same route",
                      "imagined_route": "Gen^nav along the route planned by internal simulation",
                      "straight_imagined_route": "straight along the imagined route",
                      "straight_line": "straight to the goal",
                      "to_centre": "walk to the room's centre", "stand_still": "stand still"}


IMAGINED_ROUTE_LINE = (
    "\nThe route planned by internal simulation reads nothing off the drawing: Gen^nav's legs "
    "are imagined between places of a grid over the whole room, each from the state where the last "
    "one ended; a leg arrives where its end state is located at its place and the network's "
    "outcome of a motion stopped almost none of it, so a place is floor where imagination "
    "arrives; the chain is then cut short by the longest legs that arrive "
    "(cogmap/planning/imagined_route.py).\n")


def every_pair_lines(every: dict) -> str:
    """Every test pair, per controller (measures.around_walls.every_pair): the figure of a
    navigator that decides for itself where the way is straight."""
    rows = [[AROUND_WALLS_NAMES.get(name, name),
             f"{c['error_mean']:.2f} ± {fmt(c['error_sem'])}", f"{c['within_1_5']:.0%}",
             f"{c['spl']:.2f}"] for name, c in every["controllers"].items()]
    return (f"- in this room with walls, on all {every['n']} test pairs (± standard error):\n\n"
            + table(["controller", "final error", "within 1.5", "SPL"], rows) + "\n")


def around_walls_lines(walls: dict) -> str:
    """The test pairs whose straight line meets a wall, per controller (measures.around_walls)."""
    head = (every_pair_lines(walls["all_pairs"]) if "all_pairs" in walls else "") + (
        f"- round the walls: {walls['n']} test pairs ({walls['share_of_pairs']:.0%}) whose "
        f"straight line meets a wall")
    if not walls["n"]:
        return head
    rows = [[AROUND_WALLS_NAMES.get(name, name), f"{c['error_mean']:.2f} ± {c['error_std']:.2f}",
             f"{c['within_1_5']:.0%}", f"{c['path_length_mean']:.2f}",
             fmt(c["path_to_shortest_reached"]), f"{c['spl']:.2f}"]
            for name, c in walls["controllers"].items()]
    plan = walls.get("plans")
    plan_line = "" if plan is None else (
        f"\nWhere Gen^nav's plan went on these pairs: its motions walked with no inner wall pass "
        f"through one in {plan['planned_through_wall']:.0%} of them and end "
        f"{plan['planned_error_mean']:.2f} units from the goal; the path internal simulation "
        f"imagined (the simulated states read by vision's probe) passes through one in "
        f"{plan['imagined_through_wall']:.0%} and ends {plan['imagined_error_mean']:.2f} from "
        f"the goal; the walls stopped {plan['stopped_share']:.0%} of the executed steps.\n")
    if "imagined_route" in walls["controllers"]:
        plan_line += IMAGINED_ROUTE_LINE
    shortest = walls.get("shortest_path_mean")
    unreachable = walls.get("unreachable", 0)
    shortest = ("no goal can be reached round the walls" if shortest is None else
                f"shortest path round the walls {shortest:.2f} units on average"
                + (f" over the {walls['n'] - unreachable} goals a path reaches ({unreachable} "
                   f"walled off: no path, an infinite one)" if unreachable else ""))
    return (f"{head}; straight distance {walls['straight_distance_mean']:.2f}, "
            f"{shortest}:\n\n"
            + table(["controller", "final error", "within 1.5", "path length",
                     "path / shortest (reached)", "SPL"], rows) + "\n" + plan_line)


def pushes_line(pushes: dict) -> str:
    """What the walls stage taught: the state after pushes into a wall in the dark."""
    taught, untaught = pushes["taught"], pushes["untaught"]
    return (f"- the walls stage: after 4 steps seen and 12 pushed into a wall in the dark "
            f"({taught['pushes']} robots), a position probe of the stage's test walks reads the "
            f"state **{taught['at_wall']:.2f}** units from the robot and {taught['through_wall']:.2f} "
            f"from the point through the wall ({taught['robot_to_through_wall']:.2f} from the "
            f"robot); with the outcome untaught {untaught['at_wall']:.2f} and "
            f"{untaught['through_wall']:.2f}. On open floor the same dark steps end "
            f"{taught['open']:.2f} units off ({untaught['open']:.2f} untaught)")


def navigation_lines(nav: dict | None) -> str:
    if nav is None:
        return "_not run_"
    hist = ", ".join(f"[{a:g}, {b:g}): {c}" for a, b, c in
                     zip(nav["histogram"]["edges"][:-1], nav["histogram"]["edges"][1:],
                         nav["histogram"]["counts"]))
    return "\n".join([
        f"- final error: **{nav['error_mean']:.2f} ± {nav['error_std']:.2f}** units "
        f"(standard error {fmt(nav.get('error_sem'))}, median {nav['error_median']:.2f}, "
        f"n = {nav['n']} test pairs); paper: 2.2 ± 0.9",
        f"- within 1 / 2 / 3 units: {nav['within_1']:.0%} / {nav['within_2']:.0%} / {nav['within_3']:.0%}",
        *([baseline_line(nav["baselines"])] if nav.get("baselines") else []),
        *([pushes_line(nav["pushes"])] if nav.get("pushes") else []),
        *([around_walls_lines(nav["around_walls"])] if nav.get("around_walls") else []),
        f"- mean start distance {nav['start_distance_mean']:.2f}; ends closer than it started in "
        f"{nav['share_closer_at_end']:.0%} of trials",
        f"- ‖h_T − h_goal‖ / ‖h_0 − h_goal‖ = {fmt(nav.get('state_distance_ratio'))}",
        f"- vision-fitted probe on the start states h_start ({start_from(nav)}): error "
        f"{fmt(get(nav, 'start_state_readout', 'error'))} (R² {fmt(get(nav, 'start_state_readout', 'r2'))}); "
        f"on the goal states h_goal ({goal_from(nav)}): error {fmt(get(nav, 'goal_state_readout', 'error'))} "
        f"(R² {fmt(get(nav, 'goal_state_readout', 'r2'))})",
        *([f"- a Gen^nav that steers by the vision probe ends "
           f"{nav['steered_error_mean']:.2f} ± {nav['steered_error_std']:.2f} units from the goal "
           f"at L_nav {fmt(nav['steered_nav_loss'])}, the trained one at L_nav "
           f"{fmt(nav['nav_loss'])} ({steering_verdict(nav)})"]
          if "steered_error_mean" in nav else []),
        f"- histogram (units: trials): {hist}"])


def fmt_places(n: int | None) -> str:
    return "—" if n is None else f"{n}" + (" (the paper's)" if n == 4 else "")


def corr_distance_lines(nav: dict | None, places: int | None) -> str:
    """Navigation error binned by how far the goal lies from the nearest place L_corr was told:
    a map that is read gives a flat row; one interpolated between labelled places, a rising one."""
    bins = get(nav, "by_corr_distance", "bins")
    if not bins:
        return "_not run_"
    rows = [[f"[{b['from']:g}, {b['to']:g})", b["n"], f"{b['error_mean']:.2f} ± {fmt(b['error_sem'])}"]
            for b in bins]
    return (f"{fmt_places(places)} correspondence places; goals lie "
            f"{nav['by_corr_distance']['distance_mean']:.2f} units from the nearest on average.\n\n"
            + table(["goal's distance to the nearest place", "pairs", "final error (± standard error)"],
                    rows))


def map_learning_lines(metrics: dict | None) -> str:
    """The map stage's own diagnostics: whether Gen^m found motions, and whether a one-step
    map state means the place its vision means (what navigation's goal is read from)."""
    if not metrics or "motion_r2" not in metrics:
        return "Not available (the map stage has not run, or ran before these were measured)."
    lines = [
        f"- Gen^m's motions read linearly as the walk's displacements: R² {fmt(metrics['motion_r2'])} "
        "(1: it found the motion, in any axes of its own).",
        f"- Gen^m's motions read (cubic) from where the square goes next: R² "
        f"{fmt(metrics.get('motion_position_r2'))} (an untrained Gen^m scores high too: its "
        "output is a function of the next frame).",
    ]
    if "masked_mse_gen_motion" in metrics:  # measured with diagnostic.map_diagnostics=true
        lines += [
            f"- Per-frame MSE of predictions after masked inputs, the LSTM driven by Gen^m's motions "
            f"{sig(metrics.get('masked_mse_gen_motion'))}, by no motion "
            f"{sig(metrics.get('masked_mse_zero_motion'))}, by the walk's own displacements "
            f"{sig(metrics.get('masked_mse_walk_motion'))}. Gen^m's below none: its motions carry "
            "information; the walk's below none: the map states path-integrate real displacements as "
            "vision's do. Gen^m's below none while the walk's are above it: the motion channel "
            "carries something other than displacement (a shortcut around path integration).",
            f"- The direction in which the prediction loss pushes Gen^m's motions, read linearly from "
            f"the walk's displacement: R² {fmt(metrics.get('motion_gradient_r2'))} (near 0: no "
            "learning signal towards the displacement at the motions Gen^m makes).",
            f"- Swap test (two walks' states exchanged, then 8 masked steps): the offset in place that "
            f"survives, map states {fmt(metrics.get('state_memory'))}, vision states "
            f"{fmt(metrics.get('vision_state_memory'))} (1: the state keeps its place and moves with "
            "the motion, path integration; 0: it forgets where it was).",
        ]
    held, settled = metrics.get("goal_feed_steps", 1), metrics.get("goal_settle_steps", 0)
    frame = ("seen once" if held == 1 else f"seen {held} steps") + (
        f", then run on {settled} steps without input" if settled else "")
    lines += [
        f"- Goal places read from the map frame's own state h = LSTM(Enc^map(x_p), 0) (the frame "
        f"{frame}), by the probe fitted on vision's walks: mean error "
        f"{fmt(metrics['goal_error'])} units; by dead reckoning from the nearest correspondence "
        f"place (Gen^m's motion from its map frame, walked in the dark from its vision state): "
        f"{fmt(metrics.get('goal_error_from_pair'))} units.",
        goal_distance_table(metrics.get("goal_error_by_distance")),
        f"- The vision probe's read-out of the map states, refitted affinely to the true "
        f"positions: R² {fmt(metrics.get('vision_readout_affine_r2'))}, error "
        f"{fmt(metrics.get('vision_readout_affine_error'))} units (near 1: the map states hold "
        "place where vision's do, only distorted; near 0: the vision probe sees no place in "
        f"them). Distance to the nearest vision state: {fmt(metrics.get('off_sheet_ratio'))} x "
        "the vision states' own spacing (1: on vision's sheet; much more: beside it).",
    ]
    if "vision_at_map_mask_cross_error" in metrics:
        lines.append(
            f"- The same for vision's own states at the map's mask rate (the floor for the map's "
            f"figures): vision probe error {fmt(metrics.get('vision_at_map_mask_cross_error'))} "
            f"units, read-out R² {fmt(metrics.get('vision_at_map_mask_readout_r2'))}, distance "
            f"{fmt(metrics.get('vision_at_map_mask_off_sheet_ratio'))} x.")
    else:
        lines.append("- How the motions were learnt (masked-step errors, the loss's gradient on "
                     "the motions, state memory): not measured in this run "
                     "(`diagnostic.map_diagnostics=true` measures them).")
    return "\n".join(lines)


def goal_distance_table(bins: dict | None) -> str:
    """The goal error of both routes by the goal's distance to the nearest correspondence
    place: dead reckoning's grows with it, the map's own state need not."""
    if not bins:
        return "- (The goal error by distance to the nearest correspondence place: not measured.)"
    rows = [[f"{lo:g}–{hi:g}" if hi is not None else f"≥ {lo:g}", str(n), fmt(own), fmt(reckoned)]
            for lo, hi, n, own, reckoned in zip(bins["from"], bins["to"], bins["count"],
                                                bins["own_state"], bins["from_pair"])]
    return ("\n" + table(["goal's distance to the nearest place", "places",
                          "goal error, map's own state", "goal error, dead reckoning"], rows) + "\n")


def result_rows(modalities: list[str]) -> list[tuple[str, tuple]]:
    """(row label, path into an analyse_run dict): each modality's probe error, then the map's
    and navigation's figures."""
    return [*[(f"{m} probe error", ("modalities", m, "probe", "error")) for m in modalities],
            *RESULT_ROWS]


RESULT_ROWS = [
    ("correspondence places L_corr was told (the paper: 4)", ("corr_places",)),
    ("map via the vision probe", ("modalities", "map", "vision_probe", "error")),
    ("goal error: the map frame's own state", ("metrics", "map", "goal_error")),
    ("goal error: dead reckoning from a pair", ("metrics", "map", "goal_error_from_pair")),
    ("**navigation** (paper: 2.2 ± 0.9)", ("navigation", "error_mean")),
    ("navigation planned by internal simulation, round the walls (all pairs)",
     ("navigation", "around_walls", "all_pairs", "controllers", "imagined_route", "error_mean")),
    ("baseline: stand still", ("navigation", "baselines", "baseline_stand_still_error_mean")),
    ("baseline: walk to the room's centre", ("navigation", "baselines", "baseline_to_centre_error_mean")),
    ("baseline: straight to the goal (perfect map reader)",
     ("navigation", "baselines", "baseline_straight_line_error_mean")),
    ("reference: Gen^nav steered by the vision probe", ("navigation", "steered_error_mean")),
]


def mean_std(values: list[float]) -> str:
    if not values:
        return "—"
    if all(isinstance(v, int) for v in values) and len(set(values)) == 1:  # a count
        return str(values[0])
    return f"{values[0]:.2f}" if len(values) == 1 else \
        f"{np.mean(values):.2f} ± {np.std(values):.2f}"


def results_table(methods: list[tuple[str, list[dict], list[str]]]) -> str:
    """Rows of figures, one column per method (its schedule and number of seeds): the value of
    one seed, or mean ± std over seeds."""
    header = ["", *(f"method {m} ({', '.join(sched)}; {len(runs)} seed{'s' * (len(runs) != 1)})"
                    for m, runs, sched in methods)]
    modalities = modalities_of([a for _, runs, _ in methods for a in runs])
    rows = [[label, *(mean_std([v for a in runs if (v := get(a, *keys)) is not None])
                      for _, runs, _ in methods)] for label, keys in result_rows(modalities)]
    # (a row no run has, such as the way round the walls in a room without them, is left out)
    return table(header, [row for row in rows if set(row[1:]) != {"—"}])


def aggregate_table(by_ablation: dict[str, list[dict]]) -> str:
    """Rows of numbers, one column per ablation: mean ± std over its seeds (n seeds)."""
    header = ["", *(f"{ab} (n={len(runs)})" for ab, runs in by_ablation.items())]
    rows = []
    for label, keys in aggregate_rows(modalities_of([a for runs in by_ablation.values()
                                                     for a in runs])):
        cells = []
        for runs in by_ablation.values():
            values = [v for a in runs if (v := get(a, *keys)) is not None]
            cells.append("—" if not values else
                         f"{np.mean(values):.3f} ± {np.std(values):.3f}" + ("" if len(values) == len(runs)
                                                                             else f" (n={len(values)})"))
        rows.append([label, *cells])
    return table(header, rows)


def checks_table(rows: list[dict]) -> str:
    return table(["claim", "paper", "this run", "criterion", "verdict"],
                 [[r["name"], r["paper"], r["measured"], r["criterion"], f"**{r['status']}**"]
                  for r in rows])


def checklist(rows: list[dict]) -> str:
    mark = {"met": "[x]", "not met": "[ ]", "not run": "[ ] (not run)"}
    return "\n".join(f"- {mark.get(r['status'], '[ ]')} {r['name']} {r['criterion']}: {r['measured']} — "
                     f"**{r['status']}**" for r in rows)
