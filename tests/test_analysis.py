"""The analysis functions on synthetic states whose structure is known: positions embedded
linearly in 128-D (a perfect cognitive map), shuffled, mirrored, or noise."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from cogmap.analysis.claims import CLAIMS, claims, navigation_error, verdict
from cogmap.analysis.dimensionality import best_axes, participation_ratio
from cogmap.analysis.ica import fit_ica, non_gaussianity
from cogmap.measures.alignment import sheet_alignment
from cogmap.measures.navigation import (approach, error_by_distance, error_histogram,
                                       nearest_distance, navigation_baselines,
                                       navigation_stats)
from cogmap.measures.probe import (cross_probe, error_by_steps_since_input, fit_probe,
                                   shuffled_probe, split_probe, steps_since_input)
from cogmap.measures.steering import probe_steering
from cogmap.sim import Room

HIDDEN = 128


@pytest.fixture
def walk():
    """Positions (sequences, steps, 2) uniform in the 20 x 20 room."""
    return np.random.default_rng(0).uniform(-10, 10, size=(80, 50, 2))


def embed(positions, seed=1, noise=0.01):
    """A 2-D sheet in 128-D: states = positions @ A + noise."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(2, HIDDEN))
    return positions @ a + noise * rng.normal(size=(*positions.shape[:-1], HIDDEN))


def test_probe_recovers_a_linear_map(walk):
    score = split_probe(embed(walk), walk)
    assert score["r2"] > 0.999 and score["error"] < 0.05


def test_shuffled_positions_give_r2_near_zero(walk):
    score = shuffled_probe(embed(walk), walk)
    # a probe on 2000 points and 128 features overfits a little: slightly below 0 on held-out
    assert -0.15 < score["r2"] < 0.05
    assert score["error"] > 5  # about the mean distance between random places in the room


def test_cross_probe_reads_a_shared_map_and_not_a_mirrored_one(walk):
    states = embed(walk)
    assert cross_probe(states, walk, embed(walk), walk)["error"] < 0.1  # same embedding
    mirrored = embed(walk * np.array([-1.0, 1.0]))                     # x flipped
    assert cross_probe(states, walk, mirrored, walk)["error"] > 5


def test_sheet_alignment_tells_a_distorted_sheet_from_one_beside_vision_and_from_none(walk):
    vision = embed(walk)
    other = np.random.default_rng(4).uniform(-10, 10, size=walk.shape)   # other walks
    same = sheet_alignment(vision, walk, embed(other), other)
    assert same["vision_readout_affine_r2"] > 0.99 and same["off_sheet_ratio"] < 1.5
    # shrunk and shifted along vision's own sheet: the vision probe misreads it, an affine
    # refit undoes it, and the states stay on the sheet
    shrunk = sheet_alignment(vision, walk, embed(0.7 * other + 1.0), other)
    assert shrunk["vision_readout_affine_r2"] > 0.99 and shrunk["off_sheet_ratio"] < 1.5
    # a parallel sheet beside vision's: place still read (the offset is a constant), far off
    offset = 3.0 * np.random.default_rng(5).normal(size=HIDDEN)
    beside = sheet_alignment(vision, walk, embed(other) + offset, other)
    assert beside["vision_readout_affine_r2"] > 0.99 and beside["off_sheet_ratio"] > 5
    # states that do not follow place: nothing for the vision probe to read
    scrambled = sheet_alignment(vision, walk, embed(other), np.random.default_rng(6).permutation(
        other.reshape(-1, 2)).reshape(other.shape))
    assert scrambled["vision_readout_affine_r2"] < 0.05


def test_participation_ratio_of_a_flat_sheet_is_two(walk):
    rotation, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(HIDDEN, HIDDEN)))
    sheet = np.concatenate([walk, np.zeros((*walk.shape[:-1], HIDDEN - 2))], -1) @ rotation
    assert participation_ratio(sheet) == pytest.approx(2.0, abs=0.05)
    noise = np.random.default_rng(3).normal(size=(4000, HIDDEN))
    assert participation_ratio(noise) > 0.8 * HIDDEN


