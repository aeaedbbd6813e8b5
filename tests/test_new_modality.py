"""A modality the package has never heard of is one sense function and one config file: here a
smell, defined in this module and in a file the test writes, is learnt by the extend stage of
a smoke pipeline and reported like any other modality."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from cogmap.analysis.rundir import Run
from cogmap.commands.pipeline import main as pipeline_main
from cogmap.commands.train import run_stage
from cogmap.errors import CogmapError
from cogmap.runs.checkpoints import read_state_dict
from tests.conftest import run_command, run_smoke_pipeline

REPO = Path(__file__).resolve().parent.parent
SOURCES = np.array([[6.0, -4.0], [-7.0, 5.0]])   # where the two smells come from


def smell(room, positions: np.ndarray) -> np.ndarray:
    """The smell of each of two sources, fading with distance: (N, 2) float32 in (0, 1]."""
    distance = np.linalg.norm(positions[:, None, :] - SOURCES[None], axis=-1)
    return np.exp(-distance / room.half_size).astype(np.float32)


SMELL = """\
# @package _global_
# Two smells, each fading with the distance from its source.
modalities:
  smell:
    sense: {_target_: tests.test_new_modality.smell, _partial_: true}
    learnt_by: extend
    encode_all: true
    encoder: {_target_: cogmap.models.MLPEncoder, in_size: IN_SIZE, hidden: [32, "${model.feature_size}"]}
    decoder: {_target_: cogmap.models.MLPDecoder, out_size: 2, hidden: [32], in_size: "${model.hidden_size}"}
    datamodule:
      _target_: cogmap.data.SequenceDataModule
      n_train: ${schedule.${stage.schedule_key}.n_train}
      n_val: ${data.n_val}
"""


def smell_config(conf: Path, in_size: int = 2) -> list[str]:
    """Write conf/modalities/smell.yaml under `conf`; the overrides that add it to a run (with
    hearing and touch left out, so that nothing may count on them)."""
    (conf / "modalities").mkdir(parents=True)
    (conf / "modalities" / "smell.yaml").write_text(SMELL.replace("IN_SIZE", str(in_size)))
    return [f"hydra.searchpath=[file://{conf}]", "modalities=[vision,smell,map]"]


@pytest.mark.slow   # a whole pipeline and its report
def test_new_modality_smell_is_learnt_by_extend_and_reported(tmp_path, data_dir):
    run = tmp_path / "run"
    summary = run_smoke_pipeline(run, data_dir, *smell_config(tmp_path / "conf"))

    assert list(summary) == ["pretrain", "extend_smell", "map", "navigate"]
    # no schedule entry of its own: the experiment's extend entry, smoke's one epoch
    smell_cfg = Run(run).stage_config("extend_smell")
    assert smell_cfg.stage.schedule_key == "extend" and smell_cfg.stage.epochs == 1
    metrics = json.loads((run / "extend_smell" / "metrics.json").read_text())
    assert math.isfinite(metrics["probe_error"]) and metrics["probe_error"] > 0
    assert metrics == summary["extend_smell"]
    states = np.load(run / "extend_smell" / "states.npz")
    assert states["smell_h"].shape[:2] == states["smell_positions"].shape[:2]
    assert states["smell_actual"].shape[-1] == 2  # what the sense gives: two smells
    # its own encoder and decoder, trained from the pretrained LSTM's weights on
    weights = read_state_dict(run / "extend_smell" / "model.pt")[0]
    assert any(k.startswith("encoders.smell.") for k in weights)
    assert not any(k.startswith("encoders.hearing.") for k in weights)

    analysis = json.loads((run / "analysis.json").read_text())["runs"][0]
    assert list(analysis["modalities"]) == ["vision", "smell", "map"]
    assert list(analysis["stages"]) == list(summary)
    measured = analysis["modalities"]["smell"]
    # the report's probe is the stage's, from the same saved states
    assert measured["probe"]["error"] == pytest.approx(metrics["probe_error"], rel=1e-4)
    assert measured["vision_probe"] is not None   # read in vision's space, as hearing is

    report = (run / "report.md").read_text()
    assert f"| smell probe error | {metrics['probe_error']:.2f} |" in report
    header = next(line for line in report.splitlines() if line.startswith("|  | vision"))
    assert header.split(" | ")[1:] == ["vision", "smell", "map |"]   # the modalities table
    assert "| pretrain | extend_smell | map | navigate |" in report   # the runs table
    assert "| hearing probe error |" not in report   # (the paper's claims on it: "not run")
    assert "(figures/predictions_smell.png)" in report


def test_new_modality_whose_encoder_does_not_fit_its_sense_is_refused(tmp_path, data_dir):
    """Refused in one line before any stage trains."""
    with pytest.raises(CogmapError) as err:
        run_smoke_pipeline(tmp_path / "run", data_dir, *smell_config(tmp_path / "conf", in_size=3))
    assert str(err.value) == ("modalities.smell.encoder does not take what modalities.smell.sense "
                              "gives: frames of shape (2,)")
    assert not (tmp_path / "run" / "pretrain").exists()


def test_new_modality_from_the_command_line_reaches_every_stage(tmp_path):
    """cogmap-pipeline hands the extra config directory to each stage's config: the smell that
    does not fit is found there (in its extend stage's config) and refused in one line."""
    overrides = smell_config(tmp_path / "conf", in_size=3)
    result = run_command(pipeline_main, "experiment=smoke", *overrides,
                         f"hydra.run.dir={tmp_path / 'run'}", cwd=REPO)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        "cogmap: error: modalities.smell.encoder does not take what modalities.smell.sense "
        "gives: frames of shape (2,)"]


