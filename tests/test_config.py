"""The config tree: every group composes, the paper's numbers are where the paper puts them,
and bad values are refused with one line naming the key, the value and what is allowed."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra.errors import ConfigCompositionException
from hydra.utils import instantiate
from omegaconf import OmegaConf

from cogmap.commands.train import main as train_main
from cogmap.commands.validate import CONF_DIR, validate
from cogmap.errors import CogmapError
from cogmap.runs.identity import check_same_run, first_difference, result_config
from cogmap.sim import Room, random_destination_walk
from cogmap.config.schema import register_schemas
from cogmap.runs.trusted import trust_config_dirs
from tests.conftest import CONF, run_command

RESEARCH = Path(CONF).parent / "examples" / "research" / "conf"   # the research options


def test_the_room_config_builds_the_paper_room_and_its_data(make_cfg):
    # conf/room/paper.yaml names the dataclass and restates nothing: same room, same frames
    def data(room):
        pos, motions = random_destination_walk(room, np.random.default_rng(5), 3, 20)
        bump, _ = random_destination_walk(room, np.random.default_rng(5), 3, 20, start="bump")
        return [pos, motions, bump, room.vision(pos[0]), room.hearing(pos[0]),
                room.touch(bump[0]), room.external_map(pos[0])]

    room = instantiate(make_cfg().room)
    assert room == Room()
    for got, want in zip(data(room), data(Room())):
        np.testing.assert_array_equal(got, want)   # exact: same process, same computation twice


def test_the_large_room_config(make_cfg):
    room = instantiate(make_cfg("room=large").room)
    assert room.half_size == 15.0
    assert room.corners == ((-15.0, 15.0), (15.0, 15.0), (-15.0, -15.0), (15.0, -15.0))
    assert room.sound_sources == ((15.0, 0.0), (0.0, 15.0), (-15.0, 0.0), (0.0, -15.0))
    assert len(room.bumps) == 16 and min(min(abs(x), abs(y)) for x, y in room.bumps) == 10.5
    assert room.correspondence_positions == ((7.5, 7.5), (7.5, -7.5), (-7.5, 7.5), (-7.5, -7.5))
    # what large.yaml does not set is the paper's
    same = {f.name for f in dataclasses.fields(Room)} - {
        "half_size", "corners", "sound_sources", "sound_decay", "bumps", "correspondence_positions"}
    assert {k: getattr(room, k) for k in same} == {k: getattr(Room(), k) for k in same}


def test_paper_schedule_and_sizes(make_cfg):
    cfg = make_cfg("experiment=paper")
    assert {k: v.epochs for k, v in cfg.schedule.items()} == {
        "pretrain": 100, "extend_hearing": 300, "extend_touch": 300, "map": 100, "navigate": 100,
        "extend": 300,   # (an extend stage of a modality of one's own)
        "walls": 12}     # (ours: the walls stage, in a room with walls)
    assert (cfg.data.n_train, cfg.data.n_val, cfg.data.steps, cfg.data.batch_size) == (1000, 100, 100, 10)
    assert (cfg.data.n_nav_train, cfg.data.n_nav_val) == (1000, 100)
    assert cfg.model.hidden_size == 128 and cfg.model.feature_size == 64
    assert make_cfg("experiment=paper").stage.module.prob_mask == 0.99
    assert make_cfg("experiment=paper", "stage=map").stage.module.prob_mask == 0.8
    nav = make_cfg("experiment=paper", "stage=navigate").stage
    assert nav.module.steps == 30 and nav.epochs == 100 and nav.module.lr == 0.001


def test_final_figures_read_a_test_split_of_their_own_and_validation_only_monitors(make_cfg):
    for experiment in ("quick", "paper"):
        cfg = make_cfg(f"experiment={experiment}")
        assert cfg.data.n_val == 100 and cfg.data.n_nav_val == 100
        assert cfg.data.n_test == 400 and cfg.data.n_nav_test >= 1000
        touch = make_cfg(f"experiment={experiment}", "stage=extend", "modality=touch")
        assert touch.modalities.touch.datamodule.n_test == 400
        nav = make_cfg(f"experiment={experiment}", "stage=navigate").stage
        assert nav.datamodule.n_test == cfg.data.n_nav_test and nav.reference.n_test == 400
        assert make_cfg(f"experiment={experiment}", "stage=map").stage.reference.n_test == 400


def test_hearing_and_touch_encode_every_frame_and_the_paper_experiment_vision_too(make_cfg):
    """Batch norm over every frame, as the paper computes it, where it is cheap (hearing, touch)
    or asked for (experiment=paper); kept vision frames only by default (8x faster)."""
    for modality in ("hearing", "touch"):
        assert make_cfg("stage=extend", f"modality={modality}").stage.module.encode_all is True
    assert make_cfg("stage=pretrain").stage.module.encode_all is False
    assert make_cfg("stage=pretrain", "experiment=paper").stage.module.encode_all is True
    assert make_cfg("stage=pretrain", "modalities.vision.encode_all=true").stage.module.encode_all is True


def test_extend_takes_its_modalitys_schedule(make_cfg):
    """Hearing and touch are separate pipeline stages with their own schedules (quick: hearing
    is learnt in a few epochs, touch needs more); an override of one leaves the other alone."""
    def stage(modality, *overrides):
        cfg = make_cfg("experiment=quick", "stage=extend", f"modality={modality}", *overrides)
        return cfg.stage.epochs, cfg.stage.module.lr, cfg.stage.module.lr_schedule
    quick = make_cfg("experiment=quick").schedule
    hearing, touch = stage("hearing"), stage("touch")
    assert hearing == tuple(quick.extend_hearing[k] for k in ("epochs", "lr", "lr_schedule"))
    assert touch == tuple(quick.extend_touch[k] for k in ("epochs", "lr", "lr_schedule"))
    assert hearing[0] < touch[0]
    assert stage("touch", "schedule.extend_touch.lr=0.5")[1] == 0.5
    assert stage("hearing", "schedule.extend_touch.lr=0.5") == hearing
    touch = make_cfg("experiment=quick", "stage=extend", "modality=touch")
    assert touch.modalities.touch.datamodule.n_train == touch.schedule.extend_touch.n_train == 1000


def test_documented_trainer_and_motion_generator_choices_pass_validation(make_cfg):
    """What conf/trainer/gpu.yaml documents (the second GPU), and a Gen^m other than the
    method's (conf/model/motion_generator/, without a list of known classes to edit)."""
    validate(make_cfg("trainer=gpu", "trainer.devices=[1]"))
    validate(make_cfg("trainer=gpu", "trainer.devices=auto"))
    cfg = make_cfg("stage=map", "model/motion_generator=soft_argmax")
    validate(cfg)
    assert cfg.model.net.motion_generator._target_ == "cogmap.models.SoftArgmaxMotionGenerator"
    # a research option, from its own config directory (examples/research/), whose typed nodes
    # are registered as the command line registers a search path's
    register_schemas(RESEARCH)
    cfg = make_cfg("stage=map", f"hydra.searchpath=[file://{RESEARCH}]",
                   "model/motion_generator=displacement")
    validate(cfg)
    assert cfg.model.net.motion_generator._target_ == "cogmap.models.DisplacementMotionGenerator"