def test_ica_of_embedded_positions_finds_x_and_y(walk):
    states = embed(walk)
    space = fit_ica(states, walk, n_components=2)
    assert space.axes["corr_x"] > 0.9 and space.axes["corr_y"] > 0.9
    # projected and oriented: IC 1 follows +x and IC 2 +y ...
    same = space.axis_correlations(states, walk)
    assert same["corr_x"] > 0.9 and same["corr_y"] > 0.9
    # ... and a modality that maps the room mirrored lands mirrored in the same space
    mirrored = space.axis_correlations(embed(walk * np.array([-1.0, 1.0])), walk)
    assert mirrored["corr_x"] < -0.9 and mirrored["corr_y"] > 0.9


def test_ica_keeps_the_most_independent_of_its_starts():
    """On a cross (not a product of independent coordinates) FastICA's starts end at different
    optima, its arms or its diagonals: fit_ica returns the one FastICA's contrast scores highest."""
    rng = np.random.default_rng(0)
    u = rng.uniform(-10, 10, size=(4000, 2))
    cross = np.where(rng.random((4000, 1)) < 0.5, u * [1, 0.1], u * [0.1, 1])
    states = embed(cross)
    singles = [fit_ica(states, cross, seed=k, restarts=1) for k in range(4)]
    scores = [non_gaussianity(space.project(states)) for space in singles]
    assert max(scores) > 1.1 * min(scores)                               # the starts differ ...
    assert len({round(space.axes["corr_x"], 2) for space in singles}) > 1   # ... in what they find
    chosen = fit_ica(states, cross, seed=0, restarts=4)
    assert non_gaussianity(chosen.project(states)) == pytest.approx(max(scores), rel=1e-6)


def test_four_component_ica_still_finds_the_pair(walk):
    # two more independent, non-spatial directions of variance beside the map
    extra = np.random.default_rng(4).uniform(-1, 1, size=(*walk.shape[:-1], 2))
    states = embed(walk) + embed(extra, seed=5)
    space = fit_ica(states, walk, n_components=4)
    assert space.project(states).shape == (*walk.shape[:-1], 4)
    assert min(space.axes["corr_x"], space.axes["corr_y"]) > 0.9


def test_best_axes_picks_component_and_sign():
    p = np.random.default_rng(5).uniform(-1, 1, size=(500, 2))
    components = np.stack([-p[:, 1], 3 * p[:, 0]], axis=1)  # IC0 = -y, IC1 = 3x
    axes = best_axes(components, p)
    assert (axes["x_component"], axes["y_component"]) == (1, 0)
    assert axes["signs"] == [1, -1]
    assert axes["corr_x"] == pytest.approx(1.0) and axes["corr_y"] == pytest.approx(1.0)


def test_steps_since_input_on_a_hand_made_mask():
    keep = np.array([[1, 0, 0, 1, 0],
                     [1, 1, 0, 0, 0],
                     [0, 0, 1, 0, 1]], dtype=bool)
    np.testing.assert_array_equal(steps_since_input(keep), [[0, 1, 2, 0, 1],
                                                            [0, 0, 1, 2, 3],
                                                            [-1, -1, 0, 1, 0]])


def test_error_by_steps_since_input_groups_and_grows():
    rng = np.random.default_rng(6)
    positions = rng.uniform(-10, 10, size=(40, 32, 2))
    keep = np.zeros((40, 32), bool)
    keep[:, 0] = True
    keep[:, 16] = True
    gaps = steps_since_input(keep)                   # 0..15, twice per sequence
    # the state forgets: its noise grows with the steps since the last input
    states = embed(positions) + 0.3 * gaps[..., None] * rng.normal(size=(40, 32, HIDDEN))
    curve = error_by_steps_since_input(states, positions, keep)
    assert curve["from_step"] == [0, 1, 2, 4, 8]
    assert curve["to_step"] == [1, 2, 4, 8, 16]
    assert curve["count"] == [40, 40, 80, 160, 320]  # the 20 test sequences, 2 inputs each
    assert np.all(np.diff(curve["error"]) > 0)


def test_navigation_stats_and_histogram():
    errors = np.array([0.5, 1.5, 2.5, 3.5])
    stats = navigation_stats(errors)
    assert stats["error_mean"] == pytest.approx(2.0)
    assert stats["error_std"] == pytest.approx(np.sqrt(1.25))
    assert (stats["within_1"], stats["within_2"], stats["within_3"]) == (0.25, 0.5, 0.75)
    hist = error_histogram(errors, bin_width=1.0)
    assert hist["edges"] == [0.0, 1.0, 2.0, 3.0, 4.0] and hist["counts"] == [1, 1, 1, 1]
    assert stats["n"] == 4
    assert stats["error_sem"] == pytest.approx(np.std(errors, ddof=1) / 2)


