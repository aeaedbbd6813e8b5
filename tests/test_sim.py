"""The robot-room simulator: sensors, walks, motion and colors (Sections 3.2, 3.3, 4.1, 4.2.1)."""

import numpy as np
import pytest

from cogmap.sim import Room, location_colors, random_destination_walk, senses

ROOM = Room()
POSITIONS = np.array([[0.0, 0.0], [8.5, -3.0], [-9.9, 9.9], [3.3, 7.1], [-5.0, -5.0]])


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


# --- every sensor -----------------------------------------------------------------------


SENSES = {"vision": senses.vision, "hearing": senses.hearing, "touch": senses.touch,
          "map": senses.external_map}


@pytest.mark.parametrize("modality", SENSES)
def test_sensor_shape_dtype_range(modality):
    obs = SENSES[modality](ROOM, POSITIONS)
    assert obs.ndim in (2, 4) and len(obs) == len(POSITIONS)
    assert obs.dtype == np.float32
    assert np.all(np.isfinite(obs))
    assert obs.min() >= 0.0 and obs.max() <= 1.0


def test_observation_shapes_match_the_paper():
    shapes = {m: sense(ROOM, POSITIONS).shape[1:] for m, sense in SENSES.items()}
    assert shapes == {"vision": (3, 16, 64), "hearing": (4,), "touch": (16,), "map": (3, 64, 64)}


def test_the_rooms_sensor_methods_are_the_senses_inside_the_walls():
    outside = np.array([[12.0, 0.0], [0.0, -30.0]])
    for method, sense in [(ROOM.vision, senses.vision), (ROOM.hearing, senses.hearing),
                          (ROOM.touch, senses.touch), (ROOM.external_map, senses.external_map)]:
        # exact: the method is the sense, the same computation twice
        np.testing.assert_array_equal(method(POSITIONS), sense(ROOM, POSITIONS))
        np.testing.assert_array_equal(method(outside), sense(ROOM, ROOM.inside(outside)))


def test_sensors_accept_a_single_position_as_list():
    assert ROOM.vision([1.0, 2.0]).shape == (1, 3, 16, 64)
    assert ROOM.hearing([[1.0, 2.0]]).shape == (1, 4)


# --- vision ------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [1, 5, 16, 63])
def test_azimuth_offset_is_a_circular_column_shift(k):
    turned = ROOM.vision(POSITIONS, azimuth_offset=k)
    np.testing.assert_allclose(turned, np.roll(ROOM.vision(POSITIONS), -k, axis=-1), atol=1e-5)


def test_half_column_offset_differs_from_any_roll():
    # The loop structure is real geometry, not an artefact: a half-column turn is a new image.
    half = ROOM.vision(POSITIONS[:1], azimuth_offset=0.5)
    base = ROOM.vision(POSITIONS[:1])
    assert min(np.abs(half - np.roll(base, -k, axis=-1)).max() for k in range(64)) > 1e-3


def _wall_rows(image, column):
    """Rows whose pixel in this column is closer to the wall color than to floor or sky."""
    pixels = image[:, :, column].T  # (H, 3)
    refs = np.array([ROOM.wall_color, ROOM.floor_color, ROOM.sky_color])
    # Compare brightness-normalised colors so the depth shading of walls does not matter.
    dist = np.linalg.norm(pixels[:, None] / pixels[:, None].sum(-1, keepdims=True)
                          - refs[None] / refs.sum(-1, keepdims=True)[None], axis=-1)
    return int(np.sum(dist.argmin(axis=1) == 0))


def test_near_wall_looks_taller_than_far_wall():
    image = ROOM.vision([[8.0, 0.0]])[0]
    east, west = 0, ROOM.image_width // 2  # azimuth ~0 looks east, ~pi looks west
    assert _wall_rows(image, east) > _wall_rows(image, west) + 4
    assert _wall_rows(image, west) >= 1  # the far wall is still visible


