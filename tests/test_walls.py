"""Rooms with inner walls and obstacles: the robot never passes through a wall (moving, walking,
navigating), vision and the map show every wall, bad geometry is refused in one line, the
shortest path walks round the walls, and the paper's room generates exactly the data it always
has."""
from __future__ import annotations

import dataclasses
import hashlib
import json

import numpy as np
import pytest
import torch

from cogmap.analysis.labels import room_label, with_rooms
from cogmap.api import load_run
from cogmap.data import generate
from cogmap.data.cache import cache_key
from cogmap.errors import CogmapError
from cogmap.measures.around_walls import around_walls, path_lengths, planned_path, plans
from cogmap.models import sample_keep_mask
from cogmap.sim import Room, random_destination_walk
from cogmap.sim.external_map import map_background, map_pixel_coords
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.sim.walls import blocked, distance_to_walls, inside_rectangles
from cogmap.stages.map_diagnostics import square_moves
from cogmap.stages.navigate import execute
from tests.conftest import ShippedRooms, run_smoke_pipeline

ROOMS = ShippedRooms("doorway", "pillar")


def crossings(room: Room, path: np.ndarray) -> int:
    """How many steps of paths (N, T + 1, 2) meet one of the room's inner walls."""
    return int(blocked(path[:, :-1].reshape(-1, 2), path[:, 1:].reshape(-1, 2),
                       room.inner_segments).sum())


def assert_on_the_floor(room: Room, path: np.ndarray) -> None:
    points = path.reshape(-1, 2)
    assert crossings(room, path) == 0
    assert np.abs(points).max() < room.half_size
    assert not inside_rectangles(points, room.obstacles).any()


@pytest.mark.parametrize("name", ROOMS)
def test_motion_stops_at_the_walls_and_never_crosses_one(name):
    room, rng = ROOMS[name], np.random.default_rng(0)
    pos = room.sample_bump_starts(rng, 3000).astype(np.float32)  # some start next to a wall
    path = [pos]
    for _ in range(20):
        path.append(room.move(path[-1], rng.uniform(-3.0, 3.0, (len(pos), 2))))
    path = np.stack(path, axis=1)
    assert_on_the_floor(room, path)
    # The walls do stop it: from next to a wall straight into it, it stays on its side, within
    # wall_clearance (+ rounding) of it, and keeps the part of the motion along it.
    a, b = room.inner_segments[0]
    along, normal = (b - a) / np.linalg.norm(b - a), np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    middle = (a + b) / 2
    start = middle + 0.5 * normal
    moved = room.move([start], [-2.0 * normal + 0.5 * along])[0]
    assert np.dot(moved - middle, normal) == pytest.approx(room.wall_clearance, abs=1e-5)
    assert np.dot(moved - start, along) == pytest.approx(0.5, abs=1e-3)


def test_a_robot_sliding_along_an_obstacle_slides_round_its_corner():
    """Pressed down-left against the pillar's top face, the robot slides along it to the corner
    and on, down its left face: no corner holds it. (From the corner itself, every motion with
    a part to the left gets it round.)"""
    room, at = ROOMS["pillar"], np.array([[-2.0, 3.5]])
    path = [at]
    for _ in range(8):
        path.append(room.move(path[-1], [[-0.5, -1.0]]))
    path = np.concatenate(path)
    assert_on_the_floor(room, path[None])
    assert path[-1, 0] < -3.0 and path[-1, 1] < 0.0          # past the corner, down the left face
    corner = np.array([[-3.0 + room.wall_clearance, 3.0 + room.wall_clearance]])
    for motion in ([-0.5, -1.0], [-1.0, -0.2], [-1.0, 0.0]):
        assert room.move(corner, [motion])[0, 0] < -3.0 - 0.4


