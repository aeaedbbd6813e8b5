"""The walk models (cogmap/sim/walk_models.py, conf/walk/): each moves as its parameters say,
stays on the floor, and its motions are its displacements; the paper's walk is unchanged, and
its data keys as it always has."""
from __future__ import annotations

import numpy as np
import pytest
from hydra.utils import instantiate

from cogmap.config.walks import shipped_walk, shipped_walk_names
from cogmap.data import generate
from cogmap.errors import CogmapError
from cogmap.sim import Room, random_destination_walk
from cogmap.sim.walk_models import (RandomDestinationWalk, SmoothTurningWalk, VariableSpeedWalk,
                                    WallFollowingWalk, arc_length, square_point)

ROOM = Room()
STEPS = 200


def walk(name: str, seed: int = 0, n: int = 20, start="uniform", room: Room = ROOM):
    return shipped_walk(name)(room, np.random.default_rng(seed), n, STEPS, start)


def step_lengths(motions: np.ndarray) -> np.ndarray:
    return np.linalg.norm(motions, axis=-1)


def test_every_shipped_walk_stays_in_the_room_and_moves_by_its_motions():
    assert shipped_walk_names()[0] == "random_destination"
    assert set(shipped_walk_names()) == {"random_destination", "variable_speed",
                                         "smooth_turning", "wall_following", "mixed"}
    for name in shipped_walk_names():
        positions, motions = walk(name)
        assert positions.shape == (20, STEPS + 1, 2) and motions.shape == (20, STEPS, 2)
        assert positions.dtype == motions.dtype == np.float32
        # the contract: motions are the float32 positions' own differences, bit for bit
        assert np.array_equal(motions, np.diff(positions, axis=1)), name
        assert np.abs(positions).max() <= ROOM.half_size - ROOM.wall_clearance, name
        again, _ = walk(name)
        assert np.array_equal(positions, again), name   # a seed gives the same walks
        assert not np.array_equal(positions, walk(name, seed=1)[0]), name


def test_the_papers_walk_is_the_random_destination_walk_and_keys_its_data_as_before():
    a = RandomDestinationWalk()(ROOM, np.random.default_rng(3), 5, 50)
    b = random_destination_walk(ROOM, np.random.default_rng(3), 5, 50)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert np.allclose(step_lengths(a[1]), ROOM.step_length, atol=1e-5)
    assert generate.walk_spec(None) == generate.walk_spec(RandomDestinationWalk()) == {}
    assert generate.walk_spec(VariableSpeedWalk())["walk"]["walk"] == "VariableSpeedWalk"


def test_variable_speed_steps_cover_their_range():
    _, motions = walk("variable_speed")
    steps = step_lengths(motions)
    walk_model = shipped_walk("variable_speed")
    assert steps.min() >= walk_model.min_step - 1e-4 and steps.max() <= walk_model.max_step + 1e-4
    # uniform over [0.25, 2]: mean 1.125, sd 0.51 (tolerances: 4,000 draws)
    assert steps.mean() == pytest.approx(1.125, abs=0.05) and steps.std() > 0.4
    with pytest.raises(CogmapError, match="max_step=12"):
        VariableSpeedWalk(max_step=12)(ROOM, np.random.default_rng(0), 2, 5)
    with pytest.raises(CogmapError, match="min_step <= max_step"):
        VariableSpeedWalk(min_step=2, max_step=1)


def test_smooth_turning_drifts_its_heading_and_turns_away_from_the_walls():
    positions, motions = walk("smooth_turning")
    steps = step_lengths(motions)
    model = shipped_walk("smooth_turning")
    moving = steps > 0
    assert steps[moving].min() >= model.min_speed - 1e-4 and steps.max() <= model.max_speed + 1e-4
    assert steps.mean() == pytest.approx(model.speed, abs=0.15)
    heading = np.arctan2(motions[..., 1], motions[..., 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading, axis=1))))
    # most steps turn a little (not a straight walk, not a random one: a random heading would
    # turn 90 degrees on average)
    assert np.deg2rad(10) < np.median(turn) < np.deg2rad(50)
    # the turns away from the walls keep every position within the walk's margin
    assert np.abs(positions).max() <= ROOM.half_size - ROOM.walk_margin + 1e-4