def test_navigation_error_by_the_goals_distance_to_the_nearest_correspondence_place():
    places = np.array([[5.0, 5.0], [-5.0, -5.0]])
    goals = np.array([[5.0, 5.5], [-5.0, -4.0], [0.0, 5.0], [5.0, 2.5], [-9.0, -5.0]])
    d = nearest_distance(goals, places)
    np.testing.assert_allclose(d, [0.5, 1.0, 5.0, 2.5, 4.0])
    binned = error_by_distance(np.array([0.2, 0.4, 3.0, 1.0, 2.0]), d, width=2.0)
    assert [(b["from"], b["to"], b["n"]) for b in binned["bins"]] == [
        (0.0, 2.0, 2), (2.0, 4.0, 1), (4.0, 6.0, 2)]   # 1.0 falls in [0, 2), 4.0 in [4, 6)
    np.testing.assert_allclose([b["error_mean"] for b in binned["bins"]], [0.3, 1.0, 2.5])
    assert binned["distance_mean"] == pytest.approx(d.mean())


def test_approach_measures_robot_and_state():
    path = np.array([[[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]],
                     [[0.0, 0.0], [-1.0, 0.0], [-2.0, 0.0]]])  # one towards the goal, one away
    goal = np.array([[4.0, 0.0], [2.0, 0.0]])
    h_goal = np.zeros((2, 3))
    out = approach(path, goal, h=np.ones((2, 2, 3)), h_start=4 * np.ones((2, 3)), h_goal=h_goal)
    assert out["share_closer_at_end"] == 0.5
    assert out["start_distance_mean"] == pytest.approx(3.0)
    assert out["state_distance_ratio"] == pytest.approx(0.25)


def test_probe_steering_moves_straight_towards_the_goal_as_the_probe_reads_it():
    """States that embed place linearly: the steered Gen^nav's motion is tanh(gain x (goal -
    place)), whatever the embedding, and it has nothing to train."""
    rng = np.random.default_rng(0)
    embed = rng.normal(size=(2, 16))
    places = rng.uniform(-8, 8, size=(200, 2))
    probe = fit_probe(places @ embed, places)
    navigator = probe_steering(probe.coef_, gain=0.5)
    here, goal = places[:5], places[5:10]
    as_state = lambda p: torch.as_tensor(p @ embed, dtype=torch.float32)
    motion = navigator(as_state(goal), as_state(here)).detach().numpy()
    np.testing.assert_allclose(motion, np.tanh(0.5 * (goal - here)), atol=1e-4)
    assert not any(p.requires_grad for p in navigator.parameters())


def test_navigation_baselines_on_hand_made_pairs():
    room = Room()
    start = np.array([[-8.0, -8.0], [3.0, 4.0], [0.0, 0.0]])
    goal = np.array([[8.0, 8.0], [3.0, 4.0], [-6.0, 0.0]])
    b = navigation_baselines(room, start, goal, steps=30)
    np.testing.assert_allclose(b["baseline_stand_still_error_mean"],
                               np.linalg.norm(start - goal, axis=1).mean(), rtol=1e-6)
    assert b["baseline_straight_line_error_mean"] < 1e-5        # 30 steps reach every goal
    np.testing.assert_allclose(b["baseline_to_centre_error_mean"],
                               np.linalg.norm(goal, axis=1).mean(), rtol=1e-5)
    short = navigation_baselines(room, start[:1], goal[:1], steps=4)  # 1 unit per axis a step
    np.testing.assert_allclose(short["baseline_straight_line_error_mean"], np.hypot(12, 12),
                               rtol=1e-5)


