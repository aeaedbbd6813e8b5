"""The route planned by internal simulation (cogmap.planning.imagined_route), with a stand-in for
the trained network whose state is the place itself: an imagination that knows the walls finds the
way through the doorway and round the pillar, every point of the grid a place, one that does not
plans the straight line."""
import numpy as np
import pytest
import torch

import cogmap.planning.imagined_route as imagined_route
from cogmap.errors import CogmapError
from cogmap.planning.imagined_route import ImaginedRoutes
from cogmap.planning.route import leg_steps, square_centre
from tests.conftest import ShippedRooms

ROOMS = ShippedRooms("doorway", "pillar")


def toward(goal: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The stand-in Gen^nav's motion: straight for the goal, at most 0.95 units long (not a unit: a
    step from a place of the grid would end on the pillar's face exactly, where float rounding
    decides whether the next step is stopped)."""
    off = goal - at
    return off / np.maximum(1.0, np.linalg.norm(off, axis=-1, keepdims=True) / 0.95)


def walked(room, start, waypoints, total: int = 30) -> np.ndarray:
    """The route walked in the room by the stand-in's Gen^nav, leg by leg, T_nav shared among the
    legs as the navigate stage shares it: the path's last point."""
    at = np.asarray(start, np.float64)[None]
    for waypoint, steps in zip(waypoints, leg_steps(start, waypoints, total)):
        for _ in range(steps):
            at = room.move(at, toward(waypoint[None], at))
    return at[0]


class PlaceImagination:
    """Internal simulation whose state h is the place (x, y): Gen^nav heads straight for the
    goal state, at most a unit a step (`toward`), and the imagined robot moves through walls or,
    knowing them, is stopped by them as the robot is."""

    def __init__(self, room, knows_walls: bool):
        self.room, self.knows_walls = room, knows_walls
        self.legs = 0

    def navigate(self, goal_h, start, steps):
        self.legs += len(goal_h)
        h, hs, motions, moves = start[0].double().numpy(), [], [], []
        for _ in range(steps):
            motion = toward(goal_h.double().numpy(), h)
            moved = self.room.move(h, motion) - h if self.knows_walls else motion
            h = h + moved
            hs.append(np.asarray(h, np.float64))
            motions.append(motion)
            moves.append(moved)
        h = torch.as_tensor(np.stack(hs, 1))
        return {"h": h, "motions": torch.as_tensor(np.stack(motions, 1)),
                "moved": torch.as_tensor(np.stack(moves, 1)),
                "state": (h[:, -1], torch.zeros_like(h[:, -1]))}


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
    """RouteTrials' part the planner uses: its stage, room and locate (the place is the state)."""
    device = "cpu"

    def __init__(self, room, knows_walls: bool):
        self.room, self.stage = room, PlaceStage(room, knows_walls)

    def locate(self, h):
        return np.asarray(h, np.float64)


def plan(knows_walls: bool, start, goal, places: str = "grid", room: str = "doorway", spacing=2.5,
         **options):
    """The stand-in's route; its places every 2.5 units, so that none is a wall's end (a leg
    that only grazes one is walked or stopped by float rounding)."""
    routes = ImaginedRoutes(PlaceTrials(ROOMS[room], knows_walls), places=places, spacing=spacing,
                            **options)
    start, goal = np.asarray(start, np.float64), np.asarray(goal, np.float64)
    state = (torch.as_tensor(start[None]), torch.zeros(1, 2))
    goal_h = torch.as_tensor(goal[None])
    return routes, routes.plan(state, start, goal_h)


def legs_of(start, waypoints):
    legs = np.concatenate([[start], waypoints])
    return legs[:-1], legs[1:]


def crossing_heights(start, waypoints) -> np.ndarray:
    """Where the route's legs cross the doorway room's wall line x = 0: their y there."""
    a, b = legs_of(start, waypoints)
    cross = (a[:, 0] < 0) != (b[:, 0] < 0)
    t = a[cross, 0] / (a[cross, 0] - b[cross, 0])
    return a[cross, 1] + t * (b[cross, 1] - a[cross, 1])


def test_an_imagination_that_knows_the_walls_plans_through_the_doorway():
    """Every point of the grid is a place, those on the wall's line too: a walk stopped at the
    wall arrives at one, and the next walk, imagined on from the state it stopped in, is stopped
    again, so the route goes through the doorway and not through the wall."""
    routes, waypoints = plan(True, [-6.0, 7.0], [6.0, 7.0])
    # (the grid's points are multiples of 2.5, exact in floating point: compared exactly)
    assert len(routes.nodes) == 49                        # every 2.5 units from -7.5 to 7.5
    assert ((routes.nodes[:, 0] == 0) & (np.abs(routes.nodes[:, 1]) >= 2)).sum() == 6
    assert len(waypoints) >= 2
    np.testing.assert_allclose(waypoints[-1], [6.0, 7.0], atol=1e-9)
    assert np.abs(crossing_heights([-6.0, 7.0], waypoints)).max() <= 2.5   # at the doorway
    # walked from bend to bend in T_nav steps, the route reaches the goal
    assert np.linalg.norm(walked(ROOMS["doorway"], [-6.0, 7.0], waypoints) - [6.0, 7.0]) < 1.0


