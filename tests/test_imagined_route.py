"""The route planned by imagined legs (cogmap.planning.imagined_route), with a stand-in for the trained
network whose state is the place itself: an imagination that knows the walls finds the way
through the doorway, one that does not plans the straight line."""
import numpy as np
import pytest
import torch

from cogmap.commands.world import load_room
from cogmap.errors import CogmapError
from cogmap.planning.imagined_route import ImaginedRoutes, pulled_straight, shortest_chain
from cogmap.planning.route import square_centre, walk_straight_along

DOORWAY = load_room("doorway")


class PlaceImagination:
    """Internal simulation whose state h is the place (x, y): Gen^nav heads straight for the
    goal state, at most a unit per axis a step, and the imagined robot moves through walls or,
    knowing them, is stopped by them as the robot is."""

    def __init__(self, room, knows_walls: bool):
        self.room, self.knows_walls = room, knows_walls

    def navigate(self, goal_h, start, steps):
        h, hs = start[0].double().numpy(), []
        for _ in range(steps):
            motion = np.clip(goal_h.double().numpy() - h, -1.0, 1.0)
            h = self.room.move(h, motion) if self.knows_walls else h + motion
            hs.append(np.asarray(h, np.float64))
        return {"h": torch.as_tensor(np.stack(hs, 1))}


class PlaceStage:
    steps = 30

    def __init__(self, room, knows_walls: bool):
        self.room, self.net = room, PlaceImagination(room, knows_walls)

    def place_state(self, frames):
        h = torch.as_tensor(np.stack([square_centre(self.room, f) for f in frames.numpy()]))
        return h, torch.zeros_like(h)

    def settle(self, state):
        return state[0]

    def goal_state(self, frames):
        return self.settle(self.place_state(frames))


class PlaceTrials:
    device = "cpu"

    def __init__(self, room, knows_walls: bool):
        self.room, self.stage = room, PlaceStage(room, knows_walls)

    def locate(self, h):
        return np.asarray(h, np.float64)


def plan(knows_walls: bool, start, goal, places: str = "drawing"):
    routes = ImaginedRoutes(PlaceTrials(DOORWAY, knows_walls), places=places)
    start, goal = np.asarray(start, np.float64), np.asarray(goal, np.float64)
    state = (torch.as_tensor(start[None]), torch.zeros(1, 2))
    return routes, routes.plan(state, start, DOORWAY.external_map(goal[None])[0], goal)


def test_an_imagination_that_knows_the_walls_plans_through_the_doorway():
    routes, waypoints = plan(True, [-6.0, 7.0], [6.0, 7.0])
    assert len(waypoints) >= 2
    np.testing.assert_allclose(waypoints[-1], [6.0, 7.0], atol=0.05)
    assert np.abs(waypoints[:, 1]).min() < 2.0           # a bend by the doorway
    # walked straight from bend to bend in T_nav steps, the route reaches the goal
    path = walk_straight_along(DOORWAY, np.array([-6.0, 7.0]), waypoints, 30)
    assert np.linalg.norm(path[-1] - [6.0, 7.0]) < 1.0
    # the places' legs: those through the wall imagined short of their end, the rest open
    a, b = np.nonzero(np.linalg.norm(routes.nodes[:, None] - routes.nodes[None], axis=-1) <= 4.5)
    keep = a != b
    in_sight = DOORWAY.in_sight(routes.nodes[a[keep]], routes.nodes[b[keep]])
    opened = routes.open[a[keep], b[keep]]
    ends = routes.nodes[a[keep]], routes.nodes[b[keep]]
    crossing = ends[0][:, 0] * ends[1][:, 0] < 0
    by_the_wall = crossing & (np.abs(ends[0][:, 1]) >= 4) & (np.abs(ends[1][:, 1]) >= 4)
    assert by_the_wall.sum() > 10 and not opened[by_the_wall].any()
    assert opened[in_sight & ~crossing].all()