@pytest.mark.parametrize("overrides, message", [
    (["stage.module.prob_mask=1.5"], "stage.module.prob_mask=1.5: must be a number in [0, 1]"),
    (["stage=map", "+model.net.motion_generator.hidden_sise=3"],
     "model.net.motion_generator.hidden_sise: not an argument of "
     "cogmap.models.KeypointMotionGenerator; did you mean model.net.motion_generator.hidden_size?"),
    (["schedule.pretrain.epochs=-1"], "schedule.pretrain.epochs=-1: must be an integer >= 0"),
    (["schedule.pretrain.lr=2"], "schedule.pretrain.lr=2: must be a number in (0, 1]"),
    (["model.net.motion_generator._target_=cogmap.models.Nowhere"],
     "model.net.motion_generator._target_=cogmap.models.Nowhere: not an importable torch module "
     "class (e.g. cogmap.models.MotionGenerator)"),
    (["model.net.motion_generator._target_=numpy.ndarray"],
     "model.net.motion_generator._target_=numpy.ndarray: not an importable torch module class "
     "(e.g. cogmap.models.MotionGenerator)"),
    (["trainer.devices=[]"], "trainer.devices=[]: must be a count >= 1, a list of device indices "
                             "such as [1], or auto"),
    (["data.batch_size=0"], "data.batch_size=0: must be an integer >= 1"),
    (["seed=null"], "seed=None: must be an integer >= 0"),
    (["stage=extend", "modality=vision"], "modality=vision: stage=extend takes modality hearing or touch"),
    (["stage=map", "modality=touch"], "modality=touch: stage=map takes modality map"),
    (["stage.module.lr=0"], "stage.module.lr=0: must be a number in (0, 1]"),
    (["modalities.vision.encode_all=yes"], "modalities.vision.encode_all='yes': must be true or false"),
    (["stage=extend", "modality=touch", "modalities.touch.encoder.in_size=15"],
     "modalities.touch.encoder does not take what modalities.touch.sense gives: frames of shape (16,)"),
    (["stage=extend", "modality=touch", "modalities.touch.decoder.out_size=15"],
     "modalities.touch.decoder gives frames of shape (15,); modalities.touch.sense gives (16,)"),
    (["~modalities.hearing.sense"], "modalities.hearing: sense missing (each modality declares "
                                    "sense, learnt_by, encoder, decoder, datamodule; conf/modalities/)"),
    (["modalities.touch.learnt_by=pretrain"],
     "modalities: vision and touch are both learnt by pretrain; one modality is (its summary key is `pretrain`)"),
    (["stage=extend", "modalities=[vision,map]"],
     "stage=extend: none of this run's modalities is learnt by it (their learnt_by, conf/modalities/)"),
    (["stage=navigate", "diagnostic.goal_source=touch"],
     "diagnostic.goal_source=touch: must be one of map, vision"),
    (["mask.map=1.2", "stage=map"], "mask.map=1.2: must be a number in [0, 1]"),
    (["method.train_masks=[0.0,1.5]"], "method.train_masks=1.5: must be a number in [0, 1]"),
    (["method.train_masks=[0.0,0.99]", "method.mask_stretch=0.5"],
     "stage.module.mask_stretch=0.5: 0 (one rate a sequence) or a mean stretch of at least one step"),
    (["stage=navigate", "method.goal_settle_steps=-3"],
     "method.goal_settle_steps=-3: must be an integer >= 0"),
    (["stage=navigate", "method.start_feed_steps=0"],
     "method.start_feed_steps=0: must be an integer >= 1"),
    (["room.half_size=0"], "room.half_size=0: must be a number > 0"),
    (["room=large", "room.corners=[[-10,10],[10,10],[-10,-10],[10,-10]]"],
     "room.corners=[[-10, 10], [10, 10], [-10, -10], [10, -10]]: must be the room's four corners "
     "(+-15, +-15), each once; leave it unset for (-h, h), (h, h), (-h, -h), (h, -h)"),
    (["room.bumps=[[9,9],[9,11]]"], "room.bumps: [9, 11] is outside the room (|x|, |y| <= half_size = 10)"),
    (["room.sound_sources=[[0,10.5]]"],
     "room.sound_sources: [0, 10.5] is outside the room (|x|, |y| <= half_size = 10)"),
    (["room.correspondence_positions=[5,5]"],
     "room.correspondence_positions=[5, 5]: must be a list of [x, y] points"),
    (["+room.doors=2"], "room.doors: not a field of the room; did you mean room.corners?"),
    (["+room.inner_wall=[]"], "room.inner_wall: not a field of the room; did you mean "
                              "room.inner_walls?"),
])
def test_bad_values_are_refused(make_cfg, overrides, message):
    with pytest.raises(CogmapError) as err:
        validate(make_cfg(*overrides))
    assert str(err.value) == message


