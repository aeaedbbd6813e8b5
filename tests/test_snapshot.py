"""A run outlives its machine: saved mid-stage, restored into a fresh directory, resumed to the
result of a run that was never interrupted."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from lightning.pytorch.callbacks import Callback

from cogmap.commands.train import run_stage
from cogmap.errors import CogmapError
from cogmap.runs import snapshot
from tests.conftest import run_smoke_pipeline, smoke_cfg


class Cut(Exception):
    """The machine taken away."""


class CutAtMapEpoch(Callback):
    """Stops the map stage as its second epoch starts, after the first epoch's last.ckpt."""

    def on_train_epoch_start(self, trainer, pl_module):
        if type(pl_module).__name__ == "MapStage" and trainer.current_epoch == 1:
            raise Cut()


class CountSteps(Callback):
    """Which stage trained which steps, in this process."""
    steps: list[tuple[str, int]] = []

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx):
        CountSteps.steps.append((type(pl_module).__name__, trainer.global_step))


# vision and the map alone: what a snapshot carries is the same for every stage, and two more
# stages would lengthen each of the three pipelines by half
ARGS = ("schedule.map.epochs=2", "report=false", "modalities=[vision,map]")
CUT = f"+callbacks.cut._target_={__name__}.CutAtMapEpoch"


@pytest.mark.slow
def test_a_run_saved_mid_stage_and_restored_elsewhere_ends_as_the_uninterrupted_one(tmp_path,
                                                                                  data_dir):
    clean = tmp_path / "clean"
    expected = run_smoke_pipeline(clean, data_dir, *ARGS)
    cut = tmp_path / "cut"
    with pytest.raises(Cut):
        run_smoke_pipeline(cut, data_dir, *ARGS, CUT)
    assert not (cut / "map" / "metrics.json").exists()

    manifest = snapshot.save(cut, tmp_path / "snap")
    assert manifest["stages"]["map"] == "running, after epoch 1"
    assert manifest["stages"]["navigate"] == "not started"
    held = set(manifest["files"])
    assert "map/checkpoints/last.ckpt" in held and "pretrain/model.pt" in held
    assert not any(f.endswith(("states.npz", "best.ckpt")) or "/tb/" in f for f in held)
    on_disk = {str(p.relative_to(tmp_path / "snap")) for p in (tmp_path / "snap").rglob("*")
               if p.is_file()}
    assert on_disk == held | {snapshot.MANIFEST}

    fresh = tmp_path / "elsewhere" / "run"
    snapshot.restore(tmp_path / "snap", fresh)
    CountSteps.steps = []
    resumed = run_smoke_pipeline(fresh, data_dir, *ARGS,
                                 f"+callbacks.count._target_={__name__}.CountSteps")
    assert resumed == expected
    # resumed, not restarted: the map stage ran its second epoch only, the stages before none
    map_steps = [step for stage, step in CountSteps.steps if stage == "MapStage"]
    per_epoch = len(map_steps)
    assert per_epoch and map_steps == list(range(per_epoch, 2 * per_epoch))
    assert {stage for stage, _ in CountSteps.steps} == {"MapStage", "NavigateStage"}
    for stage in expected:
        a = torch.load(clean / stage / "model.pt", weights_only=True)["state_dict"]
        b = torch.load(fresh / stage / "model.pt", weights_only=True)["state_dict"]
        assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a), stage
        # the finished stages' states.npz, left out of the snapshot, evaluated again alike
        with np.load(clean / stage / "states.npz") as x, np.load(fresh / stage / "states.npz") as y:
            assert x.files == y.files and all(np.array_equal(x[k], y[k]) for k in x.files), stage
    history = json.loads((fresh / snapshot.HISTORY).read_text())["history"]
    assert [("saved" in h, "restored" in h) for h in history] == [(True, False), (False, True)]


def test_a_damaged_snapshot_or_a_used_directory_is_refused(tmp_path):
    snap = tmp_path / "snap"
    (snap / "pretrain").mkdir(parents=True)
    (snap / "pretrain" / "model.pt").write_bytes(b"weights")
    (snap / snapshot.MANIFEST).write_text(json.dumps({
        "history": [], "resume_overrides": [], "stages": {},
        "files": {"pretrain/model.pt": {"bytes": 7, "sha256": snapshot.sha256(snap / "pretrain" / "model.pt")}}}))
    used = tmp_path / "used"
    used.mkdir()
    (used / "mine.txt").write_text("a user's file")
    with pytest.raises(CogmapError, match="not empty"):
        snapshot.restore(snap, used)
    assert (used / "mine.txt").read_text() == "a user's file"
    (snap / "pretrain" / "model.pt").write_bytes(b"weighty")
    with pytest.raises(CogmapError, match="damaged"):
        snapshot.restore(snap, tmp_path / "new")
    assert not (tmp_path / "new").exists()
    with pytest.raises(CogmapError, match="not a cogmap-pipeline run"):
        snapshot.save(used, tmp_path / "snap2")
    with pytest.raises(CogmapError, match="not a cogmap snapshot"):
        snapshot.save(tmp_path / "new", used)


@pytest.mark.slow
def test_a_shared_stage_written_with_another_gen_m_is_evaluated_again(tmp_path, data_dir):
    """A run may share its pretrain stage with a run that differs only in Gen^m (which pretrain
    neither trains nor uses), so a restored pretrain's model.pt can hold another Gen^m's weights:
    evaluated again for its states.npz, it gives the same figures and held-out states."""
    stage = tmp_path / "pretrain"
    cfg = lambda *more: smoke_cfg(data_dir, tmp_path, "stage=pretrain", "threads=1", *more,
                                  stage_dir=stage)
    recorded = run_stage(cfg("model/motion_generator=soft_argmax"))
    with np.load(stage / "states.npz") as saved:
        expected = {k: saved[k] for k in saved.files}
    (stage / "states.npz").unlink()   # as a snapshot leaves it
    assert run_stage(cfg("model/motion_generator=change_argmax")) == recorded
    with np.load(stage / "states.npz") as again:
        assert again.files == list(expected)
        assert all(np.array_equal(again[k], expected[k]) for k in again.files)