@pytest.mark.parametrize("name", ROOMS)
def test_walks_never_pass_through_a_wall_and_still_cover_the_room(name):
    room = ROOMS[name]
    positions, motions = random_destination_walk(room, np.random.default_rng(1), 100, 100)
    assert_on_the_floor(room, positions)
    np.testing.assert_allclose(np.linalg.norm(motions, axis=-1), room.step_length, atol=1e-5)
    # every quarter of the room is visited: the walks go round the pillar, through the doorway
    quarter = 2 * (positions[..., 0] > 0) + (positions[..., 1] > 0)
    assert np.all(np.bincount(quarter.ravel(), minlength=4) > 0.15 * quarter.size)
    if name == "doorway":
        (x0, y0), (x1, y1) = positions[:, :-1].T, positions[:, 1:].T
        passing = (x0 < 0) != (x1 < 0)
        y_at_wall = (y0 + (0 - x0) / (x1 - x0) * (y1 - y0))[passing]
        assert len(y_at_wall) > 20 and np.abs(y_at_wall).max() < 2.0  # through the doorway only


# A digest of walks (3 seeds' rng, 20 walks of 50 steps: positions then motions) in each room
# with walls, as they were before a room could send the robot into its walls.
WALLED_WALK_DIGESTS = {"doorway": "2e45a4163b097406", "pillar": "d60b79fb3ad1ac31"}


@pytest.mark.parametrize("name", ROOMS)
def test_a_walk_sent_into_the_walls_is_stopped_by_them_and_feels_its_command(name):
    room = ROOMS[name]
    # Left at 0, the walks are what they always were.
    positions, motions = random_destination_walk(room, np.random.default_rng(3), 20, 50)
    digest = hashlib.sha256(positions.tobytes() + motions.tobytes()).hexdigest()[:16]
    # exact: pinned data, computed in float64 and stored as float32: CPUs agree on it to the bit
    assert digest == WALLED_WALK_DIGESTS[name]
    into = dataclasses.replace(room, walk_into_walls=1.0)
    positions, motions = random_destination_walk(into, np.random.default_rng(1), 100, 100)
    assert_on_the_floor(into, positions)
    # The motion input is the commanded step, of full length, even where a wall stopped it ...
    np.testing.assert_allclose(np.linalg.norm(motions, axis=-1), room.step_length, atol=1e-5)
    moved = np.diff(positions, axis=1)
    stopped = np.linalg.norm(moved - motions, axis=-1) > 1e-4
    assert 0.05 < stopped.mean() < 0.4
    # ... and it did exactly where the commanded step meets a wall, the robot moving no further
    # than a step (the command less the part into the wall: `Room.move`). A sight line counts
    # as blocked within wall_clearance of a wall's end; the robot sliding along a face, that far
    # off it, passes the next face's end: such a step, and only such, is blocked but not stopped.
    starts = positions[:, :-1]
    meets = ~into.in_sight(starts.reshape(-1, 2), (starts + motions).reshape(-1, 2)).reshape(stopped.shape)
    assert not (stopped & ~meets).any()
    ends = np.asarray(room.inner_segments).reshape(-1, 2)
    passed = starts[meets & ~stopped]
    assert len(passed) <= 0.01 * meets.sum()
    assert all(np.linalg.norm(ends - p, axis=1).min() < 2 * room.wall_clearance for p in passed)
    shortened = np.linalg.norm(moved[stopped], axis=-1)
    assert shortened.max() <= room.step_length + 1e-5
    # A robot a wall holds to less than half a step heads somewhere else next: no walk stays
    # pressed against a wall.
    held = np.linalg.norm(moved, axis=-1)[:, :-1] < 0.5 * room.step_length
    turned = np.linalg.norm(motions[:, 1:] - motions[:, :-1], axis=-1) > 1e-3
    assert held.sum() > 20 and turned[held].all()
    quarter = 2 * (positions[..., 0] > 0) + (positions[..., 1] > 0)
    assert np.all(np.bincount(quarter.ravel(), minlength=4) > 0.15 * quarter.size)
    # Another walk is other data: the cache keys it apart.
    assert cache_key(generate.room_spec(into)) != cache_key(generate.room_spec(room))
    # In the paper's room every destination is in sight: the walk is the same either way.
    for share in (0.0, 1.0):
        walk = random_destination_walk(Room(walk_into_walls=share), np.random.default_rng(3), 20, 50)
        # exact: the walk's motions are these differences, the same subtraction
        np.testing.assert_array_equal(walk[1], np.diff(walk[0], axis=1))


