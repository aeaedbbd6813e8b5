"""Stages shared across the runs of a sweep: trained once, copied to the runs that would train
them identically, and exactly what those runs would have computed."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogmap.shared_stages import stage_key
from tests.conftest import run_smoke_pipeline

SHARED = ["pretrain", "extend_hearing", "extend_touch"]


def pipeline(run: Path, data_dir: Path, share: Path, *overrides: str) -> dict:
    return run_smoke_pipeline(run, data_dir, *overrides, share=share)


@pytest.mark.slow
def test_ablations_share_the_stages_before_map(tmp_path, data_dir, smoke_pipeline):
    share = tmp_path / "shared"
    full = pipeline(tmp_path / "none", data_dir, share)
    ablated = pipeline(tmp_path / "no_corr", data_dir, share, "ablation=no_corr")
    published = sorted(p.name.split("-")[0] for p in share.iterdir() if not p.name.startswith("."))
    # every stage is published once; the two maps (and so the navigations) differ
    assert published == sorted(["pretrain", "extend", "extend", "map", "map", "navigate",
                                "navigate"])
    for key in SHARED:
        assert (tmp_path / "no_corr" / key / "shared_from.txt").is_file()
        assert not (tmp_path / "none" / key / "shared_from.txt").exists()
        assert ablated[key] == full[key]
        # and it is what a run without sharing computes
        assert full[key] == json.loads((smoke_pipeline / key / "metrics.json").read_text())
    assert not (tmp_path / "no_corr" / "map" / "shared_from.txt").exists()
    assert ablated["map"] != full["map"]
    # the default leaves out the map stage's extra diagnostics (the session's smoke run has them)
    assert "masked_mse_gen_motion" not in full["map"] and "motion_r2" in full["map"]


def test_stage_key_follows_what_changes_the_stage(make_cfg, tmp_path):
    base = make_cfg("stage=map")
    assert stage_key(base) == stage_key(make_cfg("stage=map", stage_dir=tmp_path / "elsewhere"))
    assert stage_key(base) != stage_key(make_cfg("stage=map", "ablation=no_corr"))
    assert stage_key(base) != stage_key(make_cfg("stage=map", "seed=1"))
    assert stage_key(make_cfg("stage=pretrain")) == stage_key(
        make_cfg("stage=pretrain", "ablation=no_corr"))