METHODS = sorted(p.stem for p in (Path(CONF) / "method").glob("*.yaml"))


GROUPS_ON_DISK = sorted(str(d.relative_to(CONF)) for d in Path(CONF).rglob("*")   # model/motion_generator too
                        if d.is_dir() and d.relative_to(CONF).parts[0] != "hydra"
                        and any(d.glob("*.yaml")))


@pytest.mark.slow   # about 50 configs composed and validated: the quick loop composes the default's
@pytest.mark.parametrize("group", GROUPS_ON_DISK)
def test_every_file_of_every_config_group_composes_and_validates(make_cfg, group):
    """Each option a user can name (every file of the group), on the default stage, is valid
    as it ships; a modality file beside vision, the modality every run needs."""
    options = sorted(p.stem for p in (Path(CONF) / group).glob("*.yaml"))
    assert options
    for option in options:
        chosen = f"[{','.join(dict.fromkeys(['vision', option]))}]" if group == "modalities" \
            else option
        validate(make_cfg(f"{group}={chosen}"))


@pytest.mark.slow   # options of two groups together: the quick loop composes a few
def test_every_group_option_composes(make_cfg):
    """Options that meet: each ablation and each diagnostic on the stages that read it, each
    method on each schedule. (Each option on the default stage, method and smoke schedule is
    test_every_file_of_every_config_group_composes_and_validates's.)"""
    for stage in ["extend", "map", "navigate"]:
        for ablation in ["none", "no_corr", "random_lstm"]:
            validate(make_cfg(f"stage={stage}", f"ablation={ablation}"))
    for experiment in ["paper", "quick"]:
        for method in METHODS:
            if method != "cogmap":
                validate(make_cfg(f"experiment={experiment}", f"method={method}"))
    validate(make_cfg("stage=pretrain_joint"))
    for pretraining in ["sequential", "joint"]:
        assert list(make_cfg(f"pretraining={pretraining}").pipeline[-1]) == \
            ["navigate", "navigate", "navigation"]
    for diagnostic in sorted(p.stem for p in (Path(CONF) / "diagnostic").glob("*.yaml")):
        for stage in ["map", "navigate"]:
            validate(make_cfg(f"stage={stage}", f"diagnostic={diagnostic}"))


def test_method_paper_is_the_papers_method(make_cfg):
    map_cfg = make_cfg("stage=map", "method=paper")
    nav_cfg = make_cfg("stage=navigate", "method=paper")
    assert map_cfg.model.net.motion_generator._target_ == "cogmap.models.MotionGenerator"
    module = map_cfg.stage.module
    assert (module.diagnostic.motion_source, module.diagnostic.unit_motion,
            module.method.corr_grid, module.method.corr_batch) == ("gen", False, None, None)
    assert nav_cfg.stage.module.diagnostic.goal_source == "map"
    method = nav_cfg.stage.module.method   # the one-step start and goal states of Eq. 5
    assert (method.goal_feed_steps, method.goal_settle_steps, method.start_feed_steps,
            method.start_settle_steps) == (1, 0, 1, 0)


