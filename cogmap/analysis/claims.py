"""The paper's claims and cogmap's stage targets, each checked against measured numbers with
a criterion stated in words, so a reader can disagree with the threshold and still use the
numbers.

A check looks at a *group*: the runs of one method and one seed, keyed by ablation ("none",
"no_corr", "random_lstm"), each an analyse_run() dict. Ablations change only the map and
navigation stages, so claims about vision, hearing and touch read any run of the group (the
full model's first). Over several seeds a claim holds when it holds on at least two thirds of
the seeds where it could be evaluated; a target, when it holds on every one."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from cogmap.measures.navigation import PAPER_ERROR_MEAN, PAPER_ERROR_STD

R2_MIN = 0.8            # a linear read-out explains at least 80 % of the position variance
IC_R_MIN = 0.7          # each of the two chosen components follows its axis with |r| >= 0.7
CONTROL_MARGIN = 0.1    # ... and R² beats the controls by at least this much
CROSS_MAX = 2.0         # vision-fitted probe on another modality: <= 2 units (the map's target)
NO_CORR_FACTOR = 2.0    # "clearly worse": at least twice the full model's error
NAV_PAPER_BOUND = PAPER_ERROR_MEAN + PAPER_ERROR_STD   # as good as the paper, within its std
CENTRE_FACTOR = 0.5   # "clearly" better than walking to the centre: at most half its error
CLOSER_SHARE = 0.9      # Figure 11: the robot ends nearer the goal in >= 90 % of trials
STATE_RATIO_MAX = 0.5   # ... and h_T is at most half as far from h_goal as h_0 was
PAPER_PAIRS = 4         # Section 4.2.1: the map is grounded by four correspondence pairs

Group = dict[str, dict]
Outcome = tuple[bool | None, str]  # (holds? None = not run, what was measured)


def get(d, *keys):
    """d[k1][k2]..., or None where any level is missing."""
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return None
        d = d[k]
    return d


def base(group: Group) -> dict | None:
    """The run that speaks for the stages before map."""
    return group.get("none") or next(iter(group.values()), None)


def f(x, digits: int = 2) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


# --- the criteria ----------------------------------------------------------------------------


def two_d(a: dict | None, modality: str) -> Outcome:
    m = get(a, "modalities", modality)
    if m is None:
        return None, "not run"
    r2, shuffled = m["probe"]["r2"], m["shuffled_probe"]["r2"]
    rx, ry = m["own_ica_axes"]["corr_x"], m["own_ica_axes"]["corr_y"]
    untrained = get(m, "untrained", "probe", "r2")
    ok = r2 >= R2_MIN and min(rx, ry) >= IC_R_MIN and r2 - shuffled >= CONTROL_MARGIN
    if untrained is not None:
        ok = ok and r2 - untrained >= CONTROL_MARGIN
    text = (f"probe R² {f(r2)} (shuffled {f(shuffled)}"
            + (f", untrained {f(untrained)}" if untrained is not None else "")
            + f"), own-ICA |r| x {f(rx)} y {f(ry)}, PR {f(m['participation_ratio'], 1)}")
    return ok, text


def same_space(a: dict | None, modality: str) -> Outcome:
    m = get(a, "modalities", modality)
    if m is None or "vision_probe" not in m:
        return None, "not run"
    err = m["vision_probe"]["error"]
    rx, ry = m["vision_ica_axes"]["corr_x"], m["vision_ica_axes"]["corr_y"]
    ok = err <= CROSS_MAX and min(rx, ry) >= IC_R_MIN
    return ok, f"vision probe error {f(err)} (own probe {f(m['probe']['error'])}), vision-ICA r x {f(rx)} y {f(ry)}"


def not_aligned_without_corr(group: Group) -> Outcome:
    full = get(group.get("none"), "modalities", "map", "vision_probe", "error")
    ablated = get(group.get("no_corr"), "modalities", "map", "vision_probe", "error")
    if full is None or ablated is None:
        return None, f"needs none and no_corr runs (none: {f(full)}, no_corr: {f(ablated)})"
    ok = ablated >= NO_CORR_FACTOR * full and ablated > CROSS_MAX
    return ok, f"map via vision probe: no_corr {f(ablated)} vs none {f(full)} units"


def distorted_without_pretraining(group: Group) -> Outcome:
    full, full_text = two_d(group.get("none"), "map")
    ablated, ablated_text = two_d(group.get("random_lstm"), "map")
    if full is None or ablated is None:
        return None, "needs none and random_lstm runs"
    return (not ablated) and full, f"random_lstm map: {ablated_text}; none map: {full_text}"


def navigation_error(a: dict | None) -> Outcome:
    """Reproduced only where the robot also beats, clearly, a controller that walks to the
    room's centre whatever the map says (it ends about 7 units off in the paper's room)."""
    n = get(a, "navigation")
    if n is None:
        return None, "not run"
    centre = get(n, "baselines", "baseline_to_centre_error_mean")
    beats = centre is None or n["error_mean"] <= CENTRE_FACTOR * centre
    return n["error_mean"] <= NAV_PAPER_BOUND and beats, (
        f"{f(n['error_mean'])} ± {f(n['error_std'])} (median {f(n['error_median'])}; within "
        f"1/2/3 units: {n['within_1']:.0%}/{n['within_2']:.0%}/{n['within_3']:.0%}; n = {n['n']})"
        + (f"; walking to the centre: {f(centre)}" if centre is not None else ""))


def approaches_goal(a: dict | None) -> Outcome:
    n = get(a, "navigation")
    if n is None:
        return None, "not run"
    ratio = n.get("state_distance_ratio")
    ok = n["share_closer_at_end"] >= CLOSER_SHARE and (ratio is None or ratio <= STATE_RATIO_MAX)
    goal = get(n, "goal_state_readout", "error")
    return ok, (f"ends closer than it started in {n['share_closer_at_end']:.0%} of trials; "
                f"‖h_T − h_goal‖/‖h_0 − h_goal‖ = {f(ratio)}"
                + (f"; goal read from h_goal by the vision probe: error {f(goal)}" if goal is not None else ""))


def at_most(a: dict | None, limit: float, *keys) -> Outcome:
    v = get(a, *keys)
    return (None, "not run") if v is None else (v <= limit, f(v))


# --- the lists -------------------------------------------------------------------------------


@dataclass
class Check:
    """on_four_pairs: the claim is about a map grounded by the paper's four correspondences, so
    a run told more places can meet its criterion but not reproduce it."""
    name: str
    paper: str
    criterion: str
    evaluate: Callable[[Group], Outcome]
    on_four_pairs: bool = False


TWO_D = (f"probe R² ≥ {R2_MIN}, both own-ICA |r| ≥ {IC_R_MIN}, R² ≥ controls + {CONTROL_MARGIN}"
         " (shuffled; untrained network for vision)")
SAME = f"vision-fitted probe error ≤ {CROSS_MAX} units and both vision-ICA r ≥ {IC_R_MIN} (signed, vision's orientation)"

CLAIMS = [
    Check("2-D structure: vision (Fig. 4 b)", "two ICs correspond to x and y", TWO_D,
          lambda g: two_d(base(g), "vision")),
    Check("2-D structure: hearing (Fig. 4 c)", "organised in the same manner as vision", TWO_D,
          lambda g: two_d(base(g), "hearing")),
    Check("2-D structure: touch (Fig. 4 d)", "organised in the same manner as vision", TWO_D,
          lambda g: two_d(base(g), "touch")),
    Check("same space: hearing (Fig. 4 c)", "mapped onto the same ICA space as vision", SAME,
          lambda g: same_space(base(g), "hearing")),
    Check("same space: touch (Fig. 4 d)", "mapped onto the same ICA space as vision", SAME,
          lambda g: same_space(base(g), "touch")),
    Check("2-D structure: map, with L_corr (Fig. 8 a)", "two-dimensional structure", TWO_D,
          lambda g: two_d(g.get("none"), "map"), on_four_pairs=True),
    Check("same space: map, with L_corr (Fig. 8 a)", "almost the same arrangement as vision", SAME,
          lambda g: same_space(g.get("none"), "map"), on_four_pairs=True),
    Check("2-D structure: map, without L_corr (Fig. 8 b)", "a 2-D structure can be observed", TWO_D,
          lambda g: two_d(g.get("no_corr"), "map")),
    Check("alignment only with L_corr (Fig. 8 b)", "arrangement does not correspond to vision's",
          f"no_corr's map-via-vision-probe error ≥ {NO_CORR_FACTOR}× none's and > {CROSS_MAX}",
          not_aligned_without_corr),
    Check("distorted without pretrained LSTM (Fig. 9)", "does not have a 2-D structure",
          "random_lstm's map fails the 2-D criterion while none's map passes it",
          distorted_without_pretraining),
    Check("navigation error (Sec. 5.2.1)", f"{PAPER_ERROR_MEAN} ± {PAPER_ERROR_STD} units (20 × 20 room)",
          f"mean ≤ {NAV_PAPER_BOUND:.1f} (paper mean + paper std) and ≤ {CENTRE_FACTOR}× the "
          f"walk-to-centre baseline's",
          lambda g: navigation_error(g.get("none")), on_four_pairs=True),
    Check("robot and state approach the goal (Fig. 11)", "robot approaches the goal; h_t approaches h_goal",
          f"≥ {CLOSER_SHARE:.0%} of trials end closer than they start; state ratio ≤ {STATE_RATIO_MAX}",
          lambda g: approaches_goal(g.get("none")), on_four_pairs=True),
]

TARGETS = [
    Check("vision probe error", "cogmap", "≤ 1.0 unit",
          lambda g: at_most(base(g), 1.0, "modalities", "vision", "probe", "error")),
    Check("hearing probe error", "cogmap", "≤ 1.5 units",
          lambda g: at_most(base(g), 1.5, "modalities", "hearing", "probe", "error")),
    Check("touch probe error", "cogmap", "≤ 1.5 units",
          lambda g: at_most(base(g), 1.5, "modalities", "touch", "probe", "error")),
    Check("map probe error", "cogmap", "≤ 1.0 unit",
          lambda g: at_most(g.get("none"), 1.0, "modalities", "map", "probe", "error")),
    Check("map via vision probe, with L_corr", "cogmap", f"≤ {CROSS_MAX} units",
          lambda g: at_most(g.get("none"), CROSS_MAX, "modalities", "map", "vision_probe", "error")),
    Check("map via vision probe, clearly worse with no_corr", "cogmap",
          f"≥ {NO_CORR_FACTOR}× the full model's and > {CROSS_MAX}", not_aligned_without_corr),
    Check("navigation mean error", "cogmap", "≤ 1.5 units",
          lambda g: at_most(g.get("none"), 1.5, "navigation", "error_mean")),
]


def verdict(outcomes: list[Outcome], yes: str, no: str, every_seed: bool = False) -> str:
    """yes when the check holds on at least 2/3 of the seeds where it could be evaluated (on
    every one of them, with every_seed)."""
    evaluated = [ok for ok, _ in outcomes if ok is not None]
    if not evaluated:
        return "not run"
    need = len(evaluated) if every_seed else math.ceil(2 * len(evaluated) / 3)
    return yes if sum(evaluated) >= need else no


def places_told(groups: dict[int, Group]) -> list[int | None]:
    """How many correspondence places the full model's map stage was told, on each seed that
    ran it (None where a run does not say)."""
    return sorted({get(g.get("none"), "corr_places") for g in groups.values()
                   if g.get("none") is not None}, key=lambda n: -1 if n is None else n)


def goal_routes(groups: dict[int, Group]) -> set[str]:
    """How the full model's navigation read its goals, over the seeds that navigated."""
    return {route for g in groups.values()
            if (route := get(g.get("none"), "navigation", "goal_route")) is not None}


