"""The data modules, each wrapping the simulator through the dataset cache: one for any sensing
modality (its sense function and where its walks start come from its config,
conf/modalities/<m>.yaml), the external map's (with its correspondence pairs), navigation's."""
from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Callable

import lightning as L
import numpy as np
from torch.utils.data import DataLoader

from cogmap.data import generate
from cogmap.data.cache import cached
from cogmap.data.datasets import ArrayDataset, EpochShuffle, RenderedDataset
from cogmap.sim import Room
from cogmap.sim.walk_models import RandomDestinationWalk, Walk


def grid_places(room: Room, n: int) -> np.ndarray:
    """An n x n grid of positions (n*n, 2) within the walk's margin, less those that an inner
    wall or an obstacle leaves no place to stand on (nearer a wall than the margin)."""
    reach = room.half_size - room.walk_margin
    g = np.linspace(-reach, reach, n, dtype=np.float32)
    places = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    return places[room.clear(places, room.walk_margin)]


def correspondence_places(room: Room, corr_grid: int | None) -> np.ndarray:
    """Where the map is told it agrees with vision: the room's four pairs (the paper's), or with
    corr_grid n the centres of an n x n partition of the square the robot walks in (3 x 3: at
    -6, 0 and 6 in the paper's room, none against a wall), less those an inner wall or obstacle
    leaves no place to stand on."""
    if corr_grid is None:
        return np.asarray(room.correspondence_positions, np.float32)
    reach = room.half_size - room.walk_margin
    cell = 2 * reach / corr_grid
    g = np.linspace(-reach + cell / 2, reach - cell / 2, corr_grid, dtype=np.float32)
    places = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    return places[room.clear(places, room.walk_margin)]


class CogmapDataModule(L.LightningDataModule):
    """Shared plumbing: sizes, cache location, loaders. Subclasses say what one split holds."""

    name: str = ""

    def __init__(self, room: Room, data_dir: str | Path = "data", n_train: int = 1000,
                 n_val: int = 100, n_test: int = 100, steps: int = 100, seed: int = 0,
                 batch_size: int = 10, num_workers: int = 0,
                 reference: CogmapDataModule | None = None, walk: Walk | None = None):
        """Three splits, each drawn from its own stream: train; val, read by the per-epoch
        monitoring (and so by every choice made on its curves); test, read only by a stage's
        final evaluation, which no choice has seen. reference: held-out walks of another
        modality that the stage's final evaluation reads besides its own (the map's and
        navigation's vision walks). walk: how the robot moves (cogmap/sim/walk_models.py; None:
        the paper's random-destination walk)."""
        super().__init__()
        self.walk = walk if walk is not None else RandomDestinationWalk()
        self.reference = reference
        self.room, self.data_dir = room, Path(data_dir)
        self.n = {"train": n_train, "val": n_val, "test": n_test}
        self.steps, self.seed = steps, seed
        self.batch_size, self.num_workers = batch_size, num_workers
        self.splits: dict[str, dict[str, np.ndarray]] = {}

    # --- what a split holds -------------------------------------------------------------------
    def spec(self, split: str) -> dict:
        return {**generate.room_spec(self.room), **generate.walk_spec(self.walk),
                "name": self.name, "split": split, "n": self.n[split], "steps": self.steps,
                "seed": self.seed}

    def generate(self, split: str) -> dict[str, np.ndarray]:
        raise NotImplementedError

    # --- Lightning hooks ----------------------------------------------------------------------
    def load(self, split: str) -> dict[str, np.ndarray]:
        """The arrays of a split (generated on first use, then from the cache)."""
        if split not in self.splits:
            self.splits[split] = cached(self.data_dir, f"{self.name}-{split}", self.spec(split),
                                        lambda: self.generate(split))
        return self.splits[split]

    def prepare_data(self) -> None:
        for split in self.n:
            self.load(split)

    def setup(self, stage: str | None = None) -> None:
        for split in self.n:
            self.load(split)

    def dataset(self, split: str) -> ArrayDataset:
        return ArrayDataset(self.load(split))

    def train_dataloader(self) -> DataLoader:
        data = self.dataset("train")
        return DataLoader(data, batch_size=self.batch_size, num_workers=self.num_workers,
                          sampler=EpochShuffle(len(data), self.seed), drop_last=False,
                          persistent_workers=self.num_workers > 0)

    def held_out_dataloader(self, split: str) -> DataLoader:
        return DataLoader(self.dataset(split), batch_size=self.batch_size,
                          num_workers=self.num_workers, shuffle=False)

    def val_dataloader(self) -> DataLoader:
        return self.held_out_dataloader("val")

    def test_dataloader(self) -> list[DataLoader]:
        """The final evaluation's: every test walk, after the reference's test walks, if there is
        one."""
        own = [self.held_out_dataloader("test")]
        return own if self.reference is None else [self.reference.held_out_dataloader("test"), *own]


