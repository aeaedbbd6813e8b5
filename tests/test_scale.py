"""Scaling out with the same configs: DDP on two CPU processes (gloo) trains a smoke stage, the
GPU, DDP and launcher configs compose as documented, and the networks assume no device."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.utils import instantiate
from omegaconf import OmegaConf
from lightning.pytorch.callbacks import Callback

from cogmap.runs.checkpoints import read_state_dict
from tests.conftest import CONF, paper_network

REPO = Path(__file__).resolve().parent.parent


def _compose(*overrides: str, hydra: bool = False):
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            return compose("config", overrides=list(overrides), return_hydra_config=hydra)
    finally:
        GlobalHydra.instance().clear()


# --- DDP ------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_ddp_on_two_cpu_processes_trains_a_smoke_stage(tmp_path):
    """`cogmap-train trainer=ddp` with 2 CPU processes: Lightning starts the second process by
    running the same command again (into the same Hydra run directory), the processes meet over
    gloo, each trains on its half of the sequences, and the stage's outputs are written."""
    run = tmp_path / "run"
    exe = Path(sys.executable).with_name("cogmap-train")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "cogmap.commands.train"]
    cmd += ["experiment=smoke", "stage=pretrain", "trainer=ddp", "trainer.accelerator=cpu",
            "trainer.devices=2", "threads=1", f"paths.data_dir={tmp_path / 'data'}",
            f"hydra.run.dir={run}"]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "HYDRA_FULL_ERROR": "1"}
    proc = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]

    metrics = json.loads((run / "metrics.json").read_text())
    assert math.isfinite(metrics["pred_loss"])
    # smoke: 4 sequences in batches of 2 are 2 steps for one process, 1 for each of two (the
    # two met: each took its half)
    ckpt = torch.load(run / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    assert ckpt["global_step"] == 1

    # It trained: the trainable parts left their initial weights, the rest kept them. The
    # initial weights are rebuilt as cogmap-train builds them (each part from the seed).
    from cogmap.stages.network import build_network

    cfg = _compose("experiment=smoke", "stage=pretrain")
    initial = build_network(cfg.model.net, cfg.seed).state_dict()
    trained, _ = read_state_dict(run / "model.pt")
    trainable = ("lstm.", "encoders.vision.", "decoders.vision.")
    changed = {k for k in initial if initial[k].is_floating_point()
               and not torch.equal(initial[k], trained[k])}
    assert changed and all(k.startswith(trainable) for k in changed)
    assert any(k.startswith("lstm.") for k in changed)
    assert torch.equal(initial["encoders.map.fcs.0.0.weight"], trained["encoders.map.fcs.0.0.weight"])


def test_ddp_config_is_lightnings_ddp_strategy():
    trainer = _compose("trainer=ddp", "trainer.accelerator=cpu", "trainer.devices=2").trainer
    assert trainer.strategy == "ddp" and trainer.devices == 2 and trainer.num_nodes == 1
    assert trainer.max_epochs == _compose().trainer.max_epochs  # everything else as trainer=cpu
    made = instantiate(trainer, logger=False, enable_checkpointing=False,
                       enable_progress_bar=False, max_epochs=1)
    assert type(made.strategy).__name__ == "DDPStrategy"
    assert made.num_devices == 2


# --- GPU ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("precision", ["32-true", "16-mixed", "bf16-mixed"])
def test_gpu_config_selects_cuda_and_mixed_precision(precision):
    trainer = _compose("trainer=gpu", f"trainer.precision={precision}").trainer
    assert trainer.accelerator == "gpu" and trainer.devices == 1
    assert trainer.precision == precision
    assert trainer.deterministic is False  # cuBLAS is not deterministic without an env variable
    assert trainer.max_epochs == _compose().trainer.max_epochs


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU")
def test_a_smoke_stage_trains_on_the_gpu_with_mixed_precision(make_cfg):
    from cogmap.commands.train import run_stage

    metrics = run_stage(make_cfg("trainer=gpu", "trainer.precision=16-mixed"))
    assert math.isfinite(metrics["pred_loss"])


def test_networks_create_nothing_on_the_cpu_behind_the_callers_back():
    """Every modality's encoder and decoder, the shared LSTM, Gen^m and Gen^nav run on the meta
    device: a tensor made on the CPU inside a forward pass would fail there, as on a GPU."""
    net = paper_network().to("meta").eval()
    shapes = {"vision": (3, 16, 64), "hearing": (4,), "touch": (16,), "map": (3, 64, 64)}
    for modality, shape in shapes.items():
        f = net.encode(modality, torch.empty(2, *shape, device="meta"))
        assert f.device.type == "meta" and f.shape == (2, 64)
        y = net.decode(modality, torch.empty(2, 128, device="meta"))
        assert y.device.type == "meta" and y.shape == (2, *shape)
    features = torch.empty(2, 5, 64, device="meta")
    h, (h_n, c_n) = net.lstm(features, net.motion_generator(torch.empty(2, 6, 64, device="meta")))
    assert h.device.type == h_n.device.type == "meta"
    out = net.navigate(torch.empty(2, 128, device="meta"), (h_n, c_n), steps=3)
    assert out["motions"].device.type == "meta"


# --- sweeps ---------------------------------------------------------------------------------------


class MeetTheOtherJob(Callback):
    """As its stage starts training, a job says which process it is and how many threads its
    torch computes on, then waits for the sweep's other job to get as far: jobs run one after
    the other never meet, and the first one stops there."""

    def __init__(self, folder: str, jobs: int = 2, timeout: float = 120.0):
        self.folder, self.jobs, self.timeout = Path(folder), jobs, timeout

    def on_train_start(self, trainer, pl_module):
        self.folder.mkdir(parents=True, exist_ok=True)
        job = Path(trainer.default_root_dir).name
        (self.folder / job).write_text(f"{os.getpid()} {torch.get_num_threads()}")
        deadline = time.time() + self.timeout
        while len(list(self.folder.iterdir())) < self.jobs:
            if time.time() > deadline:
                raise TimeoutError("the other job of the sweep never started")
            time.sleep(0.05)


@pytest.mark.slow
def test_joblib_launcher_runs_parallel_jobs_and_threads_is_a_job_setting(tmp_path):
    """hydra/launcher=joblib: the sweep's two jobs train at the same time, each in a process of
    its own, each on the threads its own `threads` gives it (1 and 2: not the launcher's
    default), and each finishes its stage."""
    sweep, met = tmp_path / "sweep", tmp_path / "met"
    cmd = [sys.executable, "-m", "cogmap.commands.train", "-m", "hydra/launcher=joblib",
           "hydra.launcher.n_jobs=2", "experiment=smoke", "threads=1,2",
           f"paths.data_dir={tmp_path / 'data'}", f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=${hydra.job.num}",
           f"+callbacks.meet._target_={__name__}.MeetTheOtherJob", f"+callbacks.meet.folder={met}"]
    # (not pytest-xdist's worker settings: importing this module in a job would import
    # tests/conftest.py, which sets a worker's torch to one thread)
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("PYTEST_") and k != "OMP_NUM_THREADS"}
    proc = subprocess.Popen(cmd, cwd=tmp_path, env={**env, "PYTHONPATH": str(REPO)},
                            stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    out, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, out[-3000:]
    assert sorted(p.parent.name for p in sweep.glob("*/metrics.json")) == ["0", "1"]
    jobs = {p.name: [int(n) for n in p.read_text().split()] for p in met.iterdir()}
    assert sorted(jobs) == ["0", "1"]
    pids = {pid for pid, _ in jobs.values()}
    assert len(pids) == 2 and proc.pid not in pids   # (not the sweep's own process)
    for job, (_, threads) in jobs.items():
        assert threads == OmegaConf.load(sweep / job / "config.yaml").threads
    assert {threads for _, threads in jobs.values()} == {1, 2}


# The keys of hydra-submitit-launcher 1.2.0's SlurmQueueConf (the plugin is not installed here).
SUBMITIT_SLURM_KEYS = {
    "_target_", "submitit_folder", "timeout_min", "cpus_per_task", "gpus_per_node",
    "tasks_per_node", "mem_gb", "nodes", "name", "stderr_to_stdout", "partition", "qos",
    "comment", "constraint", "exclude", "gres", "cpus_per_gpu", "gpus_per_task", "mem_per_gpu",
    "mem_per_cpu", "account", "signal_delay_s", "max_num_timeout", "additional_parameters",
    "array_parallelism", "setup",
}


def test_submitit_slurm_launcher_config_fits_the_plugin_schema():
    cfg = _compose("hydra/launcher=submitit_slurm", "threads=${hydra:launcher.cpus_per_task}",
                   hydra=True)
    launcher = cfg.hydra.launcher
    assert set(launcher) <= SUBMITIT_SLURM_KEYS
    assert launcher._target_ == ("hydra_plugins.hydra_submitit_launcher.submitit_launcher."
                                 "SlurmLauncher")
    assert launcher.tasks_per_node == 1 and launcher.max_num_timeout >= 1