def test_navigation_is_reproduced_only_where_it_clearly_beats_walking_to_the_centre():
    def claim(error, centre):
        nav = {"error_mean": error, "error_std": 0.5, "error_median": error, "n": 100,
               "within_1": 0.5, "within_2": 0.7, "within_3": 0.9,
               "baselines": {"baseline_to_centre_error_mean": centre}}
        return navigation_error({"navigation": nav})[0]

    assert claim(1.4, 6.9) is True
    assert claim(3.5, 6.9) is False          # above the paper's 2.2 + 0.9
    assert claim(2.5, 4.0) is False          # within the paper's bound, but not half the centre's


def test_verdict_needs_two_thirds_of_the_evaluated_seeds():
    assert verdict([(True, ""), (True, ""), (False, "")], "yes", "no") == "yes"
    assert verdict([(True, ""), (False, ""), (False, "")], "yes", "no") == "no"
    assert verdict([(True, ""), (None, "")], "yes", "no") == "yes"
    assert verdict([(None, ""), (None, "")], "yes", "no") == "not run"
    # a target holds on every seed
    assert verdict([(True, ""), (True, ""), (False, "")], "met", "not met", every_seed=True) \
        == "not met"
    assert verdict([(True, ""), (None, "")], "met", "not met", every_seed=True) == "met"


class ToyLSTM(torch.nn.Module):
    """The shared LSTM's call signature around a 2-D place x: a given feature (its first two
    numbers the place of x_t) sets x, then x <- keep * x + m_t; h_t embeds x linearly."""

    def __init__(self, keep: float):
        super().__init__()
        self.keep = keep
        self.embed = torch.randn(2, HIDDEN, generator=torch.Generator().manual_seed(0))

    def forward(self, features, motions, state=None):
        x = torch.zeros(len(motions), 2) if state is None else state[0] @ torch.linalg.pinv(self.embed)
        hs = []
        for t in range(motions.shape[1]):
            given = features[:, t].abs().sum(-1, keepdim=True) > 0
            x = torch.where(given, features[:, t, :2], self.keep * x) + motions[:, t]
            hs.append(x @ self.embed)
        h = torch.stack(hs, 1)
        return h, (h[:, -1], torch.zeros_like(h[:, -1]))


@pytest.mark.parametrize("keep, low, high", [(1.0, 0.95, 1.05), (0.3, 0.0, 0.05)])
def test_state_memory_tells_path_integration_from_forgetting(keep, low, high):
    from cogmap.measures.memory import state_memory
    rng = np.random.default_rng(0)
    B, T = 60, 24
    angles = rng.uniform(0, 2 * np.pi, size=(B, T))
    motions = np.stack([np.cos(angles), np.sin(angles)], -1)
    places = rng.uniform(-9, 9, size=(B, 1, 2)) + np.concatenate(
        [np.zeros((B, 1, 2)), np.cumsum(motions, 1)], 1)          # (B, T + 1, 2): x_1 .. x_{T+1}
    features = torch.zeros(B, T, 64)
    features[:, :, :2] = torch.as_tensor(places[:, :T], dtype=torch.float32)
    memory = state_memory(ToyLSTM(keep), features, torch.as_tensor(motions, dtype=torch.float32),
                          places[:, 1:], start=12, steps=8)
    assert low <= memory <= high


def test_state_memory_needs_two_walks_and_two_steps():
    from cogmap.measures.memory import state_memory
    f, m = torch.zeros(1, 5, 64), torch.zeros(1, 5, 2)
    assert state_memory(ToyLSTM(1.0), f, m, np.zeros((1, 5, 2))) is None


def passing_group(places: int | None, goal_route: str = "held", diagnostic: str = "none") -> dict:
    """A full-model run whose map and navigation meet every criterion, told `places`
    correspondence places, its goals read by `goal_route`, with `diagnostic`."""
    sheet = {"probe": {"r2": 0.95, "error": 0.5}, "shuffled_probe": {"r2": 0.0},
             "own_ica_axes": {"corr_x": 0.9, "corr_y": 0.9}, "participation_ratio": 2.0,
             "vision_probe": {"error": 0.9}, "vision_ica_axes": {"corr_x": 0.9, "corr_y": 0.9}}
    nav = {"error_mean": 1.0, "error_std": 0.5, "error_median": 0.9, "n": 1000,
           "within_1": 0.6, "within_2": 0.9, "within_3": 1.0, "share_closer_at_end": 0.99,
           "state_distance_ratio": 0.2, "baselines": {"baseline_to_centre_error_mean": 6.9},
           "goal_route": goal_route}
    return {"none": {"run": {"diagnostic": diagnostic}, "corr_places": places,
                     "modalities": {"map": sheet}, "navigation": nav}}