def test_the_places_are_the_grid_points_the_drawing_shows_as_floor(monkeypatch):
    """The planner's places are read off the map's drawing, the room's own geometry not asked:
    the points the doorway's wall covers are left out, the doorway's kept; 'square' keeps every
    point of the grid."""
    def no_room_geometry(*_):
        raise AssertionError("the planner asked the room where its walls are")
    monkeypatch.setattr(type(DOORWAY), "clear", no_room_geometry)
    drawn = ImaginedRoutes(PlaceTrials(DOORWAY, True)).nodes
    square = ImaginedRoutes(PlaceTrials(DOORWAY, True), places="square").nodes
    assert len(square) == 81                      # every 2 units from -8 to 8
    on_the_wall = square[(square[:, 0] == 0) & (np.abs(square[:, 1]) >= 2)]
    assert len(on_the_wall) == 8
    drawn_set = {tuple(p) for p in drawn}
    assert drawn_set == {tuple(p) for p in square} - {tuple(p) for p in on_the_wall}
    assert (0.0, 0.0) in drawn_set                # the doorway
    with pytest.raises(CogmapError, match="places='map'"):
        ImaginedRoutes(PlaceTrials(DOORWAY, True), places="map")


def test_points_on_the_wall_are_stepping_stones_through_it():
    """With places on the wall's line too, even an imagination that knows the walls plans
    through the wall: a walk stopped at the wall ends at a place, and from there it steps on."""
    _, waypoints = plan(True, [-6.0, 7.0], [6.0, 7.0], places="square")
    legs = np.concatenate([[[-6.0, 7.0]], waypoints])
    assert not DOORWAY.in_sight(legs[:-1], legs[1:]).all()
    assert np.abs(waypoints[:, 1]).min() > 4.0            # nowhere near the doorway


def test_both_ways_keeps_the_legs_imagined_complete_in_either_direction():
    """both_ways: a leg is open only where the imagination completes it from each end; a place
    on the wall's line, whose state the stand-in puts exactly on the line, still joins both sides."""
    one_way = ImaginedRoutes(PlaceTrials(DOORWAY, True), places="square")
    both = ImaginedRoutes(PlaceTrials(DOORWAY, True), places="square", both_ways=True)
    np.testing.assert_array_equal(both.open, one_way.open & one_way.open.T)
    assert (one_way.open & ~one_way.open.T).any()     # a leg into the wall's point, not out of it
    assert not (both.open & ~both.open.T).any()


def test_an_imagination_that_walks_through_walls_plans_through_the_wall():
    _, waypoints = plan(False, [-6.0, 7.0], [6.0, 7.0])
    legs = np.concatenate([[[-6.0, 7.0]], waypoints])
    assert not DOORWAY.in_sight(legs[:-1], legs[1:]).all()
    assert np.abs(waypoints[:, 1]).min() > 4.0            # nowhere near the doorway


def test_a_goal_in_sight_is_reached_along_the_straight_line():
    _, waypoints = plan(True, [-6.0, 7.0], [-6.0, -7.0])
    np.testing.assert_allclose(waypoints, [[-6.0, -7.0]], atol=0.05)   # bends pulled straight
    _, waypoints = plan(True, [-6.0, 7.0], [-5.0, 4.0])
    np.testing.assert_allclose(waypoints, [[-5.0, 4.0]], atol=0.05)    # one leg


def test_a_chain_is_pulled_straight_where_its_bends_lie_near_the_line():
    chain = np.array([[0.0, 0.0], [2.0, 0.3], [4.0, -0.2], [6.0, 0.0], [6.0, 4.0]])
    np.testing.assert_allclose(pulled_straight(chain, 0.5), chain[[0, 3, 4]])
    np.testing.assert_allclose(pulled_straight(chain, 0.0), chain)


def test_the_shortest_chain_takes_the_short_way_and_says_when_there_is_none():
    points = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, -3.0], [2.0, 0.0], [0.0, 0.0]])
    legs = np.zeros((5, 5), bool)
    legs[0, [1, 2]] = legs[1, 3] = legs[2, 3] = True
    assert shortest_chain(points, legs, 0, 3) == [0, 1, 3]
    legs[0, 4] = legs[4, 3] = True      # a leg of no length (a start on a place) is a leg
    assert shortest_chain(points, legs, 0, 3) == [0, 4, 3]
    legs[:] = False
    legs[0, 1] = legs[2, 3] = True
    assert shortest_chain(points, legs, 0, 3) is None