def test_method_cogmap_is_the_default_and_departs_only_where_its_file_says(make_cfg):
    """method=cogmap, the default, changes Gen^m's form (in every stage: one network across
    stages), adds L_pair, L_cons (toward a teacher read from the pairs), L_goal and L_path,
    starts the map walks from a pair, reads the goal from the goal map frame's own state, held
    and run on, and navigation's start from the start's vision frame read the same way; it
    walks by every shipped walk model (in every stage) and pretrains at several mask rates in
    stretches, two maskings pulled together (the extend and map stages keep their one rate); it
    keeps the paper's four pairs and every other value of the paper; in a room with walls it
    teaches the outcome of a motion in a walls stage.
    reckoned_goal is cogmap with the goal dead-reckoned from the nearest pair at the pairs'
    gain instead, on the same map stage."""
    from cogmap.analysis.labels import option_values
    mine, paper = option_values("method", "cogmap"), option_values("method", "paper")
    departures = {k for k in mine if mine[k] != paper.get(k, "<unset>")}
    assert departures == {"name", "model/motion_generator", "pair_weight", "consistency_weight",
                          "consistency_target", "path_weight", "walk_start", "goal_feed_steps",
                          "goal_settle_steps", "goal_weight", "pair_batch", "corr_batch",
                          "start_feed_steps", "start_settle_steps", "walk", "train_masks",
                          "mask_stretch", "align_weight", "learn_walls"}   # (walk: its option)
    reckoned = option_values("method", "reckoned_goal")
    assert {k for k in reckoned if reckoned[k] != mine.get(k)} == {"name", "goal_route",
                                                                   "pair_gain"}
    # the draws of pairs and places only thin out a denser grid: the four pairs are all read
    assert mine["corr_batch"] >= 4 and mine["pair_batch"] >= 4 * 3
    for stage in ["pretrain", "extend", "map", "navigate"]:
        default, theirs_cfg = make_cfg(f"stage={stage}"), make_cfg(f"stage={stage}", "method=paper")
        assert default.method.name == "cogmap"
        assert default.model.net.motion_generator._target_ == \
            "cogmap.models.KeypointMotionGenerator"
        assert default.schedule == theirs_cfg.schedule
        assert default.data.walk._target_ == "cogmap.sim.walk_models.MixedWalk"
        assert theirs_cfg.data.walk._target_ == "cogmap.sim.walk_models.RandomDestinationWalk"
        assert {**default.data, "walk": None} == {**theirs_cfg.data, "walk": None}
        ours = OmegaConf.to_container(default.stage.module, resolve=True)
        theirs = OmegaConf.to_container(theirs_cfg.stage.module, resolve=True)
        # the map and navigate stages take the method whole (its fields' differences: above)
        changed = {k for k in ours if ours[k] != theirs[k]}
        assert changed == {"map": {"method"}, "navigate": {"method"}, "extend": set(),
                           "pretrain": {"train_masks", "mask_stretch", "align_weight"}}[stage]
        if stage in ("map", "navigate"):
            fields = {k: v for k, v in option_values("method", "cogmap").items()
                      if "/" not in k and k != "walk"}   # (the defaults list's entries)
            assert ours["method"] == {**fields, "_target_": "cogmap.method.Method"}
    assert make_cfg("stage=map").stage.module.method.corr_grid is None   # the paper's four pairs
    assert make_cfg("stage=navigate").stage.module.method.goal_route == "held"
    assert make_cfg("stage=navigate",
                    "method=reckoned_goal").stage.module.method.goal_route == "from_pair"
    assert make_cfg("stage=navigate", "method=paper").stage.module.method.goal_settle_steps == 0
    dense = make_cfg("stage=map", "method=dense_pairs").stage.module.method
    assert (dense.corr_grid, dense.corr_batch) == (20, 100)   # 400 places, 100 a step


def test_the_default_pretrains_at_several_mask_rates_and_validates_at_its_one(make_cfg):
    """The pretrain stage's training masks are the default method's (rates in stretches, two
    maskings pulled together); validation, the figures and the extend stage keep mask.pretrain;
    a walk given on the command line is the run's, over the method's."""
    module = make_cfg("stage=pretrain").stage.module   # (config values as written: exact)
    assert list(module.train_masks) == [0.0, 0.5, 0.9, 0.99] and module.prob_mask == 0.99
    assert module.mask_stretch > 1 and module.align_weight > 0
    extend = make_cfg("stage=extend").stage.module
    assert extend.train_masks is None and extend.align_weight is None and extend.prob_mask == 0.99
    assert make_cfg("stage=map").data.walk == make_cfg("stage=pretrain").data.walk
    assert make_cfg("walk=random_destination").data.walk._target_ == \
        "cogmap.sim.walk_models.RandomDestinationWalk"


@pytest.mark.slow   # every method on every schedule
def test_any_method_runs_on_any_schedule(make_cfg):
    for experiment in ["smoke", "quick", "paper"]:
        for method in METHODS:
            cfg = make_cfg(f"experiment={experiment}", f"method={method}", "stage=map")
            assert cfg.method.name == method and cfg.schedule_name == experiment
            assert cfg.schedule == make_cfg(f"experiment={experiment}", "stage=map").schedule