class SequenceDataModule(CogmapDataModule):
    """Sensorimotor sequences of the random-destination walk (Section 3.3) and what `sense`
    (cogmap/sim/senses.py) senses along them: each item holds obs (steps+1, *shape), positions
    (steps+1, 2) and motions (steps, 2)."""

    def __init__(self, room: Room, *args, modality: str, sense: Callable, start: str = "uniform",
                 render_frames: bool = False, **kwargs):
        """start: where walks start, "uniform" or "bump" (on a floor bump); render_frames: store
        only the walks and draw each item's frames when it is read (the same walks, so the same
        data up to the uint8 rounding of stored frames)."""
        super().__init__(room, *args, **kwargs)
        self.modality, self.sense, self.start = modality, sense, start
        self.render_frames = render_frames

    @property
    def name(self) -> str:  # the cache entry's name
        return self.modality

    def spec(self, split: str) -> dict:
        return {**super().spec(split), "modality": self.modality,
                "sense": generate.sense_name(self.sense), "start": self.start,
                "render_frames": self.render_frames}

    def generate(self, split: str) -> dict[str, np.ndarray]:
        rng = generate.rng_for(self.seed, self.modality, split)
        if self.render_frames:
            return generate.walks(self.room, self.n[split], self.steps, rng, start=self.start,
                                  walk=self.walk)
        return generate.sequences(self.room, self.sense, self.n[split], self.steps, rng,
                                  start=self.start, walk=self.walk)

    def dataset(self, split: str) -> ArrayDataset:
        if self.render_frames:
            # A partial of the sense and room, not a bound method: workers get no data.
            return RenderedDataset(self.load(split),
                                   sense=partial(generate.sense_at, self.sense, self.room))
        return super().dataset(split)


class MapDataModule(SequenceDataModule):
    """The gray square's virtual walk on the external map (Section 4.3), plus the
    (vision, map) correspondence pairs of Section 4.2.1 and the places the goal error is read at."""

    def __init__(self, room: Room, *args, goal_places: int = 400, **kwargs):
        """goal_places: how many places (none a correspondence place) the goal error compares
        the map's and vision's one-step states at, per split (more than 128 + 1, the probe's
        parameters per axis)."""
        super().__init__(room, *args, **kwargs)
        if not isinstance(goal_places, int) or isinstance(goal_places, bool) or goal_places < 2:
            raise ValueError(f"goal_places={goal_places!r}: must be an integer >= 2")
        self.n_goal_places = goal_places

    def correspondence(self, corr_grid: int | None = None) -> dict[str, np.ndarray]:
        """Positions, vision and map frames of the correspondence places: the paper's four
        pairs (Section 4.2.1), or an n x n grid with corr_grid n."""
        return self.frames_at(correspondence_places(self.room, corr_grid))

    def goal_places(self, split: str) -> dict[str, np.ndarray]:
        """Vision and map frames at `goal_places` places drawn uniformly within the walk's margin, from the
        split's own stream: the one-step states of the two, read by one probe, show whether a
        map frame means the place that the robot's vision means (what navigation reads its
        goal from). Drawn, not on a grid, so that they are never the correspondence places."""
        rng = generate.rng_for(self.seed, "goal_places", split)
        return self.frames_at(self.room.sample_positions(rng, self.n_goal_places)
                              .astype(np.float32))

    def frames_at(self, positions: np.ndarray) -> dict[str, np.ndarray]:
        return {"positions": positions, "vision": self.room.vision(positions),
                "map": self.room.external_map(positions)}


class NavigationDataModule(CogmapDataModule):
    """Pairs of a start vision and a goal map, drawn independently (Section 5.2)."""

    name = "navigation"

    def generate(self, split: str) -> dict[str, np.ndarray]:
        rng = generate.rng_for(self.seed, self.name, split)
        return generate.navigation_pairs(self.room, self.n[split], rng)

    def dataset(self, split: str) -> ArrayDataset:
        """The pairs, each with its index in the split: a stage may read what it computed
        once per pair (the navigate stage's frozen start and goal states) by it."""
        arrays = self.load(split)
        return ArrayDataset({**arrays, "index": np.arange(len(arrays["start"]))})