@pytest.mark.parametrize("name", ["doorway", "pillar"])
def test_a_short_push_into_a_wall_ends_after_its_steps(name):
    """room.wall_push_steps: a walk sent into a wall presses against it for at most that many
    steps in a row before it heads for a new destination (0: until the wall holds it)."""
    def longest_push(steps):
        room = dataclasses.replace(ROOMS[name], walk_into_walls=1.0, wall_push_steps=steps)
        positions, motions = random_destination_walk(room, np.random.default_rng(4), 100, 100)
        assert_on_the_floor(room, positions)
        pressed = np.linalg.norm(np.diff(positions, axis=1) - motions, axis=-1) > 1e-4
        # the command after the last pressed step of a push heads elsewhere
        turned = np.linalg.norm(motions[:, 1:] - motions[:, :-1], axis=-1) > 1e-3
        run = np.zeros(len(pressed), int)
        for t in range(pressed.shape[1] - 1):
            run = np.where(pressed[:, t], run + 1, 0)
            if steps:
                assert turned[run >= steps, t].all()
        return pressed.mean()
    # unlimited pushes slide along the walls for many steps; pushes of one step are fewer
    assert longest_push(0) > 2 * longest_push(1) > 0
    assert cache_key(generate.room_spec(dataclasses.replace(ROOMS[name], wall_push_steps=0))) \
        == cache_key(generate.room_spec(ROOMS[name]))


def test_gen_m_is_measured_against_how_the_square_moved_not_the_command():
    # the map stage's motion R² compares Gen^m with the square's displacement: in the walks of
    # before exactly the motion input, in walks sent into the walls less where a wall held it
    for share in (0.0, 1.0):
        room = dataclasses.replace(ROOMS["doorway"], walk_into_walls=share)
        positions, motions = random_destination_walk(room, np.random.default_rng(2), 20, 50)
        moved = square_moves({"positions": torch.as_tensor(positions)}).numpy()
        # exact: one float32 subtraction, which torch and numpy round alike
        np.testing.assert_array_equal(moved, np.diff(positions, axis=1))
        held = np.linalg.norm(moved - motions, axis=-1) > 1e-4
        assert held.any() == (share > 0)


def test_a_report_names_the_room_a_run_walked_in():
    assert room_label(Room()) == "paper"
    assert room_label(ROOMS["pillar"]) == "pillar"
    into = dataclasses.replace(ROOMS["doorway"], walk_into_walls=1.0)
    assert room_label(into) == "doorway+walk_into_walls=1.0"
    own = Room(half_size=12.0, bump_radius=2.0, step_length=0.5, walk_margin=2.0)
    assert room_label(own).startswith("own room ")
    # the same room is named alike in every report; another room of its own is not
    assert room_label(Room(half_size=12.0, bump_radius=2.0, step_length=0.5, walk_margin=2.0)) \
        == room_label(own)
    assert room_label(dataclasses.replace(own, walk_margin=1.5)) != room_label(own)
    assert len(set(with_rooms(["cogmap"] * 2, [own, dataclasses.replace(own, sound_decay=5.0)])))\
        == 2


