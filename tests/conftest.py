"""Fixtures that compose the project's real configs (as lightning-hydra-template does), pointed
at temporary directories."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

from cogmap.pipeline import run_pipeline
from hydra.core.global_hydra import GlobalHydra
from omegaconf import open_dict

CONF = str(Path(__file__).resolve().parent.parent / "conf")

if os.environ.get("PYTEST_XDIST_WORKER"):
    # Under pytest -n, each worker computes on one thread (and so do the commands it starts):
    # two workers of two threads each on two cores wait on each other's threads.
    os.environ["OMP_NUM_THREADS"] = "1"
    torch.set_num_threads(1)


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory) -> Path:
    """One dataset cache for the whole session (smoke datasets are tiny)."""
    return tmp_path_factory.mktemp("data")


@pytest.fixture
def make_cfg(tmp_path, data_dir):
    """make_cfg(*overrides, stage_dir=None) -> a composed smoke config writing under tmp_path."""

    def make(*overrides: str, stage_dir: Path | None = None):
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = compose("config", overrides=["experiment=smoke", *overrides])
        with open_dict(cfg):
            cfg.paths.data_dir = str(data_dir)
            cfg.paths.output_dir = str(tmp_path)
            cfg.paths.stage_dir = str(stage_dir or tmp_path / "run")
        return cfg

    yield make
    GlobalHydra.instance().clear()


def paper_network(*overrides: str):
    """The paper's network (method=paper) exactly as a run's config builds it."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose("config", overrides=["method=paper", *overrides])
    GlobalHydra.instance().clear()
    return instantiate(cfg.model.net)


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
def smoke_pipeline(tmp_path_factory, data_dir) -> Path:
    """One smoke pipeline run (all five stages and the report, every measurement on) for the whole
    session. Tests only read it; a test that needs to change it copies it first."""
    run = tmp_path_factory.mktemp("pipeline")
    run_smoke_pipeline(run, data_dir, "diagnostic.map_diagnostics=true")
    return run
