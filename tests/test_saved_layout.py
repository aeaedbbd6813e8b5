"""A config saved before the stages took the method whole (tests/saved_layouts/: the map and
navigate stages' config.yaml of `cogmap-pipeline experiment=smoke` as cogmap saved them then, the
method's keys flat in stage.module) is the same run now: it resumes, is shared and loads; a
removed option at any value but the one the code now always has keeps it another run."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf

from cogmap.errors import CogmapError
from cogmap.runs.identity import check_same_run, stage_result_free, stage_result_keys
from cogmap.runs.saved_layout import in_todays_layout

SAVED = Path(__file__).parent / "saved_layouts"


# The paper's walks and pretraining, which the default kept until it pretrained on every walk
# model at several mask rates.
PAPER_PRETRAINING = ("walk=random_destination", "method.train_masks=null",
                     "method.mask_stretch=null", "method.align_weight=null")
# The default as the fixtures saved it, in today's options: the paper's pretraining, Gen^m the
# fixed change-argmax, the goal dead-reckoned from a pair, the frame's own state and
# navigation's start read one-step, no L_goal, and the map's 400 goal places (the smoke schedule
# now reads as many as its test walks).
THEN = (*PAPER_PRETRAINING, "method=reckoned_goal", "model/motion_generator=change_argmax", "method.goal_weight=0",
        "method.goal_feed_steps=1", "method.goal_settle_steps=0", "method.start_feed_steps=1",
        "method.start_settle_steps=0", "method.name=cogmap",
        "modalities.map.datamodule.goal_places=400")


def saved(stage: str) -> dict:
    return OmegaConf.to_container(OmegaConf.load(SAVED / f"smoke_{stage}_flat.yaml"))


@pytest.mark.parametrize("stage", ["map", "navigate"])
def test_a_stage_saved_with_the_methods_keys_flat_is_the_same_stage_now(make_cfg, tmp_path,
                                                                       stage):
    cfg = make_cfg(f"stage={stage}", *THEN)
    path = tmp_path / "config.yaml"
    path.write_text(OmegaConf.to_yaml(OmegaConf.create(saved(stage))))
    check_same_run(path, cfg, f"stage {stage}", stage_result_keys(cfg), stage_result_free(cfg))
    # ... and builds the stage today's config builds
    old = in_todays_layout(saved(stage))["stage"]["module"]
    net = instantiate(cfg.model.net)
    then, now = instantiate(old, net=net), instantiate(cfg.stage.module, net=net)
    # (learn_walls, newer than the fixture, says only whether a pipeline has a walls stage)
    then.method.learn_walls = then.hparams["method"]["learn_walls"] = now.method.learn_walls
    assert then.hparams == now.hparams and then.method == now.method
    assert "method" not in saved(stage)["stage"]["module"]   # the fixture is the flat layout


def test_a_map_stage_saved_before_navigations_start_was_a_method_field_is_the_same_stage(
        make_cfg, tmp_path):
    """The start fields are the navigate stage's alone: a map stage saved before they existed
    resumes under any start; a navigate stage saved then started from the one-step state, and
    under another start is another stage."""
    for stage, start, same in [("map", "method.start_feed_steps=2", True),
                               ("navigate", "method.start_feed_steps=1", True),
                               ("navigate", "method.start_feed_steps=2", False)]:
        cfg = make_cfg(f"stage={stage}", *THEN, start)
        path = tmp_path / f"{stage}.yaml"
        path.write_text(OmegaConf.to_yaml(OmegaConf.create(saved(stage))))
        check = lambda: check_same_run(path, cfg, f"stage {stage}", stage_result_keys(cfg),
                                       stage_result_free(cfg))
        if same:
            check()
        else:
            with pytest.raises(CogmapError, match="stage.module.method.start_feed_steps is "
                                                  "'<unset>' there and 2 now"):
                check()


@pytest.mark.parametrize("key, value, message", [
    ("path_weight", 2.0, "stage.module.path_weight is 2.0 there and '<unset>' now"),
    ("corr_scale", 3.0, "stage.module.corr_scale is 3.0 there and '<unset>' now"),
    # the map's own walks at the pairs' gain: not the goal's pair_gain, which cogmap sets
    ("pair_gain", True, "stage.module.pair_gain is True there and '<unset>' now"),
])
def test_a_flat_key_that_says_otherwise_than_its_node_keeps_the_run_another(
        make_cfg, tmp_path, key, value, message):
    cfg = make_cfg("stage=map", *THEN)
    old = saved("map")
    old["stage"]["module"][key] = value
    path = tmp_path / "config.yaml"
    path.write_text(OmegaConf.to_yaml(OmegaConf.create(old)))
    with pytest.raises(CogmapError, match=message):
        check_same_run(path, cfg, "stage map", stage_result_keys(cfg), stage_result_free(cfg))


def test_a_removed_method_option_is_dropped_only_at_the_value_the_code_now_has():
    old = saved("map")
    assert old["method"]["anchored_walks"] == 0.0 and old["method"]["corr_scale"] == 1.0
    assert "anchored_walks" not in in_todays_layout(old)["method"]
    other = copy.deepcopy(old)
    other["method"]["anchored_walks"] = 0.5
    assert in_todays_layout(other)["method"]["anchored_walks"] == 0.5   # another run
    assert old == saved("map")   # the argument is left as it was


def test_a_config_saved_before_walk_models_walked_the_papers_walk(make_cfg, tmp_path):
    """data.walk did not exist: every run saved before it walked to random destinations; a run
    of another walk stays another run."""
    old = saved("map")
    assert "walk" not in old["data"]
    assert in_todays_layout(old)["data"]["walk"] == {
        "_target_": "cogmap.sim.walk_models.RandomDestinationWalk"}
    path = tmp_path / "config.yaml"
    path.write_text(OmegaConf.to_yaml(OmegaConf.create(old)))
    cfg = make_cfg("stage=map", *THEN, "walk=smooth_turning")
    with pytest.raises(CogmapError, match="data.walk._target_ is 'cogmap.sim.walk_models."
                                          "RandomDestinationWalk' there"):
        check_same_run(path, cfg, "stage map", stage_result_keys(cfg), stage_result_free(cfg))


def test_a_run_saved_before_the_extend_entry_resumes_and_an_entry_it_reads_still_counts(
        make_cfg, tmp_path):
    """A schedule entry no step of the run reads (`extend`, where hearing and touch have their
    own; `walls`, in a room without walls) changes none of its results; one that a step reads
    does."""
    from cogmap.runs.identity import result_config, unread_schedule
    cfg = make_cfg()
    assert unread_schedule(cfg) == ("schedule.extend", "schedule.walls")
    assert "schedule.walls" not in unread_schedule(make_cfg("room=doorway"))
    old = result_config(cfg)
    del old["schedule"]["extend"]
    path = tmp_path / "run_config.yaml"
    path.write_text(OmegaConf.to_yaml(OmegaConf.create(old)))
    check_same_run(path, cfg, "run", drop=unread_schedule(cfg))
    changed = make_cfg("schedule.extend_touch.epochs=2")
    with pytest.raises(CogmapError, match="schedule.extend_touch.epochs is 1 there and 2 now"):
        check_same_run(path, changed, "run", drop=unread_schedule(changed))


def test_a_run_saved_with_the_pretraining_masks_as_mask_keys_is_the_same_run_now(make_cfg,
                                                                                 tmp_path):
    """The pretrain stage's rates, stretches and pull were root keys (mask.pretrain_mix,
    mask.pretrain_stretch, mask.pretrain_align); a run saved so reads them as the method's,
    in the run's method and in the copy of it that a stage taking the method whole saved."""
    from cogmap.runs.identity import result_config, unread_schedule

    def saved_then(cfg, mix, stretch, align) -> Path:
        old = result_config(cfg)
        for field in ("train_masks", "mask_stretch", "align_weight"):
            del old["method"][field]
            old["stage"]["module"].get("method", {}).pop(field, None)   # (a stage's copy too)
        old["mask"].update(pretrain_mix=mix, pretrain_stretch=stretch, pretrain_align=align)
        path = tmp_path / "run_config.yaml"
        path.write_text(OmegaConf.to_yaml(OmegaConf.create(old)))
        return path

    default = make_cfg(*PAPER_PRETRAINING)
    check_same_run(saved_then(default, None, None, None), default, "run",
                   drop=unread_schedule(default))
    mixed = make_cfg(*PAPER_PRETRAINING, "method.train_masks=[0.0,0.99]",
                     "method.mask_stretch=25", "method.align_weight=0.1")
    path = saved_then(mixed, [0.0, 0.99], 25, 0.1)
    check_same_run(path, mixed, "run", drop=unread_schedule(mixed))
    with pytest.raises(CogmapError, match=r"train_masks is \[0.0, 0.99\] there and None now"):
        check_same_run(path, default, "run", drop=unread_schedule(default))
    # a stage that takes the method whole (the map stage) saved its copy without the fields
    mixed_map = make_cfg("stage=map", "method.train_masks=[0.0,0.99]",
                         "method.mask_stretch=25", "method.align_weight=0.1")
    assert "train_masks" in mixed_map.stage.module.method
    check_same_run(saved_then(mixed_map, [0.0, 0.99], 25, 0.1), mixed_map, "stage")