def test_vision_differs_on_the_two_sides_of_a_wall():
    doorway, paper = ROOMS["doorway"], Room()
    sides = [[-0.5, 6.0], [0.5, 6.0]]  # one unit apart, the wall between them
    apart = np.abs(np.subtract(*doorway.vision(sides))).mean()
    assert apart > 5 * np.abs(np.subtract(*paper.vision(sides))).mean()
    # from each side the wall fills the view across it, in its landmark color (cyan, north)
    west, east = doorway.vision(sides)
    cyan = np.array(doorway.inner_wall_colors[1])[:, None]
    column_east, column_west = 0, doorway.image_width // 2
    for view, column in ((west, column_east), (east, column_west)):
        wall_rows = view[:, 2:10, column]
        assert np.abs(wall_rows / wall_rows.max(axis=0) - cyan / cyan.max()).max() < 0.05
    # an obstacle hides what is behind it: the pillar stands nearer, so it rises higher
    pillar = ROOMS["pillar"]
    north = pillar.image_width // 4
    near, open_room = pillar.vision([[0.0, -5.0]])[0], paper.vision([[0.0, -5.0]])[0]
    assert np.abs(near[:, 3, north] - np.asarray(pillar.sky_color)).max() > 0.2
    np.testing.assert_allclose(open_room[:, 3, north], paper.sky_color, atol=1e-6)


@pytest.mark.parametrize("name", ["doorway", "pillar", "paper"])
def test_the_map_shows_every_wall(name):
    room = ROOMS.get(name) or Room()
    background = map_background(room)  # (3, size, size)
    floor = np.all(np.abs(background - np.asarray(room.map_floor_color)[:, None, None]) < 1e-6, axis=0)
    size = room.map_size
    for a, b in room.walls:
        for f in np.linspace(0.0, 1.0, 25):
            x, y = a + f * (b - a)
            col = int(map_pixel_coords(room, np.float64(x), "x"))
            row = int(map_pixel_coords(room, np.float64(y), "y"))
            near = floor[max(row - 1, 0):row + 2, max(col - 1, 0):col + 2]
            assert not near.all(), f"wall {a} -> {b} is not drawn at ({x:g}, {y:g})"
    for x0, y0, x1, y1 in room.obstacles:  # solid: drawn filled
        inside = background[:, int(map_pixel_coords(room, np.float64(y1), "y")) + 1:
                            int(map_pixel_coords(room, np.float64(y0), "y")),
                            int(map_pixel_coords(room, np.float64(x0), "x")) + 1:
                            int(map_pixel_coords(room, np.float64(x1), "x"))]
        np.testing.assert_array_equal(inside, np.broadcast_to(
            np.asarray(room.map_wall_color, np.float32)[:, None, None], inside.shape))
    assert floor.sum() > 0.6 * size * size


@pytest.mark.parametrize("name", ROOMS)
def test_a_navigation_trials_path_respects_the_walls(name):
    room, rng = ROOMS[name], np.random.default_rng(2)
    start, goal = room.sample_positions(rng, 500), room.sample_positions(rng, 500)
    path = execute(room, start.astype(np.float32), rng.uniform(-1.0, 1.0, (500, 30, 2)))
    assert_on_the_floor(room, path)
    measured = around_walls(room, path, goal)
    for walker in measured["controllers"]:
        assert measured["controllers"][walker]["spl"] <= 1.0
    # the straight-line controller walks into the wall in the way: the doorway's wall holds it
    # (most pairs end far off); round the pillar it slides along a face and round the corner,
    # and still ends more than 2 units off on average
    straight = measured["controllers"]["straight_line"]
    assert measured["n"] > 50 and straight["error_mean"] > 2.0
    assert straight["within_1_5"] < {"doorway": 0.6, "pillar": 0.8}[name]