def test_a_probe_is_one_override_and_changes_only_what_it_names(make_cfg):
    base = OmegaConf.to_container(make_cfg("stage=map").stage.module, resolve=True)
    walk = OmegaConf.to_container(make_cfg("stage=map", "diagnostic=walk_motion").stage.module,
                                  resolve=True)
    # (and measures how the motions were learnt, which the default does not: more figures)
    assert {k for k in base if base[k] != walk[k]} == {"diagnostic"}
    base, walk = base["diagnostic"], walk["diagnostic"]
    assert {k for k in base if base[k] != walk[k]} == {"name", "motion_source", "map_diagnostics"}
    assert walk["motion_source"] == "walk" and walk["map_diagnostics"] and not base["map_diagnostics"]
    vision_goal = make_cfg("stage=navigate", "diagnostic=vision_goal").stage.module
    assert vision_goal.diagnostic.goal_source == "vision"


def run_cli(*args, cwd):
    return run_command(train_main, *args, cwd=cwd)


@pytest.mark.slow
def test_cli_error_is_one_line(tmp_path):
    # in a fresh interpreter, as from a shell: nothing else reaches stderr (no library warning)
    result = subprocess.run([sys.executable, "-m", "cogmap.commands.train", "experiment=smoke",
                             "stage.module.prob_mask=1.5", f"hydra.run.dir={tmp_path / 'run'}"],
                            capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if line.strip()]
    assert errors == ["cogmap: error: stage.module.prob_mask=1.5: must be a number in [0, 1]"]
    assert not (tmp_path / "data").exists()  # refused before any work


def test_cli_refuses_a_room_with_a_bump_outside_in_one_line(tmp_path):
    # The room's own checks (cogmap.sim.Room) reach the user as one line too
    result = run_cli("experiment=smoke", "room.bumps=[[0,12]]", f"hydra.run.dir={tmp_path / 'run'}",
                     cwd=tmp_path)
    assert result.returncode == 2
    assert [line for line in result.stderr.splitlines() if line.strip()] == [
        "cogmap: error: room.bumps: [0, 12] is outside the room (|x|, |y| <= half_size = 10)"]


@pytest.mark.parametrize("override", ["trainer.deterministic=3", "trainer.precision=12"])
def test_the_trainer_node_is_typed_by_lightnings_signature(make_cfg, override):
    """What lightning.Trainer's argument types refuse and no OmegaConf type can say (a choice of
    values) is refused before anything is built, in one line naming the key and the argument
    (its list of types is Lightning's, not checked)."""
    key, _, value = override.partition("=")
    with pytest.raises(CogmapError) as err:
        validate(make_cfg(override))
    message = str(err.value)
    assert message.startswith(f"{key}=") and value in message.split(":")[0]
    assert message.endswith(f"(Trainer's {key.removeprefix('trainer.')})") and "\n" not in message