@pytest.mark.parametrize("group, expected", [
    (passing_group(4), "reproduced"),
    (passing_group(400), "met with 400 places (the paper: 4)"),
    (passing_group(16), "met with 16 places (the paper: 4)"),
    (passing_group(4, goal_route="from_pair"),
     "met by dead reckoning from a pair: the goal was not the map's own state"),
    (passing_group(4, diagnostic="vision_goal"),
     "met with diagnostic vision_goal: a research probe, not the method"),
    (passing_group(None), "met on an unknown number of correspondence places"),
    (passing_group(0), "met on an unknown number of correspondence places")])
def test_the_four_pairs_claims_are_reproduced_only_by_the_map_read_from_the_papers_four(group,
                                                                                       expected):
    rows = {r["name"]: r["status"] for r in claims({0: group})}
    four_pairs = {c.name for c in CLAIMS if c.on_four_pairs}
    assert {"same space: map, with L_corr (Fig. 8 a)", "navigation error (Sec. 5.2.1)"} <= four_pairs
    assert all(rows[name] == expected for name in four_pairs)
    # a claim the four pairs do not bear on keeps its verdict
    assert rows["2-D structure: vision (Fig. 4 b)"] == "not run"


def test_a_failed_four_pairs_claim_stays_not_reproduced_whatever_the_places():
    group = passing_group(400)
    group["none"]["navigation"]["error_mean"] = 5.0
    rows = {r["name"]: r["status"] for r in claims({0: group})}
    assert rows["navigation error (Sec. 5.2.1)"] == "not reproduced"


# --- every claim and target on both sides of its threshold ------------------------------------

EPS = 1e-9   # "just": far above rounding, far below any criterion's scale


def modality(r2=0.95, shuffled=0.0, rx=0.9, ry=0.9, vision_error=0.9, vrx=0.9, vry=0.9,
             error=0.5, untrained=None) -> dict:
    """A modality's analysis (analyse_run's "modalities" entry) as the criteria read it."""
    m = {"probe": {"r2": r2, "error": error}, "shuffled_probe": {"r2": shuffled},
         "own_ica_axes": {"corr_x": rx, "corr_y": ry}, "participation_ratio": 2.0,
         "vision_probe": {"error": vision_error}, "vision_ica_axes": {"corr_x": vrx, "corr_y": vry}}
    if untrained is not None:
        m["untrained"] = {"probe": {"r2": untrained}}
    return m


def passing() -> dict:
    """One seed's group in which every claim and every target holds with room to spare: the
    full model, the no_corr map (a sheet of its own, not vision's) and the random_lstm map (no
    sheet)."""
    from cogmap.analysis.claims import CROSS_MAX, NO_CORR_FACTOR
    nav = {"error_mean": 1.0, "error_std": 0.5, "error_median": 0.9, "n": 1000,
           "within_1": 0.6, "within_2": 0.9, "within_3": 1.0, "share_closer_at_end": 0.99,
           "state_distance_ratio": 0.2, "baselines": {"baseline_to_centre_error_mean": 6.9}}
    full = {"vision": modality(untrained=0.3), "hearing": modality(), "touch": modality(),
            "map": modality()}
    return {"none": {"corr_places": 4, "modalities": full, "navigation": nav},
            "no_corr": {"modalities": {"map": modality(
                vision_error=2 * max(CROSS_MAX, NO_CORR_FACTOR * 0.9))}},
            "random_lstm": {"modalities": {"map": modality(r2=0.3)}}}


