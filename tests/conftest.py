"""Fixtures that compose the project's real configs (as lightning-hydra-template does), pointed
at temporary directories."""
from __future__ import annotations

import contextlib
import copy
import functools
import io
import logging
import os
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path
from types import SimpleNamespace

import pytest
import torch
from filelock import FileLock
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from lightning.pytorch.callbacks import Callback

from cogmap.commands.pipeline import run_pipeline
from cogmap.commands.train import stage_datamodule
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, open_dict

CONF = str(Path(__file__).resolve().parent.parent / "conf")

if os.environ.get("PYTEST_XDIST_WORKER"):
    # Under pytest -n, each worker computes on one thread (and so do the commands it starts):
    # two workers of two threads each on two cores wait on each other's threads.
    os.environ["OMP_NUM_THREADS"] = "1"
    torch.set_num_threads(1)


def built_once(tmp_path_factory, name: str, build=None) -> Path:
    """A session's directory `name`, built once for the whole test run however many pytest -n
    workers ask for it: the first builds it (build(path), if given) under a lock, the others
    wait and read it. Each worker's session fixtures would otherwise build their own."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # this test run's folder, above every worker's own
    path, done = root / name, root / f"{name}.built"
    with FileLock(str(root / f"{name}.lock")):
        if not done.exists():
            path.mkdir()  # a build that failed leaves it: the next worker fails, as it should
            if build is not None:
                build(path)
            done.touch()
    return path


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory) -> Path:
    """One dataset cache for the whole test run (smoke datasets are tiny)."""
    return built_once(tmp_path_factory, "data")


_COMPOSED: dict[tuple[str, ...], DictConfig] = {}


def composed(*overrides: str) -> DictConfig:
    """The project's config composed with `overrides`, as a fresh copy. Each set of overrides is
    composed once per test process: a compose is a function of conf/'s files and the overrides
    alone (no test edits conf/), and costs about ten times a copy of its result. A compose that
    fails is not kept, so each call that expects the failure meets it."""
    if overrides not in _COMPOSED:
        GlobalHydra.instance().clear()
        try:
            with initialize_config_dir(config_dir=CONF, version_base="1.3"):
                _COMPOSED[overrides] = compose("config", overrides=list(overrides))
        finally:
            GlobalHydra.instance().clear()
    return copy.deepcopy(_COMPOSED[overrides])


class ShippedRooms(Mapping):
    """Shipped rooms by name (conf/room/<name>.yaml), each built as a run builds it when a test
    first reads it, once per test process: a room is composed from the whole config (half a
    second), and a module that built its rooms as it is imported made every pytest worker pay
    for them while collecting, whichever tests it then ran. Rooms are frozen dataclasses, so
    tests can share them."""

    def __init__(self, *names: str):
        self.names = names

    def __getitem__(self, name: str):
        if name not in self.names:
            raise KeyError(name)
        return _shipped_room(name)

    def __iter__(self):
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)


@functools.cache
def _shipped_room(name: str):
    from cogmap.commands.world import load_room
    return load_room(name)


def smoke_cfg(data_dir: Path, output_dir: Path, *overrides: str, stage_dir: Path | None = None):
    """The config cogmap-train experiment=smoke <overrides> composes, writing under output_dir
    (the stage into stage_dir, default output_dir/run), its data cached in data_dir."""
    cfg = composed("experiment=smoke", *overrides)
    with open_dict(cfg):
        cfg.paths.data_dir = str(data_dir)
        cfg.paths.output_dir = str(output_dir)
        cfg.paths.stage_dir = str(stage_dir or output_dir / "run")
    return cfg


@pytest.fixture
def one_thread():
    """Torch on one thread while a test computes on small tensors outside a stage: a second
    thread only adds synchronisation, which costs ~30x when the other core is busy."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture
def make_cfg(tmp_path, data_dir):
    """make_cfg(*overrides, stage_dir=None) -> a composed smoke config writing under tmp_path."""

    def make(*overrides: str, stage_dir: Path | None = None):
        return smoke_cfg(data_dir, tmp_path, *overrides, stage_dir=stage_dir)

    yield make
    GlobalHydra.instance().clear()


def paper_network(*overrides: str):
    """The paper's network (method=paper) exactly as a run's config builds it."""
    return instantiate(composed("method=paper", *overrides).model.net)


def run_smoke_pipeline(run: Path, data_dir: Path, *overrides: str,
                       share: Path | None = None) -> dict:
    """cogmap-pipeline experiment=smoke <overrides> into `run` (sharing stages through `share`,
    if given); returns its summary."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        summary = run_pipeline(run, ["experiment=smoke", *overrides,
                                     f"paths.data_dir={data_dir}", f"paths.output_dir={run}"],
                               str(share) if share else None)
    GlobalHydra.instance().clear()
    return summary


@pytest.fixture(scope="session")
def shared_stages(tmp_path_factory) -> Path:
    """The test run's share_stages_dir: the smoke pipeline publishes its stages there."""
    return built_once(tmp_path_factory, "shared_stages")


