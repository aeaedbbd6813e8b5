"""Runs survive interruption, refuse damaged inputs, and reproduce exactly for a seed."""
from __future__ import annotations

import errno
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from cogmap.commands.train import main as train_main, run_stage
from cogmap.errors import CogmapError
from tests.conftest import TrainedSteps, callback, run_command

ROOT = Path(__file__).resolve().parent.parent


# Epochs of the interrupted stage: enough that a kill as the first checkpoint appears lands
# mid-stage (each epoch is a fraction of a second), few enough that the stage, run twice, is short.
EPOCHS = 10


def train_args(run: Path, data: Path) -> list[str]:
    return ["experiment=smoke", "threads=1", f"schedule.pretrain.epochs={EPOCHS}", "data.n_train=8",
            f"paths.data_dir={data}", f"hydra.run.dir={run}"]


def env():
    return {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}


@pytest.mark.slow
def test_sigkill_mid_stage_then_resume_matches_uninterrupted(tmp_path, data_dir):
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.Popen([sys.executable, "-m", "cogmap.commands.train", *train_args(killed, data_dir)],
                            cwd=tmp_path, env=env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    last = killed / "checkpoints" / "last.ckpt"
    deadline = time.time() + 120
    while not last.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert last.exists() and not (killed / "metrics.json").exists(), "not killed mid-stage"
    epoch_at_kill = torch.load(last, weights_only=False)["epoch"]
    assert epoch_at_kill < EPOCHS - 1

    # the same command again (in this process: the kill was what needed a process of its own)
    TrainedSteps.steps = []
    resumed = run_command(train_main, *train_args(killed, data_dir),
                          *callback("steps", TrainedSteps), cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "resuming stage pretrain" in (killed / "train.log").read_text()
    # resumed, not restarted: the epochs after the kept checkpoint's alone trained
    per_epoch = torch.load(last, weights_only=False)["global_step"] // EPOCHS
    assert TrainedSteps.of("PredictionStage") == list(range((epoch_at_kill + 1) * per_epoch,
                                                            EPOCHS * per_epoch))
    assert run_command(train_main, *train_args(clean, data_dir), cwd=tmp_path).returncode == 0
    a = json.loads((killed / "metrics.json").read_text())
    b = json.loads((clean / "metrics.json").read_text())
    assert a == b
    assert torch.load(last, weights_only=False)["epoch"] == EPOCHS - 1


def fill_the_disk_at(monkeypatch, name: str, call: int) -> None:
    """The `call`-th write of a file called `name` finds the disk full half-way."""
    import cogmap.runs.io
    real, seen = cogmap.runs.io._write_all, {"n": 0}

    def write(path, handle, data):
        if path.name == name:
            seen["n"] += 1
            if seen["n"] == call:
                handle.write(data[: len(data) // 2])
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(path, handle, data)

    monkeypatch.setattr(cogmap.runs.io, "_write_all", write)


@pytest.mark.slow   # trains a stage twice (the quick loop keeps the other one-line faults)
def test_a_full_disk_while_checkpointing_is_one_line_and_the_run_resumes(tmp_path, data_dir,
                                                                         monkeypatch):
    args = [*train_args(tmp_path / "run", data_dir), "schedule.pretrain.epochs=3"]
    fill_the_disk_at(monkeypatch, "last.ckpt", 2)   # after the first epoch's checkpoint
    result = run_command(train_main, *args, cwd=tmp_path)
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if line.startswith("cogmap")]
    assert len(errors) == 1 and "Traceback" not in result.stderr, result.stderr
    last = tmp_path / "run" / "checkpoints" / "last.ckpt"
    assert errors[0].startswith(f"cogmap: error: no space left on the device for {last} (it "
                                f"needs ") and "run the same command again" in errors[0]
    assert torch.load(last, weights_only=True)["epoch"] == 0   # the previous one, whole
    assert sorted(p.name for p in last.parent.iterdir()) == ["best.ckpt", "last.ckpt"]

    monkeypatch.undo()   # space again: the same command goes on from the first epoch
    assert run_command(train_main, *args, cwd=tmp_path).returncode == 0
    assert "resuming stage pretrain" in (tmp_path / "run" / "train.log").read_text()
    clean = [*train_args(tmp_path / "clean", data_dir), "schedule.pretrain.epochs=3"]
    assert run_command(train_main, *clean, cwd=tmp_path).returncode == 0
    assert json.loads((tmp_path / "run" / "metrics.json").read_text()) == json.loads(
        (tmp_path / "clean" / "metrics.json").read_text())


@pytest.mark.slow   # trains a stage, interrupted, then resumes it
def test_ctrl_c_during_a_stage_says_how_to_resume(tmp_path, data_dir, monkeypatch):
    from cogmap.stages.base import Stage
    real = Stage.on_train_batch_end

    def ctrl_c_in_the_second_epoch(self, outputs, batch, batch_idx):
        if self.global_step >= 6:
            raise KeyboardInterrupt
        return real(self, outputs, batch, batch_idx)

    monkeypatch.setattr(Stage, "on_train_batch_end", ctrl_c_in_the_second_epoch)
    run = tmp_path / "run"
    args = train_args(run, data_dir)
    result = run_command(train_main, *args, cwd=tmp_path)
    assert result.returncode == 130 and "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("cogmap")]
    command = ["cogmap-train", *args[:-1], f"hydra.run.dir={run}"]
    assert lines == [f"cogmap: interrupted; to resume, run {shlex.join(command)}"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # Ctrl-C works again

    monkeypatch.undo()
    resumed = run_command(train_main, *shlex.split(lines[0].split("run ", 1)[1])[1:],
                          cwd=tmp_path)
    assert resumed.returncode == 0
    assert "resuming stage pretrain" in (run / "train.log").read_text()


def test_ctrl_c_before_training_is_one_line(tmp_path, data_dir, monkeypatch):
    import cogmap.commands.train

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cogmap.commands.train, "stage_datamodule", interrupted)
    result = run_command(train_main, *train_args(tmp_path / "run", data_dir), cwd=tmp_path)
    assert result.returncode == 130 and "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("cogmap: interrupted; to resume, run ")


def test_finished_stage_is_not_trained_again(make_cfg, tmp_path):
    cfg = make_cfg(stage_dir=tmp_path / "s")
    first = run_stage(cfg)
    mtime = (tmp_path / "s" / "model.pt").stat().st_mtime_ns
    assert run_stage(cfg) == first
    assert (tmp_path / "s" / "model.pt").stat().st_mtime_ns == mtime


@pytest.mark.slow
def test_same_seed_same_metrics_other_seed_differs(make_cfg, tmp_path):
    from cogmap.runs.checkpoints import read_state_dict
    previous = None
    for stage in ["pretrain", "extend", "map", "navigate"]:
        init = [f"init_from={tmp_path / previous / 'model.pt'}"] if previous else []
        a = run_stage(make_cfg(f"stage={stage}", *init, stage_dir=tmp_path / f"{stage}0"))
        b = run_stage(make_cfg(f"stage={stage}", *init, stage_dir=tmp_path / f"{stage}1"))
        assert a == b, stage
        previous = f"{stage}0"
    c = run_stage(make_cfg("seed=1", stage_dir=tmp_path / "seed1"))
    assert c != json.loads((tmp_path / "pretrain0" / "metrics.json").read_text())
    w0 = read_state_dict(tmp_path / "pretrain0" / "model.pt")[0]
    w1 = read_state_dict(tmp_path / "seed1" / "model.pt")[0]
    assert not torch.equal(w0["lstm.lstm.weight_hh_l0"], w1["lstm.lstm.weight_hh_l0"])


def test_non_finite_loss_stops_with_the_step_and_keeps_last_checkpoint(make_cfg, tmp_path,
                                                                        monkeypatch):
    import cogmap.stages.prediction as prediction
    real = prediction.prediction_loss
    calls = {"n": 0}

    def poisoned(pred, target):
        calls["n"] += 1
        loss = real(pred, target)
        return loss * float("nan") if calls["n"] > 6 else loss

    monkeypatch.setattr(prediction, "prediction_loss", poisoned)
    stage_dir = tmp_path / "nan"
    with pytest.raises(FloatingPointError, match=r"non-finite (train|val)/loss = nan at step \d+"):
        run_stage(make_cfg("schedule.pretrain.epochs=5", stage_dir=stage_dir))
    assert (stage_dir / "checkpoints" / "last.ckpt").exists()
    assert not (stage_dir / "metrics.json").exists()


def test_corrupt_checkpoints_are_refused(make_cfg, tmp_path):
    stage_dir = tmp_path / "p"
    run_stage(make_cfg(stage_dir=stage_dir))
    model = stage_dir / "model.pt"
    model.write_bytes(model.read_bytes()[:1000])
    with pytest.raises(CogmapError, match="not a readable checkpoint"):
        run_stage(make_cfg("stage=extend", f"init_from={model}", stage_dir=tmp_path / "e"))
    (stage_dir / "metrics.json").unlink()  # as if the stage had been interrupted
    last = stage_dir / "checkpoints" / "last.ckpt"
    last.write_bytes(last.read_bytes()[:-500])
    with pytest.raises(CogmapError, match="last.ckpt is unreadable"):
        run_stage(make_cfg(stage_dir=stage_dir))


@pytest.mark.slow
def test_two_runs_started_together_get_their_own_directories(tmp_path):
    cmd = [sys.executable, "-m", "cogmap.commands.train", "data.batch_size=0"]  # fails fast, after Hydra
    procs = [subprocess.Popen(cmd, cwd=tmp_path, env=env(), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL) for _ in range(2)]
    assert [p.wait(timeout=120) for p in procs] == [2, 2]
    runs = list((tmp_path / "outputs" / "train").iterdir())
    assert len(runs) == 2