def test_the_shortest_path_walks_round_the_walls():
    doorway, pillar = ROOMS["doorway"], ROOMS["pillar"]
    # through the doorway's end at (0, 2); straight where the doorway is in line
    np.testing.assert_allclose(shortest_path_lengths(doorway, [[-5, 6], [-5, -6]], [[5, 6], [5, 6]]),
                               [2 * np.hypot(5, 4), np.hypot(10, 12)], atol=0.01)
    # round two corners of the pillar, or one
    np.testing.assert_allclose(shortest_path_lengths(pillar, [[-5, 0], [-5, 5]], [[5, 0], [5, -5]]),
                               [2 * np.hypot(2, 3) + 6, 2 * np.hypot(8, 2)], atol=0.01)
    # a controller that walks the shortest path reaches the goal with SPL 1, and its path is
    # as long as the shortest one
    line = np.linspace(0.0, 1.0, 16)[:, None]
    legs = [np.array([-5, 6]) + line * np.array([5, -4]), np.array([0, 2]) + line * np.array([5, 4])]
    walked = np.concatenate(legs)[None]
    assert path_lengths(walked)[0] == pytest.approx(2 * np.hypot(5, 4))
    shortest = around_walls(doorway, walked, np.array([[5.0, 6.0]]))
    assert shortest["controllers"]["navigation"]["spl"] == pytest.approx(1.0, abs=0.01)
    assert shortest["controllers"]["straight_line"]["spl"] == 0.0


def test_the_plan_says_whether_the_navigator_went_through_the_wall():
    doorway = ROOMS["doorway"]
    start, goal = np.array([[-5.0, 6.0]]), np.array([[5.0, 6.0]])
    through = np.tile([1.0, 0.0], (1, 10, 1))  # due east, into the north half of the wall
    via = np.concatenate([np.tile([1.0, -1.0], (1, 5, 1)),  # down to the doorway, through it at (0, 1)
                          np.tile([1.0, 1.0], (1, 5, 1))], axis=1)
    for motions, goes_through in ((through, True), (via, False)):
        path = execute(doorway, start.astype(np.float32), motions)
        imagined = planned_path(doorway, start, motions)[:, 1:]  # a simulation that imagines the plan
        plan = plans(doorway, path, motions, imagined, goal)
        assert plan["planned_through_wall"] == plan["imagined_through_wall"] == float(goes_through)
        assert plan["planned_error_mean"] == plan["imagined_error_mean"] == pytest.approx(0.0, abs=1e-9)
        # the wall stops the robot on the five steps after it reaches it, and never on the way round
        assert plan["stopped_share"] == (pytest.approx(0.5, abs=0.1) if goes_through else 0.0)
    # an imagined path that stops at the wall is told apart from the plan that goes through it
    stuck = plans(doorway, path := execute(doorway, start.astype(np.float32), through), through,
                  path[:, 1:].astype(np.float64), goal)
    assert stuck["planned_through_wall"] == 1.0 and stuck["imagined_through_wall"] == 0.0
    assert stuck["imagined_error_mean"] > 4.0
    # and the report's measure carries it for the blocked pairs only
    measured = around_walls(doorway, path, goal, through, path[:, 1:])
    assert measured["plans"] == stuck


@pytest.mark.parametrize("fields, message", [
    ({"inner_walls": [[[0, 2], [0, 12]]]},
     "room.inner_walls: [[0, 2], [0, 12]] reaches outside the room (|x|, |y| <= half_size = 10)"),
    ({"inner_walls": [[0, 2, 0, 8]]}, "room.inner_walls=[[0, 2, 0, 8]]: must be a list of "
                                      "[[x0, y0], [x1, y1]] segments"),
    ({"inner_walls": [[[1, 1], [1, 1]]]}, "room.inner_walls: [[1, 1], [1, 1]] has no length"),
    ({"walk_into_walls": 1.5}, "room.walk_into_walls=1.5: must be a share between 0 and 1"),
    ({"wall_push_steps": -1}, "room.wall_push_steps=-1: must be a whole number of steps >= 0 "
                              "(0: until the wall holds the robot)"),
    ({"obstacles": [[8, 8, 12, 12]]},
     "room.obstacles: [8, 8, 12, 12] reaches outside the room (|x|, |y| <= half_size = 10)"),
    ({"obstacles": [[3, 3, 1, 5]]},
     "room.obstacles: [3, 3, 1, 5] must have x_min < x_max and y_min < y_max"),
    ({"obstacles": [[6, 6, 8, 8]]}, "room.bumps: [7, 7] is inside the obstacle [6, 6, 8, 8]"),
    ({"obstacles": [[4, -6, 6, -4]]},
     "room.correspondence_positions: [5, -5] is inside the obstacle [4, -6, 6, -4]"),
    ({"inner_walls": [[[5, 0], [5, 8]]]},
     "room.correspondence_positions: [5, 5] is on an inner wall"),
    ({"inner_walls": [[[0, -10], [0, 10]]], "inner_wall_colors": [[1, 0, 0], [0, 1, 0]]},
     "room.inner_wall_colors=[[1, 0, 0], [0, 1, 0]]: must be one [r, g, b] color per entry of "
     "room.inner_walls (1), or none"),
    ({"obstacles": [[-9.5, -9.5, 9.5, 9.5]], "bumps": [[9.8, 9.8]], "sound_sources": [[9.8, 0]],
      "correspondence_positions": [[-9.8, 0]]},
     "room: its inner walls and obstacles leave no floor room.walk_margin=1 away from them"),
])
def test_bad_wall_geometry_is_refused_in_one_line(fields, message):
    with pytest.raises(CogmapError) as err:
        Room(**fields)
    assert str(err.value) == message