@pytest.fixture(scope="session")
def smoke_pipeline(tmp_path_factory, data_dir, shared_stages) -> Path:
    """One smoke pipeline run (all five stages and the report, every measurement on) for the whole
    test run, its stages published to `shared_stages` for a run that would train them
    identically. Tests only read it; a test that needs to change it copies it first."""
    return built_once(tmp_path_factory, "pipeline", lambda run: run_smoke_pipeline(
        run, data_dir, "diagnostic.map_diagnostics=true", share=shared_stages))


def stage_on_smoke_data(cfg, seed: int = 0):
    """The stage module `cfg` builds (its network drawn after torch.manual_seed(seed)), set up
    on the stage's data as a trainer would set it up, and the stage's data module; the module is
    left without a trainer, so that its steps can be called directly."""
    torch.manual_seed(seed)
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net), seed=cfg.seed)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    module._trainer = SimpleNamespace(datamodule=data)   # setup() reads only the data module
    module.setup("fit")
    module._trainer = None
    return module, data


class Cut(Exception):
    """A run stopped from outside (the machine taken away)."""


class CutAtEpoch(Callback):
    """Stops a stage (any, or the one named by its class) as its epoch `epoch` starts, after the
    previous epoch's last.ckpt was written. Callbacks do not change a run's identity, so the same
    run started again without it resumes."""

    def __init__(self, epoch: int = 1, stage: str | None = None):
        self.epoch, self.stage = epoch, stage

    def on_train_epoch_start(self, trainer, pl_module):
        if trainer.current_epoch == self.epoch and self.stage in (None, type(pl_module).__name__):
            raise Cut(f"{type(pl_module).__name__} at epoch {self.epoch}")


class TrainedSteps(Callback):
    """Which stage trained which global steps in this process (a test empties `steps` first)."""
    steps: list[tuple[str, int]] = []

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx):
        TrainedSteps.steps.append((type(pl_module).__name__, trainer.global_step))

    @staticmethod
    def of(stage: str) -> list[int]:
        return [step for name, step in TrainedSteps.steps if name == stage]


class WeightsAtTrainStart(Callback):
    """The network's state dict as training starts (after a stage's re-initialisations)."""
    state: dict[str, torch.Tensor] = {}

    def on_train_start(self, trainer, pl_module):
        WeightsAtTrainStart.state = {k: v.detach().clone()
                                     for k, v in pl_module.net.state_dict().items()}


def callback(name: str, cls: type, **args) -> list[str]:
    """The overrides that add callback `cls` (one of the above) to a run."""
    return [f"+callbacks.{name}._target_={__name__}.{cls.__name__}",
            *(f"+callbacks.{name}.{k}={v}" for k, v in args.items())]


def run_command(main, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    """A console command (its `main`: cogmap.commands.train.main, cogmap.commands.pipeline.main, ...) run with
    these arguments from `cwd`, in this process: its exit status and what it printed. Tests of
    what a user sees take this path; a fresh interpreter would spend seconds importing torch and
    Lightning for every one-line error (a few tests still start one, for what only a shell sees)."""
    out, err = io.StringIO(), io.StringIO()
    argv, cwd_before, handlers = sys.argv, os.getcwd(), logging.root.handlers[:]
    level, threads = logging.root.level, torch.get_num_threads()
    code = 0
    sys.argv = [main.__module__, *args]
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            main()
    except SystemExit as exit_:
        code = exit_.code if isinstance(exit_.code, int) else int(exit_.code is not None)
    finally:
        sys.argv = argv
        os.chdir(cwd_before)
        for handler in logging.root.handlers[:]:  # Hydra's job logging, set up by the command
            if handler not in handlers:
                logging.root.removeHandler(handler)
                handler.close()
        logging.root.handlers[:] = handlers
        logging.root.setLevel(level)
        torch.set_num_threads(threads)  # a command's threads=N is its own
        GlobalHydra.instance().clear()
    return subprocess.CompletedProcess(sys.argv, code, out.getvalue(), err.getvalue())


def pytest_collection_modifyitems(items):
    """A test that reads the session's smoke pipeline is slow, as the pipeline tests are: the
    quick loop (-m "not slow") then never has to make one. The slow tests run first (each
    group in its files' order), so that under pytest -n the workers end on short tests instead
    of one waiting for the other's last pipeline."""
    for item in items:
        if "smoke_pipeline" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
