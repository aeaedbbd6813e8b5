"""What a user can get wrong outside a config's keys, each refused in one line that names it:
numbers that are not finite, arrays that are not numbers, a negative seed, an override Hydra
cannot parse; and a goal no path reaches, whose shortest path is infinite, not straight."""
from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from cogmap.api import inputs, walks
from cogmap.commands.train import main as train_main
from cogmap.commands.world import main as world_main
from cogmap.errors import CogmapError
from cogmap.measures.around_walls import around_walls
from cogmap.sim import Room
from cogmap.sim.room import MAX_WALLS
from cogmap.sim.shortest_path import shortest_path_lengths
from tests.conftest import run_command

NAN, INF = float("nan"), float("inf")
PAIRS = [[5.0, 5.0], [-5.0, 5.0], [5.0, -5.0], [-5.0, -5.0]]


@pytest.mark.parametrize("field, value", [
    ("correspondence_positions", [[NAN, 0.0], *PAIRS[1:]]),
    ("inner_walls", [[[0.0, 0.0], [NAN, 1.0]]]),
    ("obstacles", [[0.0, 0.0, INF, 1.0]]),
    ("half_size", INF),
    ("walk_margin", NAN),
])
def test_a_room_field_that_is_not_finite_is_refused_by_its_name(field, value):
    with pytest.raises(CogmapError, match=rf"^room\.{field}=.*: must be finite numbers"):
        Room(**{field: value})


@pytest.mark.parametrize("positions, said", [
    ([[NAN, 0.0]], "finite"), ([[0.0, INF]], "finite"),
    ([["a", "b"]], "numbers in room units"), ([[0.0, 1.0], [2.0]], "numbers in room units"),
    (np.zeros((0, 2)), "positions (N, 2)"),
])
def test_api_places_that_are_not_finite_numbers_are_one_line(positions, said):
    with pytest.raises(CogmapError, match=r"^goals: ") as refused:
        inputs.places("goals", positions, Room())
    assert said in str(refused.value) and "\n" not in str(refused.value)


def test_api_walks_with_a_motion_that_is_not_finite_are_one_line():
    positions = np.zeros((1, 3, 2), np.float32)
    motions = np.array([[[0.0, NAN], [0.0, 0.0]]])
    with pytest.raises(CogmapError, match=r"^motions: every motion must be a finite number"):
        inputs.walks(positions, motions, Room())


@pytest.mark.parametrize("args, said", [(dict(n=0), "n=0"), (dict(n=2, steps=-1), "steps=-1"),
                                        (dict(n=2.5), "n=2.5"), (dict(n=2, seed=-5), "seed=-5")])
def test_drawing_no_walks_or_a_negative_seed_is_one_line(args, said):
    run = SimpleNamespace(room=Room(), config=SimpleNamespace(data=SimpleNamespace(steps=5)))
    with pytest.raises(CogmapError, match=rf"^{said}: must be a whole number"):
        walks.draw_walks(run, **args)


def test_the_world_refuses_a_negative_seed_as_argparse_does(tmp_path):
    result = run_command(world_main, "--seed", "-5", cwd=tmp_path)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "--seed: '-5': a whole number >= 0" in result.stderr


@pytest.mark.parametrize("override", ["+ключ=1", "seed=٣", "seed=[1"])
def test_an_override_hydra_cannot_parse_is_cogmaps_one_line(override, tmp_path):
    result = run_command(train_main, override, cwd=tmp_path)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"cogmap: error: {override}: not an override Hydra can read")


def test_a_goal_walled_off_has_an_infinite_shortest_path_and_the_report_says_so():
    sealed = Room(inner_walls=[[[-10.0, 0.0], [10.0, 0.0]]], correspondence_positions=PAIRS)
    start, goal = np.array([[0.0, 5.0], [0.0, 5.0]]), np.array([[0.0, -5.0], [2.0, 5.0]])
    lengths = shortest_path_lengths(sealed, start, goal)
    assert np.isinf(lengths[0]) and lengths[1] == pytest.approx(2.0, abs=1e-9)
    path = np.repeat(start[:1, None], 4, axis=1)   # stays at its start: never reaches
    walls = around_walls(sealed, path, goal[:1])
    assert walls["unreachable"] == 1 and walls["shortest_path_mean"] is None
    # exact: no trial reaches its goal, so every term of the mean is the constant 0
    assert walls["controllers"]["navigation"]["spl"] == 0.0


def test_a_room_of_more_walls_than_a_room_holds_is_refused_before_it_is_composed(tmp_path):
    walls = [[[x / 20 - 8, 1.0], [x / 20 - 7.9, 1.0]] for x in range(MAX_WALLS + 1)]
    with pytest.raises(CogmapError, match=rf"^room: {MAX_WALLS + 1} inner walls and obstacles; "
                                          rf"at most {MAX_WALLS}"):
        Room(inner_walls=walls, correspondence_positions=PAIRS)
    (tmp_path / "conf" / "room").mkdir(parents=True)
    many = [[[x / 1000 - 8, 1.0], [x / 1000 - 7.99, 1.0]] for x in range(10_000)]
    (tmp_path / "conf" / "room" / "big.yaml").write_text(
        f"defaults:\n  - fields\n  - _self_\ninner_walls: {json.dumps(many)}\n")
    result = run_command(train_main, "stage=pretrain", "room=big",
                         f"hydra.searchpath=[file://{tmp_path / 'conf'}]", cwd=tmp_path)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "holds 10000 inner walls and obstacles; a room holds at most" in lines[0]