def test_walls_floor_and_sky_all_show_from_the_centre():
    image = ROOM.vision([[0.0, 0.0]])[0]
    column = image[:, :, 4]  # between the east wall's middle and the blue corner
    np.testing.assert_allclose(column[:, 0], ROOM.sky_color, atol=1e-6)  # top row: sky
    np.testing.assert_allclose(column[:, -1], ROOM.floor_color, atol=1e-6)  # bottom row: floor
    assert _wall_rows(image, 4) >= 2


def test_corner_landmarks_are_seen_in_their_direction():
    image = ROOM.vision([[0.0, 0.0]])[0]
    horizon_row = int(round(ROOM.image_height * (ROOM.view_center_deg + ROOM.vertical_fov_deg / 2)
                            / ROOM.vertical_fov_deg))
    for (cx, cy), color in zip(ROOM.corners, ROOM.corner_colors):
        azimuth = np.arctan2(cy, cx) % (2 * np.pi)
        column = int(azimuth / (2 * np.pi) * ROOM.image_width)
        seen = image[:, horizon_row - 1, column]
        assert np.argmax(seen) == np.argmax(color), (color, seen)


def test_images_one_unit_apart_differ():
    a, b = ROOM.vision([[2.0, 3.0], [3.0, 3.0]])
    assert np.abs(a - b).mean() > 0.01


def test_vision_varies_smoothly_with_position():
    # Anti-aliasing: a tiny move gives a tiny change, not a jump of whole pixels.
    a, b = ROOM.vision([[2.0, 3.0], [2.01, 3.0]])
    assert 0 < np.abs(a - b).max() < 0.1


def test_vision_is_independent_of_chunking():
    many = ROOM.sample_positions(np.random.default_rng(0), 600)
    # another chunk is another batch of vector operations: equal up to float32 rounding
    np.testing.assert_allclose(ROOM.vision(many)[590:], ROOM.vision(many[590:]), rtol=0, atol=1e-6)


# --- hearing and touch ------------------------------------------------------------------------


def test_hearing_strictly_decreases_with_distance_to_its_source():
    for i, source in enumerate(ROOM.sound_sources):
        source = np.asarray(source)
        towards_far_corner = -source / np.linalg.norm(source)
        distances = np.linspace(0.05, 28.0, 50)
        intensity = ROOM.hearing(source + distances[:, None] * towards_far_corner)[:, i]
        assert np.all(np.diff(intensity) < 0)
        assert intensity[-1] > 0.01  # still informative across the room


def test_each_sound_source_is_loudest_in_its_own_corner():
    hearing = ROOM.hearing(np.asarray(ROOM.sound_sources) * 0.9)
    assert np.array_equal(hearing.argmax(axis=1), np.arange(4))


def test_touch_is_zero_at_centre_and_felt_on_bumps():
    assert np.all(ROOM.touch([[0.0, 0.0]]) == 0.0)   # exact: clipped to 0 beyond the radius
    on_bumps = ROOM.touch(ROOM.bumps)
    assert np.all(np.diag(on_bumps) > 0.5)
    # "Each bump elicits different touch sensory inputs": on a bump its own channel is the
    # strongest (neighbours 2 units away are felt too when the radius exceeds 2)
    assert np.array_equal(on_bumps.argmax(axis=1), np.arange(16))


def test_touch_is_zero_beyond_the_radius_and_falls_inside():
    bump = np.asarray(ROOM.bumps[5])
    radii = np.array([0.0, 0.3, 0.6, 0.9, 0.999, 1.0001, 1.2])
    # towards the room centre, so the wall never clips the probe points
    felt = ROOM.touch(bump + radii[:, None] * np.array([[0.6, -0.8]]) * ROOM.bump_radius)[:, 5]
    assert felt[0] == pytest.approx(1.0)
    assert np.all(np.diff(felt[:5]) < 0)
    assert np.all(felt[5:] == 0.0)   # exact: clipped to 0 beyond the radius


# --- external map ---------------------------------------------------------------------------


def _gray_mass_centre(image):
    """Centre (row, col) of the pixels that differ from the empty map."""
    from cogmap.sim.external_map import map_background

    weight = np.abs(image - map_background(ROOM)).sum(axis=0)
    rows, cols = np.indices(weight.shape)
    return (weight * rows).sum() / weight.sum(), (weight * cols).sum() / weight.sum()


