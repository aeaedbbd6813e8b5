"""A config that would not fit the machine is refused before any work, in one line that says
what it would need and what there is."""
from __future__ import annotations

import os

import pytest

from cogmap.commands.pipeline import main as pipeline_main
from cogmap.commands.resources import available_bytes, check_fits, estimate
from cogmap.commands.train import main as train_main
from cogmap.commands.validate import validate
from cogmap.errors import CogmapError
from tests.conftest import run_command

TOO_LARGE = [
    ("data.n_train=100000000", r"stage pretrain would need about 3\.\d TB of memory \(data set "
                               r"3\.\d TB, .*\) and .* is available; lower data\.n_train"),
    ("data.n_train=10000000000", r"would need about 3\d\d\.\d TB .* lower data\.n_train"),
    ("model.hidden_size=1000000", r"would need about \d+\.\d TB .*network \d+\.\d TB.* lower "
                                  r"model\.hidden_size"),
    ("data.steps=100000000", r"would need about .* TB .* lower data\.batch_size, data\.steps"),
    ("room.half_size=1e9", r"room\.half_size=1e\+09: at most 58, or the external map's square"),
]


@pytest.mark.parametrize("override, message", TOO_LARGE, ids=[o for o, _ in TOO_LARGE])
def test_a_stage_that_would_not_fit_is_refused(make_cfg, override, message):
    with pytest.raises(CogmapError, match=message):
        validate(make_cfg(override))


@pytest.mark.parametrize("main", [train_main, pipeline_main], ids=["train", "pipeline"])
def test_the_refusal_is_one_line_before_any_work(tmp_path, main):
    data, run = tmp_path / "data", tmp_path / "run"
    result = run_command(main, "experiment=smoke", "threads=1", "data.n_train=10000000000",
                         f"paths.data_dir={data}", f"hydra.run.dir={run}", cwd=tmp_path)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("cogmap: error: stage pretrain would need "
                                                   "about 341.4 TB of memory"), result.stderr
    assert not data.exists() and not (run / "pretrain").exists() \
        and not (run / "checkpoints").exists() and not (run / "run_config.yaml").exists()


def test_the_line_says_what_is_available(make_cfg):
    with pytest.raises(CogmapError, match=r"would need about \d+\.\d MB of memory \(data set "
                                          r"[\d.]+ MB, network [\d.]+ MB, one batch [\d.]+ MB\) "
                                          r"and 1\.0 MB is available"):
        check_fits(make_cfg(), available=1_000_000)


def test_available_memory_is_what_the_machine_has_free():
    pages = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert 0 < available_bytes() <= pages


@pytest.mark.parametrize("stage", ["pretrain", "extend", "map", "navigate", "pretrain_joint"])
def test_the_papers_stages_are_estimated_as_measured(make_cfg, stage):
    # benchmarks/README.md: the paper-scale pipeline peaks at 2.3 GB, the process included
    # (0.45 GB), the map stage's step alone at 1.4 GB; the estimate stays near that
    cfg = make_cfg("experiment=paper", f"stage={stage}",
                   *(["modality=joint"] if stage == "pretrain_joint" else []))
    parts = estimate(cfg)
    assert 1e7 < sum(parts.values()) < 2.5e9, parts
    if stage == "map":
        assert 1e9 < parts["one batch"] < 2e9