def test_the_pipeline_follows_the_modalities_list(make_cfg):
    """The pretrain modality first, then one extend stage per extend modality in list order,
    the map and navigation; joint pretraining learns the pretrain and extend ones at once."""
    cfg = make_cfg("modalities=[touch,map,vision,hearing]")
    assert [step[0] for step in cfg.pipeline] == ["pretrain", "extend_touch", "extend_hearing",
                                                  "map", "navigate"]
    assert list(instantiate(cfg.model.net).encoders) == ["touch", "map", "vision", "hearing"]
    joint = make_cfg("stage=pretrain_joint", "modalities=[vision,touch,map]")
    assert list(joint.stage.module.modalities) == ["vision", "touch"]
    assert list(joint.stage.parts) == ["vision", "touch"]


def test_runs_made_before_modalities_were_listed_read_as_the_papers():
    """A run directory whose config has no `modalities` (docs/runs/) has the paper's four and
    the stages its config's pipeline lists."""
    run = Run(REPO / "docs" / "runs" / "cogmap_quick_pre20_seed1")
    assert "modalities" not in run.config
    assert run.modalities == ["vision", "hearing", "touch", "map"]
    assert run.stages == ["pretrain", "extend_hearing", "extend_touch", "map", "navigate"]


def test_a_modality_added_leaves_the_pretrain_stage_as_it_was(tmp_path, make_cfg):
    """With and without smell is a controlled comparison: every part of the network is drawn
    from (seed, its name) alone (cogmap/stages/network.py), so the pretrain stage starts from the
    same weights, trains on the same batches and masks, and ends bit-identical (one process: the
    same sums in the same order). Gen^m and Gen^nav, built after the new encoder and decoder,
    start the same too."""
    with_smell = smell_config(tmp_path / "conf")
    runs = {}
    for name, modalities in (("with", with_smell), ("without", ["modalities=[vision,map]"])):
        cfg = make_cfg("stage=pretrain", *modalities, stage_dir=tmp_path / name)
        runs[name] = (run_stage(cfg), read_state_dict(tmp_path / name / "model.pt")[0])
    (metrics, weights), (metrics_without, weights_without) = runs["with"], runs["without"]
    assert any(k.startswith("encoders.smell.") for k in weights)
    shared = [k for k in weights if not k.startswith(("encoders.smell.", "decoders.smell."))]
    assert sorted(shared) == sorted(weights_without)
    for key in shared:
        assert torch.equal(weights[key], weights_without[key]), key
    assert metrics == metrics_without