def test_a_leg_the_walls_stopped_has_not_arrived_however_near_it_ends():
    """With a tolerance wide enough that a walk stopped on the near side of the wall is located
    "at" the place just behind it, only the share of the motion the walls stopped tells that it
    did not get there: counted, the route goes through the doorway; ignored, through the wall."""
    start, goal = [-2.0, 7.0], [2.0, 7.0]
    _, through = plan(True, start, goal, tolerance=2.5, absorbed=np.inf)
    np.testing.assert_allclose(through, [goal])               # one leg, through the wall
    routes, round_it = plan(True, start, goal, tolerance=2.5)
    assert routes.absorbed < 1.0 and len(round_it) > 1
    # down the wall to the doorway (|y| < 2) and up again: walked, it reaches the goal
    assert np.abs(round_it[:, 1]).min() < 2.0
    assert np.linalg.norm(walked(ROOMS["doorway"], start, round_it) - goal) < 1.0
    assert np.linalg.norm(walked(ROOMS["doorway"], start, through) - goal) > 1.5


def test_round_the_pillar_no_route_stands_inside_it():
    """The places inside the pillar are on the grid; no imagined walk arrives at them, so which
    places are floor is found by imagination and the route goes round."""
    routes, waypoints = plan(True, [-6.0, 0.5], [6.0, -0.5], room="pillar")
    inside = (np.abs(routes.nodes) < 3).all(axis=1)
    assert inside.sum() == 9                           # every 2.5 units from -2.5 to 2.5
    assert len(waypoints) >= 2
    assert not (np.abs(waypoints[:-1]) < 3 - 1e-6).all(axis=1).any()
    assert np.linalg.norm(walked(ROOMS["pillar"], [-6.0, 0.5], waypoints) - [6.0, -0.5]) < 1.0


def test_the_planner_reads_neither_the_drawing_nor_the_rooms_walls(monkeypatch):
    """places='grid': the route is found with the room's geometry and the drawing's reader out
    of reach (the stand-in network reads the square for itself); 'drawing' leaves out the
    points the drawn wall covers, and another name is refused."""
    def no_reading(*_, **__):
        raise AssertionError("the planner read the room's walls or the drawing")
    monkeypatch.setattr(type(ROOMS["doorway"]), "clear", no_reading)
    monkeypatch.setattr(imagined_route, "drawn_floor_at", no_reading)
    _, waypoints = plan(True, [-6.0, 7.0], [6.0, 7.0])
    assert np.abs(crossing_heights([-6.0, 7.0], waypoints)).max() <= 2.5
    monkeypatch.undo()
    # (the default grid's points are multiples of 2, exact in floating point: compared exactly)
    drawn = ImaginedRoutes(PlaceTrials(ROOMS["doorway"], True), places="drawing").nodes
    assert len(drawn) == 73 and not ((drawn[:, 0] == 0) & (np.abs(drawn[:, 1]) >= 2)).any()
    with pytest.raises(CogmapError, match="places='map'"):
        ImaginedRoutes(PlaceTrials(ROOMS["doorway"], True), places="map")


def test_an_imagination_that_walks_through_walls_plans_through_the_wall():
    _, waypoints = plan(False, [-6.0, 7.0], [6.0, 7.0])
    assert np.abs(crossing_heights([-6.0, 7.0], waypoints)).min() > 4.0   # nowhere near the doorway


def test_a_goal_in_sight_is_reached_along_the_straight_line():
    _, waypoints = plan(True, [-6.0, 7.0], [-6.0, -7.0])
    # legs of at most `reach` by the places nearest the line, walked to the goal
    assert np.abs(waypoints[:, 0] + 6.0).max() <= 1.25
    assert np.linalg.norm(walked(ROOMS["doorway"], [-6.0, 7.0], waypoints) - [-6.0, -7.0]) < 1.0
    _, waypoints = plan(True, [-6.0, 7.0], [-5.0, 4.0])
    np.testing.assert_allclose(waypoints, [[-5.0, 4.0]], atol=1e-9)    # one leg


def test_a_goal_no_imagined_walk_arrives_at_leaves_the_goal_alone():
    """A goal walled off in the imagination (inside the pillar) is no chain's end: the route is
    the goal itself, and the search stops without imagining every leg many times over."""
    routes, waypoints = plan(True, [-6.0, 7.0], [0.0, 0.0], room="pillar")
    np.testing.assert_allclose(waypoints, [[0.0, 0.0]])
    assert routes.stage.net.legs < 10 * len(routes.nodes) ** 2


def test_legs_from_the_places_map_states_step_through_the_wall_on_its_line():
    """legs_from='place': each leg starts from its place's map state, which says nothing of the
    side of the wall the last leg ended on; a point on the wall's line is then a stepping stone,
    and even an imagination that knows the walls plans through the wall."""
    routes = ImaginedRoutes(PlaceTrials(ROOMS["doorway"], True), spacing=2.5, legs_from="place")
    start = np.array([-6.0, 7.0])
    waypoints = routes.plan((torch.as_tensor(start[None]), torch.zeros(1, 2)), start,
                            torch.as_tensor([[6.0, 7.0]]))
    assert np.abs(crossing_heights(start, waypoints)).min() > 4.0
    with pytest.raises(CogmapError, match="legs_from='dream'"):
        ImaginedRoutes(PlaceTrials(ROOMS["doorway"], True), legs_from="dream")


@pytest.mark.parametrize("option, message", [
    ({"tolerance": 0.0}, "tolerance=0.0: must be a positive number"),
    ({"shortcut_reach": float("nan")}, "shortcut_reach=nan: must be a positive number"),
    ({"absorbed": -0.1}, "absorbed=-0.1: a share of the motion"),
])
def test_a_planner_option_out_of_range_is_refused_in_one_line(option, message):
    with pytest.raises(CogmapError, match=message):
        ImaginedRoutes(PlaceTrials(ROOMS["doorway"], True), **option)
