"""Spatial tuning (cogmap.measures.place_fields) on units whose answer is known: a unit of x
alone, a Gaussian bump, pure noise; and cogmap.api.tuning on the session's smoke run."""
from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from cogmap.measures.place_fields import (place_fields, rate_maps, spatial_information,
                                          tuning_statistics)

HALF, BINS = 10.0, 20           # 1 x 1 room-unit bins, centres at -9.5, -8.5, ..., 9.5
CENTRES = np.arange(BINS) - 9.5
BUMP, WIDTH = np.array([3.0, -2.0]), 2.0


def walks(n: int = 200, steps: int = 100, seed: int = 0) -> np.ndarray:
    """Random walks (n, steps, 2) that stay in the room: Gaussian steps of 0.7, reflected off
    the walls, from uniform starts: every bin visited, neighbouring samples correlated in time
    as along the robot's walks."""
    rng = np.random.default_rng(seed)
    path = rng.uniform(-HALF, HALF, (n, 1, 2)) + np.cumsum(rng.normal(0, 0.7, (n, steps, 2)), 1)
    folded = np.mod(path + HALF, 4 * HALF)   # reflect into [-HALF, HALF]
    return np.where(folded > 2 * HALF, 4 * HALF - folded, folded) - HALF


def units(positions: np.ndarray, noise: int = 50, seed: int = 1) -> np.ndarray:
    """(..., 2 + noise) states: tanh(x / 3) (x alone), a Gaussian bump at BUMP in (-1, 1), then
    `noise` units of pure noise."""
    x, y = positions[..., 0], positions[..., 1]
    bump = 2 * np.exp(-((x - BUMP[0]) ** 2 + (y - BUMP[1]) ** 2) / (2 * WIDTH ** 2)) - 1
    rng = np.random.default_rng(seed)
    return np.concatenate([np.tanh(x / 3)[..., None], bump[..., None],
                           rng.normal(0, 0.3, (*positions.shape[:-1], noise))], axis=-1)


@pytest.fixture(scope="module")
def known():
    positions = walks()
    states = units(positions)
    return states, positions, tuning_statistics(states, positions, BINS, HALF, shuffles=20)


def test_a_unit_of_x_alone_maps_to_its_function_of_the_bin_centre(known):
    states, positions, _ = known
    maps, occupancy = rate_maps(states, positions, BINS, HALF)
    assert maps.shape == (states.shape[-1], BINS, BINS) and occupancy.shape == (BINS, BINS)
    ramp = maps[0]
    # constant along y (rows), increasing along x (columns), the function at the bin centres:
    # a bin's mean is tanh(mean x / 3) to 0.004 (its curvature over 1 unit), and its samples'
    # mean x is off the centre by up to ~0.1 unit (measured), times a slope <= 1/3: atol 0.05
    np.testing.assert_allclose(ramp, ramp.mean(axis=0, keepdims=True).repeat(BINS, 0), atol=0.05)
    assert (np.diff(ramp, axis=1) > 0).all()
    np.testing.assert_allclose(ramp, np.tanh(CENTRES / 3)[None, :].repeat(BINS, 0), atol=0.05)


def test_occupancy_counts_every_sample_and_unvisited_bins_are_nan():
    positions = walks(20, 10)                       # 200 samples: most bins unvisited
    states = units(positions, noise=2)
    maps, occupancy = rate_maps(states, positions, BINS, HALF)
    assert occupancy.sum() == positions.shape[0] * positions.shape[1]   # counts: exact
    empty = occupancy == 0
    assert empty.any() and np.isnan(maps[:, empty]).all() and not np.isnan(maps[:, ~empty]).any()
    flat, _ = rate_maps(states.reshape(-1, 4), positions.reshape(-1, 2), BINS, HALF)
    np.testing.assert_array_equal(flat, maps)   # the same samples summed in the same order
    # one sample: its bin (x 2.5 -> column 12, y -7.2 -> row 2) holds its value, the rest NaN
    one, occ = rate_maps([[0.25]], [[2.5, -7.2]], BINS, HALF)
    assert occ[2, 12] == 1 and occ.sum() == 1 and one[0, 2, 12] == 0.25
    assert np.isnan(one).sum() == BINS * BINS - 1
    # the room's edges fall in the edge bins
    _, occ = rate_maps([[0.0], [0.0]], [[HALF, HALF], [-HALF, -HALF]], BINS, HALF)
    assert occ[-1, -1] == 1 and occ[0, 0] == 1