def boundary_cases():
    """(check name, what is set, its value, holds?) on both sides of every criterion's
    threshold, from claims.py's constants (a changed threshold moves the cases with it)."""
    from cogmap.analysis import claims as c
    cases = []
    two_d = {"2-D structure: vision (Fig. 4 b)": ("none", "vision"),
             "2-D structure: hearing (Fig. 4 c)": ("none", "hearing"),
             "2-D structure: touch (Fig. 4 d)": ("none", "touch"),
             "2-D structure: map, with L_corr (Fig. 8 a)": ("none", "map"),
             "2-D structure: map, without L_corr (Fig. 8 b)": ("no_corr", "map")}
    for name, (run, m) in two_d.items():
        at = (run, "modalities", m)
        cases += [(name, (*at, "probe", "r2"), c.R2_MIN, True),
                  (name, (*at, "probe", "r2"), c.R2_MIN - EPS, False),
                  (name, (*at, "shuffled_probe", "r2"), 0.95 - c.CONTROL_MARGIN - EPS, True),
                  (name, (*at, "shuffled_probe", "r2"), 0.95 - c.CONTROL_MARGIN + EPS, False)]
        for axis in ("corr_x", "corr_y"):
            cases += [(name, (*at, "own_ica_axes", axis), c.IC_R_MIN, True),
                      (name, (*at, "own_ica_axes", axis), c.IC_R_MIN - EPS, False)]
    untrained = ("none", "modalities", "vision", "untrained", "probe", "r2")
    cases += [("2-D structure: vision (Fig. 4 b)", untrained, 0.95 - c.CONTROL_MARGIN - EPS, True),
              ("2-D structure: vision (Fig. 4 b)", untrained, 0.95 - c.CONTROL_MARGIN + EPS, False)]
    same = {"same space: hearing (Fig. 4 c)": "hearing", "same space: touch (Fig. 4 d)": "touch",
            "same space: map, with L_corr (Fig. 8 a)": "map"}
    for name, m in same.items():
        at = ("none", "modalities", m)
        cases += [(name, (*at, "vision_probe", "error"), c.CROSS_MAX, True),
                  (name, (*at, "vision_probe", "error"), c.CROSS_MAX + EPS, False)]
        for axis in ("corr_x", "corr_y"):
            cases += [(name, (*at, "vision_ica_axes", axis), c.IC_R_MIN, True),
                      (name, (*at, "vision_ica_axes", axis), c.IC_R_MIN - EPS, False)]
    # the map without L_corr: at least NO_CORR_FACTOR x the full model's error, and > CROSS_MAX
    full = ("none", "modalities", "map", "vision_probe", "error")
    ablated = ("no_corr", "modalities", "map", "vision_probe", "error")
    for name in ("alignment only with L_corr (Fig. 8 b)",
                 "map via vision probe, clearly worse with no_corr"):
        big = 0.9 * c.CROSS_MAX                   # the factor binds: factor x big > CROSS_MAX
        small = 0.5 * c.CROSS_MAX / c.NO_CORR_FACTOR   # CROSS_MAX binds
        assert c.NO_CORR_FACTOR * big > c.CROSS_MAX
        cases += [(name, {full: big, ablated: c.NO_CORR_FACTOR * big}, None, True),
                  (name, {full: big, ablated: c.NO_CORR_FACTOR * big - EPS}, None, False),
                  (name, {full: small, ablated: c.CROSS_MAX + EPS}, None, True),
                  (name, {full: small, ablated: c.CROSS_MAX}, None, False)]
    name = "distorted without pretrained LSTM (Fig. 9)"
    random_r2 = ("random_lstm", "modalities", "map", "probe", "r2")
    cases += [(name, random_r2, c.R2_MIN - EPS, True),    # random_lstm's map: no 2-D sheet
              (name, random_r2, c.R2_MIN, False),
              (name, ("none", "modalities", "map", "probe", "r2"), c.R2_MIN - EPS, False)]
    # navigation: within the paper's mean + std, and clearly better than walking to the centre
    name = "navigation error (Sec. 5.2.1)"
    error = ("none", "navigation", "error_mean")
    centre = ("none", "navigation", "baselines", "baseline_to_centre_error_mean")
    far = 4 * c.NAV_PAPER_BOUND / c.CENTRE_FACTOR      # the paper's bound binds
    near = 0.5 * c.NAV_PAPER_BOUND / c.CENTRE_FACTOR   # the centre's binds
    cases += [(name, {error: c.NAV_PAPER_BOUND, centre: far}, None, True),
              (name, {error: c.NAV_PAPER_BOUND + EPS, centre: far}, None, False),
              (name, {error: c.CENTRE_FACTOR * near, centre: near}, None, True),
              (name, {error: c.CENTRE_FACTOR * near + EPS, centre: near}, None, False),
              (name, {error: c.NAV_PAPER_BOUND, ("none", "navigation", "baselines"): None}, None,
               True)]
    name = "robot and state approach the goal (Fig. 11)"
    share = ("none", "navigation", "share_closer_at_end")
    ratio = ("none", "navigation", "state_distance_ratio")
    cases += [(name, share, c.CLOSER_SHARE, True), (name, share, c.CLOSER_SHARE - EPS, False),
              (name, ratio, c.STATE_RATIO_MAX, True), (name, ratio, c.STATE_RATIO_MAX + EPS, False),
              (name, ratio, None, True)]
    # the targets: at most the limit each one's criterion states
    limits = {"vision probe error": ("none", "modalities", "vision", "probe", "error"),
              "hearing probe error": ("none", "modalities", "hearing", "probe", "error"),
              "touch probe error": ("none", "modalities", "touch", "probe", "error"),
              "map probe error": ("none", "modalities", "map", "probe", "error"),
              "map via vision probe, with L_corr": full,
              "navigation mean error": error}
    for name, at in limits.items():
        limit = stated_limit(name)
        cases += [(name, at, limit, True), (name, at, limit + EPS, False)]
    return cases


