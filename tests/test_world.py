"""cogmap-world draws the simulated world's figures."""

import numpy as np
import pytest
from matplotlib.image import imread

from cogmap.commands.world import load_room, main

EXPECTED = [
    "fig2bc_room.png",
    "fig2d_vision.png",
    "fig2e_hearing.png",
    "fig2f_touch.png",
    "fig4a_location_colors.png",
    "fig5a_external_map.png",
    "fig5b_map_sequence.png",
    "fig6_correspondence.png",
    "walk_models.png",
]


@pytest.mark.slow   # draws every figure of the world (the quick loop draws a room of its own)
def test_world_writes_nontrivial_pngs(tmp_path, capsys):
    main(["--out", str(tmp_path / "world")])
    printed = capsys.readouterr().out.split()
    for name in EXPECTED:
        path = tmp_path / "world" / name
        assert str(path) in printed
        assert path.stat().st_size > 3_000
        image = imread(path)
        assert image.shape[0] > 150 and image.shape[1] > 150
        # Not a blank canvas: many distinct colors, much of the canvas not white.
        rgb = image[..., :3].reshape(-1, 3)
        assert len(np.unique(np.round(rgb * 255), axis=0)) > 20
        assert np.mean(rgb.min(axis=1) < 0.9) > 0.05


def test_world_draws_a_room_file_and_refuses_an_unknown_one_in_one_line(capsys):
    room = load_room("large")  # conf/room/large.yaml, as room=large builds it
    assert room.half_size == 15.0 and room.sound_sources[0] == (15.0, 0.0)
    with pytest.raises(SystemExit) as exit_:
        main(["--room", "nope"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "cogmap: error: --room nope: unknown room; choose one of chambers, doorway, large, paper, pillar "
        "(a room of your own: --config-dir DIR)"]


ONE_WALL = """defaults:
  - fields
  - _self_
inner_walls:
  - [[0.0, -10.0], [0.0, 5.0]]
"""


def test_world_draws_a_room_of_ones_own_from_a_config_directory_or_a_path(tmp_path, capsys):
    (tmp_path / "mine" / "room").mkdir(parents=True)
    path = tmp_path / "mine" / "room" / "onewall.yaml"
    path.write_text(ONE_WALL)
    by_dir, by_path = load_room("onewall", tmp_path / "mine"), load_room(str(path))
    assert by_dir == by_path and by_dir.inner_walls == (((0.0, -10.0), (0.0, 5.0)),)
    main(["--room", str(path), "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "fig2bc_room.png").is_file()
    path.write_text(ONE_WALL.replace("inner_walls", "inner_wall"))   # a key misspelt
    with pytest.raises(SystemExit):
        main(["--room", "onewall", "--config-dir", str(tmp_path / "mine")])
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "cogmap: error: room.inner_wall: not a field of the room; did you mean room.inner_walls?")


def test_world_draws_a_rooms_inner_walls_in_their_colors(tmp_path):
    main(["--room", "doorway", "--out", str(tmp_path)])
    cyan = np.array(load_room("doorway").inner_wall_colors[1])
    for name in ("fig2bc_room.png", "fig2d_vision.png", "fig4a_location_colors.png"):
        rgb = imread(tmp_path / name)[..., :3].reshape(-1, 3)
        assert (np.abs(rgb - cyan).max(axis=1) < 0.02).sum() > 100, name


@pytest.mark.parametrize("out", ["/proc/cogmap-world", "a-file/world"])
def test_world_refuses_an_output_directory_it_cannot_make_in_one_line(tmp_path, capsys, out):
    (tmp_path / "a-file").write_text("")
    with pytest.raises(SystemExit) as exit_:
        main(["--out", str(tmp_path / out) if not out.startswith("/") else out])
    assert exit_.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cogmap: error: --out ")
    assert "cannot make it" in lines[0]


def test_world_never_replaces_a_users_file(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "fig2d_vision.png").write_bytes(b"my figure")
    with pytest.raises(SystemExit) as exit_:
        main(["--out", str(mine)])
    assert exit_.value.code == 2
    assert "fig2d_vision.png exists and was not written by cogmap" in capsys.readouterr().err
    assert (mine / "fig2d_vision.png").read_bytes() == b"my figure"
    assert [p.name for p in mine.iterdir()] == ["fig2d_vision.png"]  # refused before any work


@pytest.mark.slow
def test_world_replaces_its_own_figures(tmp_path):
    out = tmp_path / "world"
    main(["--out", str(out)])
    before = (out / "fig2d_vision.png").read_bytes()
    main(["--out", str(out)])
    assert (out / "fig2d_vision.png").read_bytes() == before