def test_gray_square_moves_with_the_location():
    maps = ROOM.external_map([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0], [0.0, 0.1]])
    r0, c0 = _gray_mass_centre(maps[0])
    r_right, c_right = _gray_mass_centre(maps[1])
    r_up, c_up = _gray_mass_centre(maps[2])
    assert c_right > c0 + 5 and abs(r_right - r0) < 1e-3  # x grows -> further right
    assert r_up < r0 - 5 and abs(c_up - c0) < 1e-3  # y grows -> further up (smaller row)
    assert r0 == pytest.approx(31.5) and c0 == pytest.approx(31.5)  # room centre = image centre
    assert not np.array_equal(maps[0], maps[3])  # sub-pixel moves are visible


def test_map_background_is_the_same_away_from_the_square():
    from cogmap.sim.external_map import map_pixel_coords, map_pixels_per_unit

    locations = np.array([[-6.0, -6.0], [6.0, 6.0]])
    maps = ROOM.external_map(locations)
    changed_rows, changed_cols = np.nonzero(np.abs(maps[0] - maps[1]).sum(axis=0))
    assert len(changed_rows) > 0
    # Only pixels touched by one of the two squares change (pixel p spans [p, p + 1]).
    half = ROOM.map_square_size / 2 * map_pixels_per_unit(ROOM)
    touched = np.zeros(len(changed_rows), dtype=bool)
    for x, y in locations:
        col, row = map_pixel_coords(ROOM, x, axis="x"), map_pixel_coords(ROOM, y, axis="y")
        touched |= (np.abs(changed_cols + 0.5 - col) < half + 0.5) & (np.abs(changed_rows + 0.5 - row) < half + 0.5)
    assert np.all(touched)


def test_map_shows_the_corner_landmarks():
    image = ROOM.external_map([[0.0, 0.0]])[0]
    last = ROOM.map_size - 1
    np.testing.assert_allclose(image[:, 0, 0], ROOM.corner_colors[0])  # (-10, 10): top left, red
    np.testing.assert_allclose(image[:, 0, last], ROOM.corner_colors[1])  # (10, 10): top right, blue
    np.testing.assert_allclose(image[:, last, 0], ROOM.corner_colors[2])  # (-10, -10): bottom left, green
    np.testing.assert_allclose(image[:, last, last], ROOM.corner_colors[3])  # (10, -10): bottom right, yellow
    np.testing.assert_allclose(image[:, 0, 32], ROOM.map_wall_color)
    np.testing.assert_allclose(image[:, 10, 10], ROOM.map_floor_color)


# --- walks ----------------------------------------------------------------------------------


def test_walk_shapes_steps_and_room(rng):
    positions, motions = random_destination_walk(ROOM, rng, n_sequences=50, n_steps=100)
    assert positions.shape == (50, 101, 2) and motions.shape == (50, 100, 2)
    assert positions.dtype == np.float32 and motions.dtype == np.float32
    # exact: the walk's motions are these differences, the same subtraction
    np.testing.assert_array_equal(motions, positions[:, 1:] - positions[:, :-1])
    np.testing.assert_allclose(np.linalg.norm(motions, axis=-1), 1.0, atol=1e-5)
    assert np.abs(positions).max() <= ROOM.half_size


def test_walk_changes_direction_at_destinations(rng):
    _, motions = random_destination_walk(ROOM, rng, n_sequences=20, n_steps=100)
    turns = np.abs(motions[:, 1:] - motions[:, :-1]).max(axis=-1) > 1e-4
    assert np.all(turns.sum(axis=1) >= 2)  # several destinations per sequence
    assert np.mean(~turns) > 0.7  # mostly straight lines between them