def paper_room_digests() -> tuple[dict[str, str], dict[str, tuple[float, float]]]:
    """A digest of each array the paper's room generates: walks and what each sense records
    along them, navigation pairs, the correspondence grid, the baselines and the data's key;
    and of each image, its mean and standard deviation. (An image's pixels are rounded to
    uint8 from float32 trigonometry whose last bit differs between CPUs' vector units: a pixel
    at the rounding's midpoint may come out one level apart on another machine.)"""
    from cogmap.data import generate
    from cogmap.data.cache import cache_key
    from cogmap.data.modules import grid_places
    from cogmap.measures.navigation import navigation_baselines
    from cogmap.sim import senses

    room, out = Room(), {}
    for name, sense, start in (("vision", senses.vision, "uniform"), ("hearing", senses.hearing, "uniform"),
                               ("touch", senses.touch, "bump"), ("map", senses.external_map, "uniform")):
        data = generate.sequences(room, sense, 3, 12, generate.rng_for(0, name, "train"), start)
        out.update({f"{name}_{key}": value for key, value in data.items()})
    pairs = generate.navigation_pairs(room, 20, generate.rng_for(0, "navigation", "test"))
    out.update({f"navigation_{key}": value for key, value in pairs.items()})
    out["grid"] = grid_places(room, 20)
    out["moved"] = room.move(pairs["start"], 3 * (pairs["goal"] - pairs["start"]))
    baselines = navigation_baselines(room, pairs["start"], pairs["goal"], 30)
    out["baselines"] = np.array([baselines[k] for k in sorted(baselines)])
    digests = {k: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()[:16]
               for k, v in out.items() if v.dtype != np.uint8}
    return {**digests, "key": cache_key(generate.room_spec(room))}, {
        k: (float(v.mean()), float(v.std())) for k, v in out.items() if v.dtype == np.uint8}


# paper_room_digests() of the data every result of the paper's room was computed from (numpy
# 2.4, x86-64): a change to the simulator that moves any of them moves every result.
PAPER_ROOM_DIGESTS = {
    "vision_positions": "56035dba69f6fe24",
    "vision_motions": "092c893ac73db461", "hearing_obs": "99c878ccf107c9fb",
    "hearing_positions": "6401a6575a14c0df", "hearing_motions": "a70486f115ecd0c6",
    "touch_obs": "9b0eea543f62157d", "touch_positions": "d994b29f5d74a322",
    "touch_motions": "005498e2b2042df6",
    "map_positions": "1ff4a3e938c3dff7", "map_motions": "5de77e278b1fa8e9",
    "navigation_start": "866ca350fe8eeade", "navigation_goal": "d1dfa29f98cc4e87",
    "grid": "9c200a6f8f2d944e", "moved": "7bcc0a7ef01c2ae8",
    "baselines": "b667636ae0cd5511", "key": "270de4bf5c0fb9f0",
}
# Each image's (mean, std), in uint8 levels: a few pixels one level apart move them by < 0.01;
# a landmark, a wall or a colour moved, by far more.
PAPER_ROOM_IMAGES = {
    "vision_obs": (147.13056, 63.33133), "map_obs": (214.53165, 91.92509),
    "navigation_start_vision": (147.47856, 67.09082), "navigation_goal_map": (214.53175, 91.92460),
}


