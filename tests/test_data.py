"""Dataset cache (hit, miss, corruption, concurrency) and a batch from every data module."""
from __future__ import annotations

import multiprocessing as mp
import warnings

import numpy as np
import pytest
import torch

from cogmap.data import MapDataModule, NavigationDataModule, SequenceDataModule
from cogmap.data.cache import CorruptCacheWarning, cached
from cogmap.sim import Room, senses

ROOM = Room()


def arrays(seed=0):
    rng = np.random.default_rng(seed)
    return {"a": rng.random((5, 3)).astype(np.float32), "b": np.arange(7, dtype=np.uint8)}


class Counter:
    def __init__(self):
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return arrays()


def test_cache_hit_and_miss(tmp_path):
    gen = Counter()
    first = cached(tmp_path, "x", {"k": 1}, gen)
    second = cached(tmp_path, "x", {"k": 1}, gen)
    assert gen.calls == 1
    np.testing.assert_array_equal(first["a"], second["a"])
    cached(tmp_path, "x", {"k": 2}, gen)  # a different spec is a different entry
    assert gen.calls == 2
    assert len([p for p in tmp_path.iterdir() if p.is_dir()]) == 2


@pytest.mark.parametrize("damage", ["truncate", "flip", "manifest", "delete"])
def test_corrupt_cache_is_regenerated(tmp_path, damage):
    gen = Counter()
    cached(tmp_path, "x", {"k": 1}, gen)
    entry = next(p for p in tmp_path.iterdir() if p.is_dir())
    target = entry / "a.npy"
    if damage == "truncate":
        target.write_bytes(target.read_bytes()[:-7])
    elif damage == "flip":
        raw = bytearray(target.read_bytes())
        raw[-1] ^= 0xFF
        target.write_bytes(bytes(raw))
    elif damage == "manifest":
        (entry / "manifest.json").write_text("{not json")
    else:
        target.unlink()
    with pytest.warns(CorruptCacheWarning):
        again = cached(tmp_path, "x", {"k": 1}, gen)
    assert gen.calls == 2
    np.testing.assert_array_equal(again["a"], arrays()["a"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # now intact: no warning, no generation
        cached(tmp_path, "x", {"k": 1}, gen)
    assert gen.calls == 2


def _ask(path: str, marker: str) -> float:
    def generate():
        with open(marker, "a") as f:
            f.write("x")
        return {"a": np.full((2000, 100), 3.0)}
    return float(cached(path, "shared", {"k": 1}, generate)["a"].sum())


def test_concurrent_processes_generate_once(tmp_path):
    marker = tmp_path / "calls.txt"
    with mp.get_context("fork").Pool(3) as pool:  # (spawn: seconds of imports per process)
        sums = pool.starmap(_ask, [(str(tmp_path / "cache"), str(marker))] * 3)
    assert sums == [600000.0] * 3
    assert marker.read_text() == "x"


SHAPES = {"vision": (3, 16, 64), "hearing": (4,), "touch": (16,), "map": (3, 64, 64)}
SENSES = {"vision": senses.vision, "hearing": senses.hearing, "touch": senses.touch,
          "map": senses.external_map}


def sequences(modality: str, **kw) -> SequenceDataModule:
    """The data module of one of the paper's modalities, set as its config sets it."""
    cls = MapDataModule if modality == "map" else SequenceDataModule
    start = "bump" if modality == "touch" else "uniform"
    return cls(ROOM, modality=modality, sense=SENSES[modality], start=start, **kw)


@pytest.mark.parametrize("modality", list(SHAPES))
def test_sequence_batch(modality, tmp_path):
    dm = sequences(modality, data_dir=tmp_path, n_train=4, n_val=2, steps=6, seed=1, batch_size=3)
    dm.prepare_data()
    dm.setup("fit")
    batch = next(iter(dm.train_dataloader()))
    assert batch["obs"].shape == (3, 7, *SHAPES[modality])
    assert batch["obs"].dtype == torch.float32
    assert 0.0 <= batch["obs"].min() and batch["obs"].max() <= 1.0
    assert batch["motions"].shape == (3, 6, 2) and batch["positions"].shape == (3, 7, 2)
    np.testing.assert_allclose(batch["motions"].norm(dim=-1), 1.0, atol=1e-5)
    torch.testing.assert_close(batch["positions"][:, 1:] - batch["positions"][:, :-1],
                               batch["motions"], atol=1e-5, rtol=0)
    # the observations are the modality's sense at the stored positions
    p = batch["positions"][0].numpy()
    expected = SENSES[modality](ROOM, ROOM.inside(p))
    tol = 1 / 255 if len(SHAPES[modality]) == 3 else 1e-6
    np.testing.assert_allclose(batch["obs"][0].numpy(), expected, atol=tol + 1e-6)
    assert len(next(iter(dm.val_dataloader()))["obs"]) == 2


def test_the_cache_tells_senses_and_modalities_apart(tmp_path):
    """A data set is the modality's and its sense's: another sense under the same name, or the
    same sense under another name, is generated afresh."""
    kw = dict(data_dir=tmp_path, n_train=3, n_val=2, steps=4, seed=1)
    hearing = SequenceDataModule(ROOM, modality="hearing", sense=senses.hearing, **kw)
    renamed = SequenceDataModule(ROOM, modality="echo", sense=senses.hearing, **kw)
    resensed = SequenceDataModule(ROOM, modality="hearing", sense=senses.touch, **kw)
    assert len({dm.spec("train")["sense"] for dm in (hearing, resensed)}) == 2
    assert hearing.load("train")["obs"].shape[-1] == 4
    assert resensed.load("train")["obs"].shape[-1] == 16   # not the cached hearing
    assert renamed.spec("train") != hearing.spec("train")


def test_rendered_frames_are_the_stored_ones_unrounded(tmp_path):
    """render_frames stores the walks only; items are the same walks and frames, without the
    uint8 rounding, and nothing frame-sized is kept."""
    kw = dict(n_train=4, n_val=2, steps=6, seed=3, batch_size=4)
    stored = sequences("map", data_dir=tmp_path / "s", **kw)
    rendered = sequences("map", data_dir=tmp_path / "r", render_frames=True, **kw)
    assert "obs" not in rendered.load("train")
    a, b = next(iter(stored.train_dataloader())), next(iter(rendered.train_dataloader()))
    # exact: the same walks drawn twice in this process, and the same walk rendered twice
    torch.testing.assert_close(a["positions"], b["positions"], rtol=0, atol=0)
    torch.testing.assert_close(a["obs"], b["obs"], rtol=0, atol=0.5 / 255 + 1e-6)
    np.testing.assert_array_equal(b["obs"][1].numpy(),
                                  ROOM.external_map(b["positions"][1].numpy()))


def test_touch_walks_start_on_a_bump(tmp_path):
    dm = sequences("touch", data_dir=tmp_path, n_train=50, n_val=2, steps=3)
    start = dm.load("train")["positions"][:, 0]
    bumps = np.asarray(ROOM.bumps)
    d = np.linalg.norm(start[:, None] - bumps[None], axis=-1).min(1)
    assert (d < ROOM.bump_radius).all()
    assert (dm.load("train")["obs"][:, 0].max(-1) > 0).all()  # so the robot feels where it is


def test_navigation_pairs(tmp_path):
    """Each pair: the robot's vision at its start and the map shown at its goal (to the 8-bit
    rounding of stored frames), start and goal drawn apart, within the walk's margin."""
    dm = NavigationDataModule(ROOM, data_dir=tmp_path, n_train=6, n_val=4, batch_size=4)
    batches = list(dm.train_dataloader())
    assert batches[0]["start_vision"].shape == (4, 3, 16, 64)
    assert batches[0]["goal_map"].shape == (4, 3, 64, 64)
    batch = {k: torch.cat([b[k] for b in batches]).numpy() for k in batches[0]}
    assert len(batch["start"]) == 6
    np.testing.assert_allclose(batch["start_vision"], ROOM.vision(batch["start"]), atol=1 / 255 + 1e-6)
    np.testing.assert_allclose(batch["goal_map"], ROOM.external_map(batch["goal"]), atol=1 / 255 + 1e-6)
    # (so a pair's frames are not another pair's)
    assert not np.allclose(batch["goal_map"][0], ROOM.external_map(batch["goal"][1:2])[0],
                           atol=1 / 255 + 1e-6)
    assert (np.linalg.norm(batch["start"] - batch["goal"], axis=1) > 1e-3).all()
    reach = ROOM.half_size - ROOM.walk_margin
    assert np.abs(batch["start"]).max() <= reach and np.abs(batch["goal"]).max() <= reach


def test_correspondence_pairs_are_the_rooms_senses_at_their_places(tmp_path):
    pairs = sequences("map", data_dir=tmp_path).correspondence()
    assert sorted(map(tuple, pairs["positions"].tolist())) == [(-5, -5), (-5, 5), (5, -5), (5, 5)]
    # each pair's two frames are what the robot sees and what the map shows at its own place
    # (exact: the same frames rendered twice, in this process)
    np.testing.assert_array_equal(pairs["vision"], ROOM.vision(pairs["positions"]))
    np.testing.assert_array_equal(pairs["map"], ROOM.external_map(pairs["positions"]))
    # ... and the four places look different, so a misaligned pairing would not match
    assert all(not np.array_equal(pairs["map"][i], pairs["map"][j])
               for i in range(4) for j in range(i))


def test_correspondence_grid_covers_the_walkable_room(tmp_path):
    grid = sequences("map", data_dir=tmp_path).correspondence(4)
    reach = ROOM.half_size - ROOM.walk_margin
    assert grid["positions"].shape == (16, 2)
    axis = np.linspace(-reach, reach, 9)[1::2]   # the centres of four equal cells
    # every (x, y) of the 4 x 4 grid once, each the centre of its cell of the walkable square
    np.testing.assert_allclose(sorted(map(tuple, grid["positions"].tolist())),
                               [(x, y) for x in axis for y in axis], atol=1e-5)
    # exact: the same frames rendered twice, in this process
    np.testing.assert_array_equal(grid["map"], ROOM.external_map(grid["positions"]))
    np.testing.assert_array_equal(grid["vision"], ROOM.vision(grid["positions"]))


def test_a_3_by_3_correspondence_grid_lies_in_the_rooms_interior(tmp_path):
    grid = sequences("map", data_dir=tmp_path).correspondence(3)["positions"]
    np.testing.assert_allclose(sorted(map(tuple, grid.tolist())),
                               [(x, y) for x in (-6, 0, 6) for y in (-6, 0, 6)], atol=1e-5)


def test_goal_places_are_never_correspondence_places_and_test_is_not_val(tmp_path):
    data = sequences("map", data_dir=tmp_path, goal_places=50)
    val, test = data.goal_places("val"), data.goal_places("test")
    grid = data.correspondence(20)["positions"]
    for places in (val, test):
        reach = ROOM.half_size - ROOM.walk_margin
        assert np.abs(places["positions"]).max() <= reach
        d = np.linalg.norm(places["positions"][:, None] - grid[None], axis=-1).min(axis=1)
        assert d.min() > 1e-3
        # exact: the same frames rendered twice, in this process
        np.testing.assert_array_equal(places["map"], ROOM.external_map(places["positions"]))
        np.testing.assert_array_equal(places["vision"], ROOM.vision(places["positions"]))
    assert not np.allclose(val["positions"], test["positions"])
    # exact: the same places drawn twice, in this process
    np.testing.assert_array_equal(test["positions"], data.goal_places("test")["positions"])


def test_the_final_evaluation_reads_the_test_split_and_only_it(tmp_path):
    data = sequences("vision", data_dir=tmp_path, n_train=3, n_val=2, n_test=5, steps=4, seed=3)
    data.setup()
    [loader] = data.test_dataloader()
    served = np.concatenate([b["positions"].numpy() for b in loader])
    np.testing.assert_array_equal(served, data.load("test")["positions"])
    assert len(served) == 5
    for split in ("train", "val"):   # a stream of its own, not a slice of another split
        other = data.load(split)["positions"]
        assert not any(np.allclose(w, o) for w in served for o in other)


def test_data_depends_on_seed_only(tmp_path):
    a = sequences("vision", data_dir=tmp_path / "a", n_train=3, n_val=2, steps=5, seed=7)
    b = sequences("vision", data_dir=tmp_path / "b", n_train=3, n_val=2, steps=5, seed=7)
    c = sequences("vision", data_dir=tmp_path / "a", n_train=3, n_val=2, steps=5, seed=8)
    # exact: same process, same computation twice
    np.testing.assert_array_equal(a.load("train")["obs"], b.load("train")["obs"])
    assert not np.array_equal(a.load("train")["positions"], c.load("train")["positions"])
    assert not np.array_equal(a.load("train")["positions"][:2], a.load("val")["positions"])


def test_batches_do_not_depend_on_workers(tmp_path):
    def batches(workers):
        dm = sequences("hearing", data_dir=tmp_path, n_train=8, n_val=2, steps=4, seed=3,
                       batch_size=4, num_workers=workers)
        return [b["obs"] for b in dm.train_dataloader()]
    for x, y in zip(batches(0), batches(2)):
        torch.testing.assert_close(x, y)