def diagnostics(groups: dict[int, Group]) -> set[str]:
    """The research probes (conf/diagnostic/) the full model's runs carry, other than none."""
    return {d for g in groups.values()
            if (d := get(g.get("none"), "run", "diagnostic")) not in (None, "none")}


def on_four_pairs(status: str, yes: str, groups: dict[int, Group]) -> str:
    """A claim about the map read from the paper's four pairs is reproduced only by the method
    itself (no diagnostic), told exactly the four places, its goal the map frame's own state;
    otherwise it is met, and says how."""
    if status != yes:
        return status
    probes = diagnostics(groups)
    if probes:
        return f"met with diagnostic {'/'.join(sorted(probes))}: a research probe, not the method"
    places = places_told(groups)
    if not places or None in places or 0 in places:
        return "met on an unknown number of correspondence places"
    if places != [PAPER_PAIRS]:
        return f"met with {'/'.join(map(str, places))} places (the paper: {PAPER_PAIRS})"
    if "from_pair" in goal_routes(groups):
        return "met by dead reckoning from a pair: the goal was not the map's own state"
    return status


SMOKE = "smoke"   # the schedule the tests run: its figures mean nothing
NOT_JUDGED = "not judged (smoke)"


def only_smoke(groups: dict[int, Group]) -> bool:
    """Whether every run the groups hold was trained on the smoke schedule."""
    schedules = {get(a, "run", "schedule") for g in groups.values() for a in g.values()}
    return schedules == {SMOKE}


