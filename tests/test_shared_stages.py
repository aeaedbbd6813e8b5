"""Stages shared across the runs of a sweep: trained once, copied to the runs that would train
them identically, and exactly what those runs would have computed."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from omegaconf import open_dict

from cogmap.commands.shared_stages import run_shared, stage_key
from tests.conftest import run_smoke_pipeline

SHARED = ["pretrain", "extend_hearing", "extend_touch"]


@pytest.mark.slow
def test_ablations_share_the_stages_before_map(tmp_path, data_dir, smoke_pipeline, shared_stages):
    """The session's smoke pipeline published its stages to `shared_stages`; an ablation of the
    same seed copies the stages before the map and trains its own map and navigation."""
    # The ablation shares through a copy of what was published so far: other tests (on other
    # workers, at the same time) publish to `shared_stages` too.
    share = tmp_path / "share"
    shutil.copytree(shared_stages, share, ignore=lambda _, names: [n for n in names
                                                                    if n.startswith(".")])

    def published() -> set[str]:
        return {p.name for p in share.iterdir() if not p.name.startswith(".")}

    before = published()
    ablated = run_smoke_pipeline(tmp_path / "no_corr", data_dir, "ablation=no_corr",
                                 "report=false", share=share)
    # it publishes its own map and navigation (the maps, so the navigations, differ) and no
    # other stage: those it copied from the ones the session pipeline published
    assert sorted(name.split("-")[0] for name in published() - before) == ["map", "navigate"]
    for key in SHARED:
        source = Path((tmp_path / "no_corr" / key / "shared_from.txt").read_text().strip())
        assert source.parent == share.resolve() and source.name in before
        assert not (smoke_pipeline / key / "shared_from.txt").exists()
        # and the copy is what the run that trained it computed
        assert ablated[key] == json.loads((smoke_pipeline / key / "metrics.json").read_text())
    assert not (tmp_path / "no_corr" / "map" / "shared_from.txt").exists()
    full_map = json.loads((smoke_pipeline / "map" / "metrics.json").read_text())
    assert any(ablated["map"][k] != full_map[k] for k in ablated["map"].keys() & full_map.keys())
    # the default leaves out the map stage's extra diagnostics (the session's smoke run has them)
    assert "masked_mse_gen_motion" not in ablated["map"] and "motion_r2" in ablated["map"]
    assert "masked_mse_gen_motion" in full_map
    assert not (tmp_path / "no_corr" / "report.md").exists()  # report=false


def test_stage_key_follows_what_changes_the_stage(make_cfg, tmp_path):
    base = make_cfg("stage=map")
    assert stage_key(base) == stage_key(make_cfg("stage=map", stage_dir=tmp_path / "elsewhere"))
    assert stage_key(base) != stage_key(make_cfg("stage=map", "ablation=no_corr"))
    assert stage_key(base) != stage_key(make_cfg("stage=map", "seed=1"))
    assert stage_key(make_cfg("stage=pretrain")) == stage_key(
        make_cfg("stage=pretrain", "ablation=no_corr"))
    # navigation's start is read by the navigate stage alone: a sweep over it shares the map stage
    start = ("method.start_feed_steps=1", "method.start_settle_steps=0")
    assert stage_key(base) == stage_key(make_cfg("stage=map", *start))
    assert stage_key(make_cfg("stage=navigate")) != stage_key(make_cfg("stage=navigate", *start))


def test_the_first_stage_of_a_sweep_makes_the_shared_directory(make_cfg, tmp_path):
    """A sweep starts with no shared directory: its first stage makes it and publishes there,
    and a second run of the same stage copies that instead of training."""
    trained = []

    def train(cfg):
        stage_dir = Path(cfg.paths.stage_dir)
        if not (stage_dir / "metrics.json").exists():
            trained.append(stage_dir.name)
            stage_dir.mkdir(parents=True, exist_ok=True)
            (stage_dir / "metrics.json").write_text(json.dumps({"loss": 0.5}))
        return json.loads((stage_dir / "metrics.json").read_text())

    store = tmp_path / "sweep" / "shared_stages"
    for job in ("first", "second"):
        cfg = make_cfg("stage=pretrain", stage_dir=tmp_path / job / "pretrain")
        with open_dict(cfg):
            cfg.share_stages_dir = str(store)
        assert run_shared(cfg, train) == {"loss": 0.5}
    assert trained == ["pretrain"] and (tmp_path / "second" / "pretrain" / "shared_from.txt").is_file()
    assert [p.name.split("-")[0] for p in store.iterdir() if not p.name.startswith(".")] == ["pretrain"]