def assert_refused_in_one_line(tmp_path, override: str, message: str) -> None:
    """cogmap-train on the smoke schedule with `override` exits 2 saying `message`, one line."""
    result = run_cli("experiment=smoke", override, f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert result.returncode == 2
    assert [line for line in result.stderr.splitlines() if line.strip()] == [
        f"cogmap: error: {message}"]


@pytest.mark.slow   # each refusal through the command line's whole start
def test_the_data_node_is_typed_when_composed_and_refused_in_one_line(make_cfg, tmp_path):
    """`data` builds on its schema (cogmap/data/config.py): OmegaConf refuses a value of the
    wrong type as Hydra composes, and the command line says so in one line before that."""
    with pytest.raises(ConfigCompositionException):
        make_cfg("data.n_train=abc")
    assert make_cfg("data.n_train=7").data.n_train == 7
    for override, message in [
            ("data.n_train=abc", "data.n_train='abc': must be an integer (DataConfig's n_train)"),
            ("data.steps=2.5", "data.steps=2.5: must be an integer (DataConfig's steps)"),
            ("data.n_test=null", "data.n_test=None: must be an integer (DataConfig's n_test)"),
            ("~data.batch_size", "~data.batch_size: DataConfig needs its batch_size; set it "
                                 "instead (data.batch_size=...)"),
            ("data.n_val=1", "data.n_val=1: must be an integer >= 2")]:
        assert_refused_in_one_line(tmp_path, override, message)
    assert not (tmp_path / "run" / "checkpoints").exists()


@pytest.mark.slow   # each refusal through the command line's whole start
def test_the_schedule_entries_are_typed_when_composed_and_refused_in_one_line(make_cfg, tmp_path):
    """Each `schedule` entry builds on ScheduleEntry (cogmap/config/schedule.py): a value of the wrong
    type is refused as Hydra composes, a bad range when the config is checked, each in one line;
    and a saved run whose entries predate a field at its schema default still resumes."""
    with pytest.raises(ConfigCompositionException):
        make_cfg("schedule.map.epochs=abc")
    cfg = make_cfg("schedule.map.epochs=7")
    assert cfg.schedule.map.epochs == 7 and cfg.schedule.map.lr_schedule == "constant"
    with pytest.raises(CogmapError, match=r"^schedule.map.lr=-1: must be a number in \(0, 1\]$"):
        validate(make_cfg("schedule.map.lr=-1"))   # another stage's entry is checked too
    for override, message in [
            ("schedule.pretrain.epochs=abc",
             "schedule.pretrain.epochs='abc': must be an integer (ScheduleEntry's epochs)"),
            ("schedule.pretrain.lr_schedule=linear",
             "schedule.pretrain.lr_schedule='linear': must be one of constant, cosine"),
            ("~schedule.pretrain.lr", "~schedule.pretrain.lr: ScheduleEntry needs its lr; set it "
                                      "instead (schedule.pretrain.lr=...)"),
            ("schedule.pretrain.n_train=0", "schedule.pretrain.n_train=0: must be an integer >= 1")]:
        assert_refused_in_one_line(tmp_path, override, message)
    saved = result_config(make_cfg())
    for entry in saved["schedule"].values():   # saved before lr_schedule was a field
        if entry["lr_schedule"] == "constant":
            del entry["lr_schedule"]
    assert first_difference(saved, result_config(make_cfg())) is None
    assert first_difference(saved, result_config(make_cfg("schedule.map.lr_schedule=cosine"))) == (
        "schedule.map.lr_schedule", "<unset>", "cosine")


@pytest.mark.slow   # a score of compositions, each checked whole
def test_the_stage_network_and_trainer_nodes_are_typed_by_their_classes_when_composed(
        make_cfg, tmp_path):
    """The nodes a config file types by its class (`/schema@<node>: <class>`, cogmap/config/schema.py)
    build on a structured config made from the constructor's signature: every argument at the
    constructor's default unless set, a value of the wrong type or an argument the class does
    not take refused as Hydra composes, in one line on the command line; and a run saved before
    the nodes were typed (without those defaults) is still the same run."""
    from cogmap.commands.override_keys import check_override_keys
    cfg = make_cfg("stage=map")
    for key, cls in [("stage.module", "MapStage"), ("model.net", "CogMap"),
                     ("model.net.lstm", "SharedLSTM"), ("modalities.vision.encoder", "ConvEncoder"),
                     ("modalities.touch.decoder", "MLPDecoder"), ("trainer", "Trainer"),
                     ("callbacks.best", "ModelCheckpoint"),
                     ("modalities.map.datamodule", "MapDataModule"),
                     ("model.net.motion_generator", "KeypointMotionGenerator"),   # the method's
                     ("stage.reference", "SequenceDataModule"), ("logger", "TensorBoardLogger")]:
        node = OmegaConf.select(cfg, key)
        assert OmegaConf.get_type(node).__name__ == f"{cls}Config"
        assert node._target_.rpartition(".")[2] == cls
    assert cfg.modalities.vision.encoder.channels_last is True   # ConvEncoder's default
    assert cfg.modalities.map.datamodule.start == "uniform"   # its base's, through **kwargs
    assert "steps" not in cfg.modalities.map.datamodule       # given when it is built
    assert cfg.trainer.gradient_clip_val is None          # a Trainer argument set without +
    assert make_cfg("trainer.gradient_clip_val=0.5").trainer.gradient_clip_val == 0.5
    assert cfg.modalities.vision.encoder.fc == [64, 64]   # a list of integers, interpolated
    assert cfg.modalities.vision.datamodule.modality is None     # given when built, unless set:
    assert cfg.stage.reference.modality == "vision"              # the held-out walks name theirs
    assert cfg.logger.flush_secs == 120   # its writer's argument, through the logger's **kwargs
    joint = make_cfg("stage=pretrain_joint").stage.datamodule    # its parts given when built
    assert OmegaConf.get_type(joint).__name__ == "JointDataModuleConfig" and list(joint) == ["_target_"]
    assert OmegaConf.select(make_cfg("stage=map", "method=paper"),
                            "model.net.motion_generator._target_") == "cogmap.models.MotionGenerator"
    for override, message in [
            ("stage.module.prob_mask=abc", "stage.module.prob_mask='abc': must be a number "
                                           "(MapStage's prob_mask)"),
            ("+stage.module.prob_mak=0.5", "stage.module.prob_mak: not an argument of "
             "cogmap.stages.MapStage; did you mean stage.module.prob_mask?"),
            ("+method.walk_far=true", "method.walk_far: not an argument of "
             "cogmap.method.Method; did you mean method.walk_start?"),
            ("model.net.lstm.hidden_size=1.5", "model.net.lstm.hidden_size=1.5: must be an integer "
                                               "(SharedLSTM's hidden_size)"),
            ("modalities.vision.encoder.fc=[64,x]", "modalities.vision.encoder.fc=[64, 'x']: must "
                                                    "be a list of integers (ConvEncoder's fc)"),
            ("trainer.max_epochs=abc", "trainer.max_epochs='abc': must be an integer or null "
                                       "(Trainer's max_epochs)"),
            ("+trainer.gradient_clip_vall=1", "trainer.gradient_clip_vall: not an argument of "
             "lightning.Trainer; did you mean trainer.gradient_clip_val?"),
            ("callbacks.best.save_top_k=x", "callbacks.best.save_top_k='x': must be an integer "
                                            "(ModelCheckpoint's save_top_k)"),
            ("model.net.motion_generator.lr_scale=x", "model.net.motion_generator.lr_scale='x': "
             "must be a number (KeypointMotionGenerator's lr_scale)"),
            ("stage.reference.n_test=x", "stage.reference.n_test='x': must be an integer "
                                         "(SequenceDataModule's n_test)"),
            ("logger.flush_secs=x", "logger.flush_secs='x': must be an integer "
                                    "(TensorBoardLogger's flush_secs)"),
            ("+logger.flush_sec=3", "logger.flush_sec: not an argument of "
             "lightning.pytorch.loggers.TensorBoardLogger; did you mean logger.flush_secs?")]:
        with pytest.raises(CogmapError) as err:
            check_override_keys(["stage=map", override], CONF)
        assert str(err.value) == message
        if override.startswith("+"):   # Hydra adds it (an added key opens the node): the check
            with pytest.raises(CogmapError, match=f"^{message.split(';')[0]}"):
                validate(make_cfg("stage=map", override))
        else:
            with pytest.raises(ConfigCompositionException):
                make_cfg("stage=map", override)
    assert make_cfg("logger.flush_secs=30").logger.flush_secs == 30
    # a `_target_` set by hand is typed by its class when the config is checked
    with pytest.raises(CogmapError, match=r"^model.net.motion_generator.frame_shape: not an "
                                          r"argument of cogmap.models.MotionGenerator"):
        validate(make_cfg("stage=map", "model.net.motion_generator._target_="
                                       "cogmap.models.MotionGenerator"))
    assert_refused_in_one_line(tmp_path, "stage.module.prob_mask=abc",
                               "stage.module.prob_mask='abc': must be a number "
                               "(PredictionStage's prob_mask)")
    saved = result_config(cfg)   # as a run saved it before: the defaults it did not set absent
    for node, keys in [(saved["trainer"], ["gradient_clip_val", "max_steps", "barebones"]),
                       (saved["model"]["net"]["encoders"]["vision"], ["channels_last"]),
                       (saved["model"]["net"]["motion_generator"], ["stamp_size", "lr_scale"]),
                       (saved["modalities"]["vision"]["datamodule"], ["modality", "sense"])]:
        for key in keys:
            del node[key]
    assert first_difference(saved, result_config(cfg)) is None
    # ... and the method named its Gen^m's class (cogmap's then: the learnt soft-argmax), which
    # the model's Gen^m option now gives
    soft = make_cfg("stage=map", "model/motion_generator=soft_argmax")
    earlier = result_config(soft)
    del earlier["model"]["net"]["motion_generator"]["channels"]
    earlier["method"]["motion_generator"] = "cogmap.models.SoftArgmaxMotionGenerator"
    saved_file = tmp_path / "saved_run.yaml"
    OmegaConf.save(OmegaConf.create(earlier), saved_file)
    check_same_run(saved_file, soft, "run")
    with pytest.raises(CogmapError, match="model.net.motion_generator._target_ is "
                                          "'cogmap.models.SoftArgmaxMotionGenerator' there"):
        check_same_run(saved_file, cfg, "run")   # the default's Gen^m is another now
    with pytest.raises(CogmapError, match="model.net.motion_generator._target_ is "
                                          "'cogmap.models.SoftArgmaxMotionGenerator' there"):
        check_same_run(saved_file, make_cfg("stage=map", "model/motion_generator=recurrent"), "run")
    assert first_difference(saved, result_config(make_cfg("stage=map", "trainer.max_steps=5"))) \
        == ("trainer.max_steps", "<unset>", 5)


def test_cli_refuses_an_unknown_map_motion_source_in_one_line(tmp_path):
    result = run_cli("experiment=smoke", "stage=map", "diagnostic.motion_source=robot",
                     f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert result.returncode == 2
    assert [line for line in result.stderr.splitlines() if line.strip()] == [
        "cogmap: error: diagnostic.motion_source=robot: must be one of gen, zero, walk"]


def test_cli_error_raised_inside_a_stage_constructor_is_one_line(tmp_path):
    # Hydra wraps what a constructor raises; the user still gets the one line
    result = run_cli("experiment=smoke", "stage.module.trainable=[lstm,wings]",
                     f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(
        "cogmap: error: stage.module.trainable: unknown part 'wings'")


@pytest.mark.parametrize("arg, message", [
    ("modalities=[vision,smell]", "modalities=[vision,smell]: unknown modalities smell; choose from "
     "hearing, map, touch, vision"),
    ("stage=fly", "stage=fly: unknown stage; choose one of extend, map, navigate, pretrain, "
     "pretrain_joint, walls"),
    ("ablation=nope", "ablation=nope: unknown ablation; choose one of no_corr, none, random_lstm"),
    ("diagnostic=magic", "diagnostic=magic: unknown diagnostic; choose one of none, "
     "vision_goal, walk_motion"),
    ("method=magic", "method=magic: unknown method; choose one of cogmap, dense_pairs, paper, reckoned_goal"),
    ("experiment=targets", "experiment=targets: unknown experiment; choose one of ablations, "
     "paper, quick, smoke"),
])
def test_cli_unknown_group_option_is_one_line(tmp_path, arg, message):
    result = run_cli(arg, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"cogmap: error: {message}"]


@pytest.mark.parametrize("arg, message", [
    ("shedule.map.epochs=3", "shedule.map.epochs=3: the config has no key shedule.map.epochs; "
                             "did you mean schedule.map.epochs? (+shedule.map.epochs=3 would add it)"),
    ("methd=paper", "methd=paper: the config has no key methd; did you mean method? "
                    "(+methd=paper would add it)"),
    ("~modalities.hearing.sens", "~modalities.hearing.sens: the config has no key "
                                 "modalities.hearing.sens; did you mean modalities.hearing.sense?"),
    ("method.corr_gird=4", "method.corr_gird=4: the config has no key "
                           "method.corr_gird; did you mean method.corr_grid? "
                           "(+method.corr_gird=4 would add it)"),
    ("+trainer.gradient_clip_vall=1", "trainer.gradient_clip_vall: not an argument of "
                                      "lightning.Trainer; did you mean trainer.gradient_clip_val?"),
])
def test_cli_unknown_key_is_one_line_naming_the_closest(tmp_path, arg, message):
    extra = ["stage=map"] if "corr" in arg else []   # a key of the map stage's, misspelt
    result = run_cli("experiment=smoke", *extra, arg, f"hydra.run.dir={tmp_path / 'run'}",
                     cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"cogmap: error: {message}"]


def test_a_trainer_argument_of_ones_own_is_refused_before_the_run_directory_records_it(
        tmp_path, data_dir):
    from tests.conftest import run_smoke_pipeline
    run = tmp_path / "run"
    with pytest.raises(CogmapError, match=r"^trainer.foo: not an argument of lightning.Trainer"):
        run_smoke_pipeline(run, data_dir, "+trainer.foo=1")
    assert not (run / "run_config.yaml").exists()   # so the corrected command is not refused


def test_long_sweep_job_names_are_shortened_but_distinct():
    from cogmap.commands.validate import DIRNAME_MAX, short_dirname
    assert short_dirname("ablation=none,seed=0") == "ablation=none,seed=0"
    a, b = "x=1," * 60 + "seed=0", "x=1," * 60 + "seed=1"
    assert len(short_dirname(a)) == DIRNAME_MAX and short_dirname(a) != short_dirname(b)
    assert short_dirname(a).startswith("x=1,x=1")


@pytest.mark.slow   # many compositions, each labelled
def test_a_run_is_labelled_with_its_method_any_key_changed_by_hand_and_any_probe(
        make_cfg, tmp_path, monkeypatch):
    """Reports compare runs method by method: a method key set by hand, or a probe, shows in the
    label, so that such a run never reads as the method itself."""
    from cogmap.analysis.rundir import Run
    from cogmap.analysis.labels import method_label

    def label(*overrides):
        return method_label(make_cfg("stage=navigate", *overrides))

    assert label() == "cogmap"
    assert label("method=paper") == "paper"
    assert label("method=paper", "method.goal_settle_steps=30") == "paper+goal_settle_steps=30"
    assert label("method.corr_grid=3") == "cogmap+corr_grid=3"
    assert label("method=paper", "diagnostic=walk_motion") == "paper+walk_motion"
    assert label("diagnostic.goal_source=vision") == "cogmap+goal_source=vision"
    assert label("pretraining=joint", "method=paper") == "paper+joint_pretraining"
    assert label("model/motion_generator=soft_argmax") == "cogmap+motion_generator=soft_argmax"
    assert label("method=paper", "model/motion_generator=soft_argmax") == \
        "paper+motion_generator=soft_argmax"
    register_schemas(RESEARCH)
    monkeypatch.setattr("cogmap.runs.trusted._user_dirs", [])   # (this test's alone)
    trust_config_dirs([RESEARCH])   # as a run's report trusts the run's own search path
    assert label("method=paper", f"hydra.searchpath=[file://{RESEARCH}]",
                 "model/motion_generator=centred_soft_argmax") == \
        "paper+motion_generator=centred_soft_argmax"   # one class, two options
    assert label("method=dense_pairs") == "dense_pairs"   # its own Gen^m (conf/method/)
    assert method_label(OmegaConf.create({"seed": 0})) == "paper"  # runs made before methods
    (tmp_path / ".hydra").mkdir()
    OmegaConf.save(make_cfg("stage=navigate", "method=paper", "method.corr_grid=6"),
                   tmp_path / ".hydra" / "config.yaml")
    assert Run(tmp_path).method == "paper+corr_grid=6"


def test_the_method_is_one_typed_object_the_paper_at_its_defaults(make_cfg, tmp_path):
    """method=paper is cogmap.method.Method as it stands; every stage reads its choices from
    the method node; a field the method does not have, or a value of the wrong type, is one
    line."""
    import dataclasses

    from cogmap.method import Method
    from cogmap.commands.train import main as train_main
    from tests.conftest import run_command

    paper = OmegaConf.to_container(make_cfg("stage=map", "method=paper").method, resolve=True)
    assert {k: v for k, v in paper.items() if k != "_target_"} == dataclasses.asdict(Method())
    for stage in ("map", "navigate"):
        text = (CONF_DIR / "stage" / f"{stage}.yaml").read_text()
        assert "oc.select:method" not in text   # no fallback: the method says it
    for override, said in (("method.pair_wieght=1", "the config has no key method.pair_wieght"),
                           ("method.goal_feed_steps=two", "method.goal_feed_steps")):
        result = run_command(train_main, "stage=map", override, cwd=tmp_path)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert result.returncode == 2 and len(lines) == 1 and said in lines[0], result.stderr