def stated_limit(target: str) -> float:
    """The limit a target's criterion states ("≤ 1.0 unit"): its check must flip there."""
    import re

    from cogmap.analysis.claims import TARGETS
    [check] = [t for t in TARGETS if t.name == target]
    return float(re.fullmatch(r"≤ ([0-9.]+) units?", check.criterion).group(1))


def with_values(group: dict, where, value) -> dict:
    changes = where if isinstance(where, dict) else {where: value}
    for keys, v in changes.items():
        d = group
        for k in keys[:-1]:
            d = d[k]
        if v is None:
            del d[keys[-1]]
        else:
            d[keys[-1]] = v
    return group


def check_named(name: str):
    from cogmap.analysis.claims import TARGETS
    [check] = [c for c in [*CLAIMS, *TARGETS] if c.name == name]
    return check


def test_the_passing_group_meets_every_check_and_every_check_has_boundary_cases():
    from cogmap.analysis.claims import TARGETS
    for check in [*CLAIMS, *TARGETS]:
        assert check_named(check.name).evaluate(passing())[0] is True, check.name
    assert {name for name, *_ in boundary_cases()} == {c.name for c in [*CLAIMS, *TARGETS]}


@pytest.mark.parametrize("name, where, value, holds", boundary_cases(),
                         ids=lambda x: x if isinstance(x, str) else None)
def test_each_check_holds_just_inside_its_threshold_and_not_just_outside(name, where, value,
                                                                          holds):
    ok, measured = check_named(name).evaluate(with_values(passing(), where, value))
    assert ok is holds, measured


@pytest.mark.parametrize("passes, expected_claim, expected_target", [
    ((True, True, False), "reproduced", "not met"),       # 2 of 3 seeds: a claim holds
    ((True, False, False), "not reproduced", "not met"),
    ((True, True, True), "reproduced", "met"),           # a target: every seed
    ((True, True, True, False), "reproduced", "not met"),     # 3 of 4 >= 2/3
    ((True, True, False, False), "not reproduced", "not met"),  # 2 of 4 < 2/3
    ((True, None), "reproduced", "met"),   # a seed that could not be evaluated does not count
])
def test_over_seeds_a_claim_needs_two_thirds_and_a_target_every_seed(passes, expected_claim,
                                                                     expected_target):
    from cogmap.analysis.claims import R2_MIN, targets
    groups = {}
    for seed, ok in enumerate(passes):
        group = passing()
        vision = group["none"]["modalities"]["vision"]
        if ok is None:
            del group["none"]["modalities"]["vision"]
        elif not ok:   # just outside both the 2-D criterion and the probe-error target
            vision["probe"]["r2"] = R2_MIN - EPS
            vision["probe"]["error"] = stated_limit("vision probe error") + EPS
        groups[seed] = group
    claim = {r["name"]: r for r in claims(groups)}["2-D structure: vision (Fig. 4 b)"]
    target = {r["name"]: r for r in targets(groups)}["vision probe error"]
    assert (claim["status"], target["status"]) == (expected_claim, expected_target)
    assert claim["per_seed"] == {str(s): ok for s, ok in enumerate(passes)}
