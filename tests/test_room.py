"""A room is a config: a larger room keeps the paper's layout in proportion unless it says
otherwise, a room that does not fit its walls is refused in one line, and the whole pipeline runs
in conf/room/large.yaml's 30 x 30 room."""
from __future__ import annotations

import json

import numpy as np
import pytest

from cogmap.errors import CogmapError
from cogmap.sim import Room, random_destination_walk
from cogmap.sim.external_map import map_background
from tests.conftest import run_smoke_pipeline

PAPER = Room()
LARGE = Room(half_size=15.0)


def test_a_room_that_leaves_the_positions_unset_gets_the_papers_layout_in_proportion():
    assert Room(half_size=10) == PAPER  # the paper's numbers, exactly
    assert LARGE.corners == ((-15.0, 15.0), (15.0, 15.0), (-15.0, -15.0), (15.0, -15.0))
    for name in ("sound_sources", "bumps", "correspondence_positions"):
        # exact: the room scales the paper's layout by this same factor
        np.testing.assert_array_equal(np.asarray(getattr(LARGE, name)),
                                      1.5 * np.asarray(getattr(PAPER, name)))
    # lengths stay in room units
    assert (LARGE.bump_radius, LARGE.step_length, LARGE.corner_width) == (3.0, 1.0, 3.0)
    # positions that are set are room units, whatever the size
    assert Room(half_size=15, bumps=[[1, 2]]).bumps == ((1.0, 2.0),)


@pytest.mark.parametrize("fields, message", [
    ({"half_size": 15, "corners": PAPER.corners},
     "room.corners=[[-10, 10], [10, 10], [-10, -10], [10, -10]]: must be the room's four corners "
     "(+-15, +-15), each once; leave it unset for (-h, h), (h, h), (-h, -h), (h, -h)"),
    ({"corners": [[-10, 10], [10, 10], [-10, 10], [10, -10]]},
     "room.corners=[[-10, 10], [10, 10], [-10, 10], [10, -10]]: must be the room's four corners "
     "(+-10, +-10), each once; leave it unset for (-h, h), (h, h), (-h, -h), (h, -h)"),
    ({"bumps": [[9, 9], [10.5, 0]]}, "room.bumps: [10.5, 0] is outside the room (|x|, |y| <= half_size = 10)"),
    ({"sound_sources": [[0, -11]]},
     "room.sound_sources: [0, -11] is outside the room (|x|, |y| <= half_size = 10)"),
    ({"half_size": 4, "correspondence_positions": [[5, 0]]},
     "room.correspondence_positions: [5, 0] is outside the room (|x|, |y| <= half_size = 4)"),
    ({"bumps": [1, 2]}, "room.bumps=[1, 2]: must be a list of [x, y] points"),
    ({"corner_colors": [[1, 0, 0]]}, "room.corner_colors=[[1, 0, 0]]: must be four [r, g, b] "
                                     "colors, one per corner"),
    ({"half_size": -1}, "room.half_size=-1: must be a number > 0"),
    ({"walk_margin": 9.5}, "room.walk_margin=9.5: the area inside it must be wider than two steps "
                           "(half_size - walk_margin > step_length)"),
])
def test_a_room_that_does_not_fit_its_walls_is_refused_in_one_line(fields, message):
    with pytest.raises(CogmapError) as err:
        Room(**fields)
    assert str(err.value) == message


def test_the_sensors_and_the_walk_follow_the_rooms_size():
    rng = np.random.default_rng(0)
    pos, _ = random_destination_walk(LARGE, rng, 50, 100)
    assert np.abs(pos).max() > 12.0 and np.abs(pos).max() <= 15.0 - LARGE.walk_margin
    moved = LARGE.move([[14.5, -14.5]], [[2.0, -2.0]])[0]
    assert 14.99 < moved[0] < 15.0 and -15.0 < moved[1] < -14.99  # the walls at +-15 stop it
    # Column 7 looks along azimuth 45 deg, into the north-east corner: its landmark (blue) fills
    # the view high above the horizon from near it, and lower down from the centre, where the
    # far corner of the larger room stays below row 6 (in the paper's room it reaches it).
    near, centre = LARGE.vision([[13.0, 13.0], [0.0, 0.0]])
    for r, g, b in (near[:, 4, 7], centre[:, 8, 7]):
        assert b > 0.5 and r < 0.1 and g < 0.1
    np.testing.assert_allclose(centre[:, 6, 7], LARGE.sky_color, atol=1e-6)
    assert not np.allclose(PAPER.vision([[0.0, 0.0]])[0][:, 6, 7], PAPER.sky_color, atol=0.05)
    # The same 64 x 64 map of the larger room: the same plan, the square at the same pixels for
    # the same place in proportion (a square as large in proportion, too)
    np.testing.assert_array_equal(map_background(LARGE), map_background(PAPER))
    scaled = Room(half_size=15.0, map_square_size=3.0)
    np.testing.assert_allclose(scaled.external_map([[7.5, -12.0]]),
                               PAPER.external_map([[5.0, -8.0]]), atol=1e-5)
    # hearing and touch are read where the large room puts its sources and bumps
    assert LARGE.touch([LARGE.bumps[3]])[0, 3] == pytest.approx(1.0, abs=1e-6)
    assert LARGE.hearing([LARGE.sound_sources[0]])[0, 0] == pytest.approx(1.0, abs=1e-3)


@pytest.mark.slow  # a whole smoke pipeline: 30-60 s on two cores
def test_the_pipeline_runs_in_the_large_room(tmp_path, data_dir):
    # (vision and the map alone: hearing and touch in the large room are
    # test_the_sensors_and_the_walk_follow_the_rooms_size's)
    run = tmp_path / "large"
    summary = run_smoke_pipeline(run, data_dir, "room=large", "modalities=[vision,map]")
    assert list(summary) == ["pretrain", "map", "navigate"]
    assert (run / "report.md").is_file()
    saved = (run / "navigate" / "config.yaml").read_text()
    assert "half_size: 15.0" in saved
    # the walks spread over the larger room, and the navigation test's robot stays inside it
    walks = [np.load(run / stage / "states.npz")[f"{modality}_positions"]
             for stage, modality in (("pretrain", "vision"), ("map", "map"))]
    assert max(np.abs(w).max() for w in walks) > 10.0
    assert max(np.abs(w).max() for w in walks) <= 15.0 - LARGE.walk_margin
    path = np.load(run / "navigate" / "states.npz")["nav_path"]
    assert 10.0 < np.abs(path).max() < 15.0
    metrics = json.loads((run / "navigate" / "metrics.json").read_text())
    # the walk-to-the-centre baseline is measured in this room (about 1.5 x the paper room's)
    assert metrics["baseline_to_centre_error_mean"] > 7.0
