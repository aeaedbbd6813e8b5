"""A multirun of cogmap-pipeline: one directory per job, and the sweep's report at its end."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogmap.commands.pipeline import main as pipeline_main
from tests.conftest import run_command

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_multirun_gives_each_job_a_directory_and_ends_with_the_sweep_report(tmp_path, data_dir):
    sweep = tmp_path / "sweep"
    # Hydra's basic launcher runs the jobs one after another in this process
    # (report=false: each job leaves its report to the sweep's; vision and the map alone: the
    # sweep's plumbing is the same for every modality, and hearing and touch would double a job)
    result = run_command(pipeline_main, "-m", "experiment=smoke", "seed=0,1", "threads=1",
                         "report=false", "modalities=[vision,map]", f"paths.data_dir={data_dir}",
                         f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    jobs = sorted(p.name for p in sweep.iterdir() if (p / "summary.json").exists())
    assert jobs == [f"{i}_experiment=smoke,modalities=[vision,map],seed={i}" for i in (0, 1)]
    report = (sweep / "report.md").read_text()
    assert "2 runs, seeds 0, 1" in report and "2.2 ± 0.9" in report
    for job in jobs:
        assert f"| {job} |" in report
        assert not (sweep / job / "report.md").exists()
    assert (sweep / "analysis.json").is_file()
    # the sweep's final figures as a table, one row a job
    import csv
    rows = list(csv.DictReader((sweep / "summary.csv").open()))
    assert [r["run"] for r in rows] == jobs and [r["seed"] for r in rows] == ["0", "1"]
    summary = json.loads((sweep / jobs[1] / "summary.json").read_text())
    assert float(rows[1]["navigate/error_mean"]) == pytest.approx(summary["navigate"]["error_mean"])


def test_ablation_experiment_is_one_multirun_over_three_seeds(make_cfg):
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["experiment=ablations"], return_hydra_config=True)
        quick = compose("config", overrides=["experiment=quick"])
    assert str(cfg.hydra.mode) == "RunMode.MULTIRUN"
    assert dict(cfg.hydra.sweeper.params) == {"ablation": "none,no_corr,random_lstm",
                                              "seed": "0,1,2"}
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher") and cfg.threads == 1
    assert cfg.schedule == quick.schedule and cfg.schedule_name == "quick"
