"""Every script under benchmarks/ runs, at its smallest size: the README's speed figures can
always be measured again. Each in a fresh interpreter, as from a shell (the scripts set up the
process's threads and allocator themselves)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT / "benchmarks"


def bench(script: str, *args: str, cwd: Path) -> list[dict]:
    """Run benchmarks/<script> with these arguments; its JSON rows."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, str(BENCHMARKS / script), *args], cwd=cwd, env=env,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]


def test_every_benchmark_script_is_tested():
    tested = {"throughput.py", "datagen.py", "pipeline.py", "machine.py"}
    assert {p.name for p in BENCHMARKS.glob("*.py")} == tested


@pytest.mark.slow
@pytest.mark.parametrize("mode", [[], ["--levers", "--stages", "pretrain,map"],
                                  ["--compile", "--stages", "extend_hearing"]],
                         ids=["stages", "levers", "compile"])
def test_throughput_runs(tmp_path, mode):
    rows = bench("throughput.py", "--smoke", "--threads", "1", *mode, cwd=tmp_path)
    stages = {r["stage"] for r in rows}
    if not mode:
        assert stages == {"pretrain", "extend_hearing", "extend_touch", "map", "navigate"}
        assert all(r["frames_per_s"] > 0 for r in rows)
        assert next(r for r in rows if r["stage"] == "pretrain")["loss_rel_diff"] < 1e-4
    else:
        assert stages == set(mode[-1].split(","))
        assert {r["variant"] for r in rows} >= ({"eager", "compiled"} if "--compile" in mode
                                                else {"all levers on", "channels_last off"})


@pytest.mark.slow
@pytest.mark.parametrize("room", [[], ["--room", "doorway"]], ids=["paper", "doorway"])
def test_datagen_runs(tmp_path, room):
    rows = bench("datagen.py", "--smoke", *room, cwd=tmp_path)
    assert [r["modality"] for r in rows] == ["vision", "hearing", "touch", "map"]
    assert all(r["frames"] == 2 * 4 for r in rows)


@pytest.mark.slow
def test_machine_yardsticks_run(tmp_path):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run([sys.executable, str(BENCHMARKS / "machine.py"), "--smoke"],
                            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "matmul_gflops" in result.stdout and "lstm_step_ms" in result.stdout


@pytest.mark.slow
def test_pipeline_benchmark_runs(tmp_path):
    # (vision and the map alone: an override passed through, and a row for each stage run)
    rows = bench("pipeline.py", "--experiment", "smoke", "--threads", "1", "--fresh-data",
                 "modalities=[vision,map]", cwd=tmp_path)
    total = rows[-1]
    assert total["stage"] == "total" and total["returncode"] == 0 and total["stages_done"] == 3
    assert [r["stage"] for r in rows[:-2]] == ["startup", "pretrain", "map", "navigate", "report"]