def test_a_bump_has_one_field_where_it_is_of_its_area(known):
    _, _, stats = known
    fields = place_fields(stats["maps"][:2], half_size=HALF)
    assert fields["count"][1] == 1
    np.testing.assert_allclose(fields["centres"][1][0], BUMP, atol=0.25)
    # the field is above half way from the floor (-1) to the peak (1): exp(-r²/2w²) > 1/2,
    # a disc of radius w sqrt(2 ln 2), area 2 pi ln 2 w² = 17.4 units²; in 1-unit bins +- 25 %
    expected = 2 * np.pi * np.log(2) * WIDTH ** 2
    assert stats["field_size"][1] == pytest.approx(expected, rel=0.25)
    # Skaggs of a Gaussian of width w in an area A: log2(A / (2 pi w²)) - 1 / ln 2 = 2.55 bits
    gaussian = np.log2((2 * HALF) ** 2 / (2 * np.pi * WIDTH ** 2)) - 1 / np.log(2)
    assert stats["info"][1] == pytest.approx(gaussian, abs=0.3)     # measured 2.39 (binned)
    assert stats["tuned"][:2].all() and stats["info"][1] > stats["info"][0] > 0.3


def test_noise_has_no_fields_and_no_more_information_than_its_shuffles(known):
    _, _, stats = known
    noise = slice(2, None)
    # a noise unit's chance bins above its median rarely join into a field of 4 bins: measured
    # 0.18 fields per unit (from its minimum instead, half its bins are above: ~8 per unit)
    assert stats["fields"][noise].mean() <= 0.3
    # its information is the shuffles' (5 % of noise units beat their 95th percentile)
    assert stats["tuned"][noise].mean() <= 0.1
    assert np.median(stats["info"][noise]) < stats["info"][0] / 3
    assert stats["share_with_field"] < 0.3 and stats["share_tuned"] < 0.15
    assert stats["mean_info"] > stats["shuffle_mean_info"]


def test_units_of_noise_beat_their_shuffles_one_time_in_twenty():
    """Samples (N, H) are permuted (no walks to roll): of 400 noise units, the share whose
    information beats the 95th percentile of its 20 shuffles is that of a 5 % test, 1 in 21
    (it would be 2 in 21 with the percentile interpolated between two shuffles)."""
    rng = np.random.default_rng(2)
    positions, noise = rng.uniform(-HALF, HALF, (8000, 2)), rng.normal(size=(8000, 400))
    stats = tuning_statistics(noise, positions, BINS, HALF, shuffles=20)
    assert stats["share_tuned"] <= 0.065                 # measured 0.045 (0.09 interpolated)
    assert stats["share_with_field"] <= 0.2              # measured 0.14


def test_spatial_information_of_constant_and_two_level_maps():
    occupancy = np.ones((BINS, BINS))
    assert spatial_information(np.full((BINS, BINS), 0.3), occupancy) == 0.0   # 0 / 0: exact
    # active (any level above its floor) in a quarter of the room, evenly visited: 2 bits
    quarter = np.where(np.arange(BINS)[None, :] < BINS // 4, 0.5, -0.5).repeat(BINS, 0)
    assert spatial_information(quarter, occupancy) == pytest.approx(2.0, abs=1e-12)
    assert spatial_information(quarter[None], occupancy).shape == (1,)


# --- on a finished run ---------------------------------------------------------------------


def test_rate_maps_fields_and_figure_of_a_smoke_run(smoke_pipeline):
    import cogmap
    from cogmap.api import tuning

    run = cogmap.load_run(smoke_pipeline)
    hidden = run.net.lstm.hidden_size
    for modality in ("vision", "map"):
        maps = tuning.rate_maps(run, modality, units=[0, 3], bins=8, n=6, steps=5)
        assert maps["maps"].shape == (2, 8, 8) and maps["units"].tolist() == [0, 3]
        assert maps["occupancy"].sum() == 6 * 5                              # counts: exact
        np.testing.assert_allclose(maps["extent"], [-run.room.half_size, run.room.half_size] * 2)
    stats = tuning.place_fields(run, "map", bins=8, n=6, steps=5, shuffles=3)
    assert stats["info"].shape == stats["fields"].shape == (hidden,)
    assert 0.0 <= stats["share_with_field"] <= 1.0 and np.isfinite(stats["shuffle_mean_info"])
    fig = tuning.rate_map_figure(run, "vision", units=5, bins=8, n=6, steps=5)
    assert isinstance(fig, Figure) and len(fig.axes) == min(5, hidden)
    bits = [float(ax.get_title().split(": ")[1].split(" bits")[0]) for ax in fig.axes]
    assert bits == sorted(bits, reverse=True)                 # the most informative first