def test_the_papers_room_generates_exactly_the_data_it_always_has():
    digests, images = paper_room_digests()
    # exact: pinned data, computed in float64 and stored as float32, or by basic float64
    # arithmetic: CPUs agree on it to the bit, as they do not on the images' float32
    # trigonometry (to a tolerance below)
    assert digests == PAPER_ROOM_DIGESTS
    assert images.keys() == PAPER_ROOM_IMAGES.keys()
    for name, (mean, std) in PAPER_ROOM_IMAGES.items():
        np.testing.assert_allclose(images[name], (mean, std), atol=0.01, err_msg=name)


# The doorway's pipeline with every modality; the pillar's with vision and the map alone: what
# differs between the rooms is the walls stage and navigation round them, and hearing and touch
# learn in a room with walls in the doorway's.
PIPELINE_MODALITIES = {"doorway": [], "pillar": ["modalities=[vision,map]"]}


@pytest.mark.slow  # a whole smoke pipeline per room: 30-60 s each on two cores
@pytest.mark.parametrize("name", ROOMS)
def test_the_pipeline_runs_in_each_room_with_walls(tmp_path, data_dir, name):
    run = tmp_path / name
    summary = run_smoke_pipeline(run, data_dir, f"room={name}", *PIPELINE_MODALITIES[name])
    extend = ["extend_hearing", "extend_touch"] if name == "doorway" else []
    assert list(summary) == ["pretrain", *extend, "map", "walls", "navigate"]
    # the walls stage taught the outcome of a motion, which no stage before it called
    for stage, taught in (("map", False), ("walls", True), ("navigate", True)):
        state = torch.load(run / stage / "model.pt", weights_only=True)["state_dict"]
        assert bool(state["outcome.taught"]) is taught, stage
    assert summary["walls"]["push_pushes"] > 0
    assert summary["walls"]["push_at_wall"] != summary["walls"]["untaught_push_at_wall"]
    room = ROOMS[name]
    for stage, modality in (("pretrain", "vision"), ("map", "map")):
        assert_on_the_floor(room, np.load(run / stage / "states.npz")[f"{modality}_positions"])
    nav = np.load(run / "navigate" / "states.npz")
    for path in ("nav_path", "nav_route_path", "nav_imagined_route_path"):
        assert_on_the_floor(room, nav[path])
    # along the route only where the straight line meets a wall; elsewhere the one-leg trial
    in_sight = room.in_sight(nav["nav_path"][:, 0], nav["nav_goal"])
    np.testing.assert_array_equal(nav["nav_route_path"][in_sight], nav["nav_path"][in_sight])
    assert summary["navigate"]["route_error_mean"] >= 0.0
    assert summary["navigate"]["imagined_route_error_mean"] >= 0.0
    # the API's trials along the route are the test's
    blocked = ~in_sight
    loaded = load_run(run)
    trials = loaded.navigate(nav["nav_path"][blocked, 0], nav["nav_goal"][blocked],
                             along_route=True)
    np.testing.assert_allclose(trials["route_path"], nav["nav_route_path"][blocked], atol=1e-2)
    # the route planned by imagined legs instead: the test's, the goal last
    imagined = loaded.navigate(nav["nav_path"][blocked, 0], nav["nav_goal"][blocked],
                               along_route=True, planner="imagined")
    np.testing.assert_allclose(imagined["route_path"], nav["nav_imagined_route_path"][blocked],
                               atol=1e-2)
    # its last waypoint is where the network locates the goal, a place of the map (every half
    # unit), not the drawing's square (which of them, a smoke run's near-equal states do not say)
    last = np.stack([w[-1] for w in imagined["waypoints"]])
    np.testing.assert_allclose(last * 2, np.round(last * 2), atol=1e-6)
    with pytest.raises(CogmapError, match="planner='dream'"):
        loaded.navigate(nav["nav_path"][:1, 0], nav["nav_goal"][:1], along_route=True,
                        planner="dream")
    # the imagined planner's options from the API: another set plans; a name it lacks, or
    # options for the drawing's route, are refused in one line
    two = (nav["nav_path"][blocked, 0][:2], nav["nav_goal"][blocked][:2])
    other = loaded.navigate(*two, along_route=True, planner="imagined",
                            planner_options={"absorbed": float("inf"), "shortcut_reach": 4.5})
    assert other["route_path"].shape == imagined["route_path"][:2].shape
    with pytest.raises(CogmapError, match="no option reech"):
        loaded.navigate(*two, along_route=True, planner="imagined", planner_options={"reech": 3})
    with pytest.raises(CogmapError, match="only the imagined planner takes options"):
        loaded.navigate(*two, along_route=True, planner_options={"tolerance": 1.0})
    analysis = json.loads((run / "analysis.json").read_text())
    walls = analysis["runs"][0]["navigation"]["around_walls"]
    assert walls["n"] > 0 and set(walls["controllers"]) == {
        "navigation", "route", "straight_route", "imagined_route", "straight_imagined_route",
        "straight_line", "to_centre", "stand_still"}
    # every pair too: the planner by imagination decides for itself where the way is straight
    every = walls["all_pairs"]
    assert every["n"] == len(nav["nav_goal"]) and set(every["controllers"]) == {
        "navigation", "route", "imagined_route", "straight_line"}
    assert every["controllers"]["imagined_route"]["error_mean"] == pytest.approx(
        summary["navigate"]["imagined_route_error_mean"], rel=1e-5)
    report = (run / "report.md").read_text()
    assert "round the walls" in report and "navigation_around_walls.png" in report
    assert f"on all {every['n']} test pairs" in report
    assert "navigation planned by internal simulation, round the walls (all pairs)" in report
    assert f"| {name} |" in report   # the runs table names the room
    assert "the walls stage: after 4 steps seen and 12 pushed into a wall" in report
    assert "a place is floor where imagination arrives" in report


