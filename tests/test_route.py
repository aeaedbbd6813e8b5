"""The route read off the map's drawing (cogmap.planning.route): the walls it reads, the route round them,
the steps it shares among its legs, and the leg-by-leg trial that follows it in the room."""
import numpy as np
import pytest
import torch

from cogmap.planning.route import (clear_pixels, floor_pixels, leg_steps, map_route, square_centre,
                          to_pixel, walk_straight_along)
from cogmap.sim.room import Room
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.stages.route_trials import RouteTrials
from tests.conftest import ShippedRooms, stage_on_smoke_data
from tests.test_walls import assert_on_the_floor

ROOMS = ShippedRooms("doorway", "pillar")


def route_length(start, waypoints) -> float:
    points = np.concatenate([np.asarray(start, np.float64)[None], waypoints])
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


@pytest.mark.parametrize("name", ROOMS)
def test_the_drawing_reads_walls_as_walls_and_the_square_as_floor(name):
    room = ROOMS[name]
    goal = np.array([[0.0, 3.2]]) if name == "doorway" else np.array([[-3.8, 0.0]])  # by a wall
    frame = room.external_map(goal)[0]
    floor = floor_pixels(room, frame)
    # the square's own pixels are floor; each inner wall's middle and each obstacle's centre not
    assert floor[tuple(to_pixel(room, goal)[0])]
    for a, b in room.inner_segments:
        assert not floor[tuple(to_pixel(room, (a + b)[None] / 2)[0])]
    # the border is wall, and the floor is what the room's own floor is, to a pixel's width
    assert not floor[0].any() and not floor[:, -1].any()
    grid = np.linspace(-9.0, 9.0, 37)
    points = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2)
    on_floor = floor[tuple(to_pixel(room, points).T)]
    assert on_floor[room.clear(points, 1.0)].all()
    # clearing a margin keeps a floor pixel only where every pixel that near is floor
    clear = clear_pixels(floor, 2)
    assert clear.sum() < floor.sum() and not (clear & ~floor).any()
    # the square's centre is read where it was drawn
    for position in Room().sample_positions(np.random.default_rng(0), 20):
        frame = room.external_map(position[None])[0]
        if room.clear(position[None], 1.5)[0]:
            np.testing.assert_allclose(square_centre(room, frame), position, atol=0.05)


@pytest.mark.parametrize("name", ROOMS)
def test_the_route_walks_round_the_walls_about_as_short_as_the_shortest_path(name):
    room, rng = ROOMS[name], np.random.default_rng(3)
    start, goal = room.sample_positions(rng, 200), room.sample_positions(rng, 200)
    blocked = ~room.in_sight(start, goal)
    assert blocked.sum() > 30
    frames = room.external_map(goal)
    shortest = shortest_path_lengths(room, start, goal)
    ratios = []
    for i in np.flatnonzero(blocked)[:30]:
        waypoints = map_route(room, frames[i], start[i], goal[i], clearance=1.0)
        assert len(waypoints) >= 2 and np.array_equal(waypoints[-1], goal[i])
        legs = np.concatenate([start[i][None], waypoints])
        assert room.in_sight(legs[:-1], legs[1:]).all()   # every leg in sight: none meets a wall
        ratios.append(route_length(start[i], waypoints) / shortest[i])
    # longer than the shortest path by the clearance kept from the drawn walls, most where the
    # pair is short and near a wall's end
    assert 1.0 < np.mean(ratios) < 1.35 and max(ratios) < 2.5
    # where the drawing shows the straight line on floor the route is the goal itself
    start, goal = np.array([-7.0, -7.0]), np.array([-6.0, 7.0])
    route = map_route(room, room.external_map(goal[None])[0], start, goal, 1.0)
    assert np.array_equal(route, goal[None])


def test_a_reader_that_walks_the_route_reaches_the_goal_the_straight_line_does_not():
    doorway = ROOMS["doorway"]
    start, goal = np.array([-6.0, 7.0]), np.array([6.0, 7.0])
    waypoints = map_route(doorway, doorway.external_map(goal[None])[0], start, goal, 1.0)
    path = walk_straight_along(doorway, start, waypoints, 30)
    assert path.shape == (31, 2)
    assert_on_the_floor(doorway, path[None])
    assert np.linalg.norm(path[-1] - goal) < 0.5
    assert np.abs(path[:, 1]).min() < 2.0     # through the doorway
    straight = walk_straight_along(doorway, start, goal[None], 30)
    assert np.linalg.norm(straight[-1] - goal) > 5.0   # pressed against the wall


def test_the_steps_are_shared_in_proportion_to_the_legs():
    assert leg_steps(np.zeros(2), np.array([[3.0, 0.0], [3.0, 1.0]]), 30) == [22, 8]
    assert leg_steps(np.zeros(2), np.array([[3.0, 4.0]]), 30) == [30]
    steps = leg_steps(np.zeros(2), np.random.default_rng(0).uniform(-9, 9, (5, 2)), 30)
    assert sum(steps) == 30 and min(steps) >= 0


def test_a_route_trial_executes_its_legs_in_the_room_in_t_nav_steps(make_cfg, monkeypatch):
    # (places read by dead reckoning from a pair: an untrained network's own map states do not
    # tell the doorway's two halves apart; and the start read one-step, as the vision states
    # that dead reckoning walks from are)
    stage, data = stage_on_smoke_data(make_cfg("stage=navigate", "room=doorway",
                                               "method.goal_route=from_pair",
                                               "method.goal_settle_steps=0",
                                               "method.start_feed_steps=1",
                                               "method.start_settle_steps=0"))
    room = data.room
    stage.eval()

    def no_room_geometry(*_):
        raise AssertionError("the trials asked the room where its walls are")
    monkeypatch.setattr(Room, "clear", no_room_geometry)
    trials = RouteTrials(stage, room, clearance=1.0)
    # the places a state is located at are every half unit of the room, the drawing not read:
    # the wall's line among them (multiples of 0.5, exact in floating point: compared exactly)
    assert len(trials.places) == 37 ** 2
    assert (np.abs(trials.places[np.abs(trials.places[:, 1]) > 2.5, 0]) == 0).any()
    # a start is located at one of the map's places
    with torch.no_grad():
        h = stage.net.state_of("vision", trials.sensed_vision(np.array([[-5.0, 5.0]])))[0]
    assert trials.locate(h).shape == (1, 2)
    start, goal = np.array([-6.0, 7.0]), np.array([6.0, 7.0])
    trial = trials.trial(start, room.external_map(goal[None])[0])
    assert trial["path"].shape == (stage.steps + 1, 2)
    assert trial["motions"].shape == (stage.steps, 2)
    assert len(trial["waypoints"]) >= 2   # the goal last, read from its square on the map
    np.testing.assert_allclose(trial["waypoints"][-1], goal, atol=0.05)
    np.testing.assert_allclose(trial["path"][0], start)
    assert_on_the_floor(room, trial["path"][None])
    # the path is the legs' motions, executed with the walls stopping them
    moved = [trial["path"][0][None]]
    for motion in trial["motions"]:
        moved.append(room.move(moved[-1], motion[None]))
    np.testing.assert_allclose(np.concatenate(moved), trial["path"], atol=1e-6)