def evaluate(checks: list[Check], groups: dict[int, Group], yes: str, no: str,
             every_seed: bool = False) -> list[dict]:
    """Each check over the seeds' groups: its verdict and what was measured per seed (on the
    smoke schedule, not judged: a few steps of training say nothing of the method)."""
    rows = []
    smoke = only_smoke(groups)
    for check in checks:
        outcomes = {seed: check.evaluate(group) for seed, group in groups.items()}
        status = verdict(list(outcomes.values()), yes, no, every_seed)
        status = NOT_JUDGED if smoke and status != "not run" else status
        if check.on_four_pairs and not smoke:
            status = on_four_pairs(status, yes, groups)
        if len(groups) == 1:
            measured = next(iter(outcomes.values()))[1]
        else:
            measured = "; ".join(f"seed {s}: {text}" + ("" if ok is None else f" ({'✓' if ok else '✗'})")
                                 for s, (ok, text) in outcomes.items())
        rows.append({"name": check.name, "paper": check.paper, "criterion": check.criterion,
                     "measured": measured,
                     "status": status,
                     "per_seed": {str(s): ok for s, (ok, _) in outcomes.items()}})
    return rows


def claims(groups: dict[int, Group]) -> list[dict]:
    return evaluate(CLAIMS, groups, "reproduced", "not reproduced")


def targets(groups: dict[int, Group]) -> list[dict]:
    return evaluate(TARGETS, groups, "met", "not met", every_seed=True)