def test_wall_following_keeps_near_the_outer_walls_and_refuses_a_walled_room():
    positions, motions = walk("wall_following")
    model = shipped_walk("wall_following")
    to_wall = ROOM.half_size - np.abs(positions).max(axis=-1)
    assert to_wall.min() >= model.distance - model.band - 1e-4
    assert to_wall.max() <= model.distance + model.band + 1e-4
    assert step_lengths(motions).mean() == pytest.approx(model.step, abs=0.1)
    # a walk put in the middle starts at the path's nearest point
    centre_start = np.zeros((3, 2)) + [[2.0, -1.0]]
    start, _ = model(ROOM, np.random.default_rng(0), 3, 5, centre_start)
    inset = ROOM.half_size - model.distance
    assert np.allclose(np.abs(start[:, 0]).max(axis=-1), inset, atol=model.band + 1e-4)
    walled = Room(inner_walls=[[[0.0, -10.0], [0.0, -2.0]]])
    with pytest.raises(CogmapError, match="without inner walls"):
        model(walled, np.random.default_rng(0), 2, 5)


def test_the_square_path_and_its_arc_length_are_inverse():
    s = np.linspace(0, 8 * 7.0, 57, endpoint=False)
    points = square_point(s, 7.0, 7.0)
    assert np.allclose(np.abs(points).max(axis=-1), 7.0)
    np.testing.assert_allclose(arc_length(points, 7.0), s, atol=1e-9)


def test_a_walk_is_chosen_by_config_and_keys_its_own_data(make_cfg):
    from cogmap.commands.train import stage_datamodule
    cfg = make_cfg("stage=pretrain", "walk=smooth_turning", "data.walk.turn_sd=0.3")
    model = instantiate(cfg.data.walk)
    assert isinstance(model, SmoothTurningWalk) and model.turn_sd == 0.3
    data = stage_datamodule(cfg, instantiate(cfg.room))
    assert data.walk == model and data.spec("train")["walk"] == model.spec()
    # the paper's walk keys its data as before walk models were options
    paper = stage_datamodule(make_cfg("stage=pretrain", "method=paper"), instantiate(cfg.room))
    assert isinstance(paper.walk, RandomDestinationWalk) and "walk" not in paper.spec("train")
    assert isinstance(instantiate(make_cfg("walk=wall_following").data.walk), WallFollowingWalk)


def test_a_mixed_walk_draws_each_walk_by_one_of_its_models():
    model = shipped_walk("mixed")
    assert model.walks == ("random_destination", "variable_speed", "smooth_turning",
                           "wall_following")
    positions, motions = walk("mixed", n=200)
    steps = step_lengths(motions)
    unit = np.isclose(steps, 1.0, atol=1e-4).all(axis=1)            # random_destination's
    near_wall = (ROOM.half_size - np.abs(positions).max(-1) <= 2.0 + 1e-4).all(axis=1)
    assert 30 < unit.sum() < 70 and 30 < (near_wall & ~unit).sum() < 80   # about 50 each
    assert [w["walk"] for w in model.spec()["walks"]] == [
        "RandomDestinationWalk", "VariableSpeedWalk", "SmoothTurningWalk", "WallFollowingWalk"]
    with pytest.raises(CogmapError, match="no mixture"):
        type(model)(walks=("mixed",))


def test_a_mixed_walk_in_a_walled_room_leaves_out_the_models_that_cannot_walk_it():
    walled = Room(inner_walls=[[[0.0, -10.0], [0.0, -2.0]]])
    model = shipped_walk("mixed")
    assert model.refusal(ROOM) is None and model.refusal(walled) is None
    positions, motions = walk("mixed", n=200, room=walled)
    # no walk keeps to the band along the outer walls that wall_following keeps to
    to_wall = walled.half_size - np.abs(positions).max(axis=-1)
    assert not (to_wall.max(axis=1) <= 2.0 + 1e-4).any()
    assert np.array_equal(motions, np.diff(positions, axis=1))
    only = type(model)(walks=("wall_following",))
    with pytest.raises(CogmapError, match="none of wall_following can walk this room"):
        only(walled, np.random.default_rng(0), 2, 5)