def test_walk_is_deterministic_for_a_seed_and_differs_across_seeds():
    a = random_destination_walk(ROOM, np.random.default_rng(7), 5, 30)
    b = random_destination_walk(ROOM, np.random.default_rng(7), 5, 30)
    c = random_destination_walk(ROOM, np.random.default_rng(8), 5, 30)
    # exact: same process, same seed: bit-identity is the contract
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.allclose(a[0], c[0])


def test_walk_starts(rng):
    uniform, _ = random_destination_walk(ROOM, rng, 200, 5, start="uniform")
    assert np.abs(uniform[:, 0]).max() <= ROOM.half_size - ROOM.walk_margin
    bump, _ = random_destination_walk(ROOM, rng, 200, 5, start="bump")
    assert np.all(ROOM.touch(bump[:, 0]).max(axis=1) > 0.0)  # every touch sequence starts on a bump
    assert len(np.unique(ROOM.touch(bump[:, 0]).argmax(axis=1))) == 16  # all bumps get used
    given = np.array([[1.0, 2.0], [-3.0, 4.0]])
    fixed, _ = random_destination_walk(ROOM, rng, 2, 5, start=given)
    np.testing.assert_array_equal(fixed[:, 0], given)
    with pytest.raises(ValueError):
        random_destination_walk(ROOM, rng, 2, 5, start="corner")


def test_sample_positions_and_bump_starts(rng):
    pos = ROOM.sample_positions(rng, 1000)
    assert pos.shape == (1000, 2)
    assert np.abs(pos).max() <= ROOM.half_size - ROOM.walk_margin
    assert pos.std(axis=0).min() > 4.0  # spread over the room
    starts = ROOM.sample_bump_starts(rng, 1000)
    dist = np.linalg.norm(starts[:, None] - np.asarray(ROOM.bumps)[None], axis=-1).min(axis=1)
    assert np.all(dist < ROOM.bump_radius)


# --- motion, correspondence, colors -----------------------------------------------------------


def test_move_executes_motion_and_walls_stop_the_robot():
    moved = ROOM.move([[0.0, 0.0], [9.5, 0.0], [-9.0, -9.0]], [[1.0, -1.0], [2.0, 0.5], [-3.0, -3.0]])
    np.testing.assert_allclose(moved[0], [1.0, -1.0])
    assert 9.99 < moved[1, 0] < 10.0 and moved[1, 1] == pytest.approx(0.5)
    assert np.all((moved[2] > -10.0) & (moved[2] < -9.99))


def test_correspondence_positions():
    assert ROOM.correspondence_positions == ((5.0, 5.0), (5.0, -5.0), (-5.0, 5.0), (-5.0, -5.0))


def test_location_colors_are_the_corner_colors_at_the_corners():
    np.testing.assert_allclose(location_colors(ROOM, ROOM.corners), ROOM.corner_colors, atol=1e-6)
    centre = location_colors(ROOM, [[0.0, 0.0]])[0]
    np.testing.assert_allclose(centre, np.mean(ROOM.corner_colors, axis=0), atol=1e-6)
    grid = location_colors(ROOM, ROOM.sample_positions(np.random.default_rng(0), 100))
    assert grid.shape == (100, 3) and grid.min() >= 0 and grid.max() <= 1


def test_default_room_is_the_papers():
    assert ROOM.half_size == 10.0
    assert ROOM.corner_colors[:2] == ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))  # red, blue at the top corners
    assert len(set(ROOM.sound_sources)) == 4
    assert len(ROOM.bumps) == 16
    # "small": felt only near a corner, nowhere in the middle of the room or of a wall
    away = np.array([[0.0, 0.0], [0.0, 9.0], [9.0, 0.0], [0.0, -9.0], [-9.0, 0.0]])
    assert (ROOM.touch(away) == 0).all()   # exact: clipped to 0 beyond the radius
    assert len({ROOM.wall_color, ROOM.floor_color, ROOM.sky_color, *ROOM.corner_colors}) == 7


def test_room_accepts_lists_from_a_config():
    room = Room(corners=[[-10, 10], [10, 10], [-10, -10], [10, -10]], bump_radius=0.5)
    assert room.corners == ROOM.corners
    assert room != ROOM and room.bump_radius == 0.5