def test_the_frame_after_a_push_into_a_wall_is_shown_at_the_rate_asked():
    """stage.module.shown_at_walls: in training, the frame right after a step a wall took part
    of is shown whatever the mask; every other frame keeps the mask's draw."""
    from types import SimpleNamespace

    from cogmap.stages.prediction import PredictionStage
    room = dataclasses.replace(ROOMS["doorway"], walk_into_walls=1.0)
    positions, motions = random_destination_walk(room, np.random.default_rng(5), 30, 40)
    batch = {"positions": torch.as_tensor(positions), "motions": torch.as_tensor(motions)}
    pressed = np.linalg.norm(np.diff(positions, axis=1) - motions, axis=-1) > 1e-4
    assert pressed[:, :-1].sum() > 20

    def keep(rate):
        stage = SimpleNamespace(prob_mask=0.99, shown_at_walls=rate)
        return PredictionStage.shown_after_walls(stage, batch, torch.Generator().manual_seed(0)).numpy()

    masked = torch.Generator().manual_seed(0)
    drawn = sample_keep_mask(30, 40, 0.99, masked).numpy()
    np.testing.assert_array_equal(keep(0.0), drawn)
    after = np.zeros_like(pressed)
    after[:, 1:] = pressed[:, :-1]
    np.testing.assert_array_equal(keep(1.0), drawn | after)
    half = keep(0.5)
    assert (half >= drawn).all() and 0.3 < (half & ~drawn)[after].mean() < 0.7
    assert not (half & ~drawn)[~after].any()
