"""Interrupted between epochs and started again, a stage of every kind and a whole pipeline
resume: they train exactly the steps they had left, from the weights they stopped at, and end as
the run that was never interrupted. And a stage trains to the same bits in another process, as
sharing stages between runs assumes."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf, open_dict

from cogmap.commands.train import run_stage
from cogmap.runs.checkpoints import read_state_dict
from tests.conftest import (Cut, CutAtEpoch, TrainedSteps, WeightsAtTrainStart, callback,
                            run_smoke_pipeline, smoke_cfg)

ROOT = Path(__file__).resolve().parent.parent

# stage kind -> (its schedule entry, its LightningModule, the stage whose weights it starts from)
KINDS = {"pretrain": ("pretrain", "PredictionStage", None),
         "extend": ("extend_hearing", "PredictionStage", "pretrain"),
         "map": ("map", "MapStage", "pretrain"),
         "navigate": ("navigate", "NavigateStage", "map")}


@pytest.fixture(scope="module")
def starts(smoke_pipeline) -> dict[str, Path]:
    """The weights the later stage kinds start from: the session pipeline's stages'."""
    return {stage: smoke_pipeline / stage / "model.pt" for stage in ("pretrain", "map")}


def assert_same_stage(a: Path, b: Path) -> None:
    """Two stage directories hold the same result: metrics, weights and held-out states."""
    assert json.loads((a / "metrics.json").read_text()) == json.loads((b / "metrics.json").read_text())
    wa, wb = read_state_dict(a / "model.pt")[0], read_state_dict(b / "model.pt")[0]
    assert wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)
    with np.load(a / "states.npz") as x, np.load(b / "states.npz") as y:
        assert x.files == y.files and all(np.array_equal(x[k], y[k]) for k in x.files)


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(KINDS))
def test_an_interrupted_stage_resumes_where_it_stopped(kind, starts, data_dir, tmp_path):
    """Two epochs, cut as the second starts, started again on its directory: the second epoch's
    steps alone train, from the first epoch's weights, to the uninterrupted stage's result. A
    restart would train the first epoch's steps again."""
    key, module, previous = KINDS[kind]
    overrides = [f"stage={kind}", f"schedule.{key}.epochs=2", "threads=1",
                 *([f"init_from={starts[previous]}"] if previous else [])]
    cfg = lambda where, *more: smoke_cfg(data_dir, tmp_path, *overrides, *more,
                                         stage_dir=tmp_path / where)
    clean = run_stage(cfg("clean"))
    per_epoch = torch.load(tmp_path / "clean" / "checkpoints" / "last.ckpt",
                           weights_only=True)["global_step"] // 2

    with pytest.raises(Cut):
        run_stage(cfg("cut", *callback("cut", CutAtEpoch, epoch=1)))
    cut = tmp_path / "cut"
    assert (cut / "checkpoints" / "last.ckpt").is_file() and not (cut / "metrics.json").exists()
    after_first = read_state_dict(cut / "checkpoints" / "last.ckpt")[0]

    TrainedSteps.steps = []
    resumed = run_stage(cfg("cut", *callback("steps", TrainedSteps),
                            *callback("start", WeightsAtTrainStart)))
    assert per_epoch > 0
    assert TrainedSteps.steps == [(module, step) for step in range(per_epoch, 2 * per_epoch)]
    assert all(torch.equal(after_first[k], WeightsAtTrainStart.state[k]) for k in after_first)
    assert resumed == clean
    assert_same_stage(tmp_path / "clean", cut)


@pytest.mark.slow
def test_an_interrupted_pipeline_skips_its_finished_stages_and_resumes_the_interrupted_one(
        data_dir, tmp_path):
    """A pipeline cut in its map stage's second epoch, started again on its directory: the
    finished stages train nothing, the map stage trains its second epoch only and ends as an
    uninterrupted map stage of the same config, and navigation then trains in full. (Vision and
    the map alone: resuming is the same for every stage.)"""
    args = ("schedule.map.epochs=2", "report=false", "modalities=[vision,map]")
    run = tmp_path / "run"
    with pytest.raises(Cut):
        run_smoke_pipeline(run, data_dir, *args, *callback("cut", CutAtEpoch, epoch=1,
                                                            stage="MapStage"))
    assert (run / "map" / "checkpoints" / "last.ckpt").is_file()
    assert not (run / "map" / "metrics.json").exists() and not (run / "navigate").exists()

    TrainedSteps.steps = []
    summary = run_smoke_pipeline(run, data_dir, *args, *callback("steps", TrainedSteps))
    assert list(summary) == ["pretrain", "map", "navigate"]
    assert {stage for stage, _ in TrainedSteps.steps} == {"MapStage", "NavigateStage"}
    navigate = TrainedSteps.of("NavigateStage")
    per_epoch = len(TrainedSteps.of("MapStage"))
    assert per_epoch and TrainedSteps.of("MapStage") == list(range(per_epoch, 2 * per_epoch))
    assert navigate == list(range(len(navigate))) and navigate

    # the same map stage, never interrupted
    cfg = OmegaConf.load(run / "map" / "config.yaml")
    with open_dict(cfg):
        del cfg.callbacks["steps"]
        cfg.paths.stage_dir = str(tmp_path / "clean_map")
    run_stage(cfg)
    assert_same_stage(tmp_path / "clean_map", run / "map")


@pytest.mark.slow
def test_a_pipeline_trains_to_the_same_bits_in_two_processes(tmp_path, data_dir):
    """The same pipeline (vision, then the map, then navigation) in two fresh interpreters at
    once, with other hash seeds: every stage's metrics, weights and held-out states agree to the
    bit, which is what lets one run copy a stage another run trained."""
    def start(name: str, hash_seed: str):
        env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT),
               "PYTHONHASHSEED": hash_seed}
        return subprocess.Popen(
            [sys.executable, "-m", "cogmap.commands.pipeline", "experiment=smoke", "threads=1",
             "report=false", "modalities=[vision,map]", f"paths.data_dir={data_dir}",
             f"hydra.run.dir={tmp_path / name}"],
            cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    procs = {"a": start("a", "1"), "b": start("b", "2")}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-3000:]
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert list(summary) == ["pretrain", "map", "navigate"]
    assert summary == json.loads((tmp_path / "b" / "summary.json").read_text())
    for stage in summary:
        assert_same_stage(tmp_path / "a" / stage, tmp_path / "b" / stage)
