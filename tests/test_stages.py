"""Every stage on experiment=smoke: trains end to end through the real configs, writes its
checkpoint and metrics, hands its weights to the next stage, and leaves frozen parts alone."""
from __future__ import annotations

import copy
import functools
import json
import logging
import re
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from cogmap.commands.train import run_stage, stage_datamodule
from cogmap.commands.validate import validate
from cogmap.errors import CogmapError
from cogmap.measures.probe import fit_probe, flat, split_probe
from cogmap.runs.checkpoints import read_state_dict
from cogmap.sim import Room, senses
from cogmap.stages.network import build_network
from cogmap.stages.prediction import held_out_states
from cogmap.stages.quiet import EVAL_MODE, RANK_ZERO_LOGGERS, TIP
from tests.conftest import (TrainedSteps, WeightsAtTrainStart, callback, paper_network,
                            run_smoke_pipeline, stage_on_smoke_data)

STAGES = ["pretrain", "extend_hearing", "extend_touch", "map", "navigate"]


@pytest.fixture(scope="module")
def pipeline_dir(smoke_pipeline):
    return smoke_pipeline


def weights(path: Path) -> dict[str, torch.Tensor]:
    return read_state_dict(path)[0]


def part(state: dict, prefix: str) -> dict:
    return {k: v for k, v in state.items() if k.startswith(prefix + ".")}


def assert_same(a: dict, b: dict):
    assert a.keys() == b.keys() and a
    for k in a:
        assert torch.equal(a[k], b[k]), f"{k} changed"


@functools.cache
def parameters() -> frozenset[str]:
    """The names of the network's trainable tensors, its parameters, under either method, as
    against its buffers (batch-norm statistics, Gen^m's gain), which change without training."""
    return frozenset(name for net in (paper_network(), paper_network("method=cogmap"),
                                      paper_network("method=dense_pairs"))
                     for name, _ in net.named_parameters())


def assert_changed(a: dict, b: dict):
    """Every parameter of the part moved (it trained): its buffers are not counted."""
    trained = [k for k in a if k in parameters()]
    assert trained, f"no parameters among {list(a)}"
    same = [k for k in trained if torch.equal(a[k], b[k])]
    assert not same, f"{same} did not train"


def test_every_stage_writes_its_outputs(pipeline_dir):
    summary = json.loads((pipeline_dir / "summary.json").read_text())
    assert list(summary) == STAGES
    for key in STAGES:
        d = pipeline_dir / key
        assert (d / "model.pt").is_file() and (d / "checkpoints" / "last.ckpt").is_file()
        metrics = json.loads((d / "metrics.json").read_text())
        assert metrics == summary[key]
        assert np.isfinite(metrics["probe_r2"]) and metrics["probe_error"] >= 0
        assert any((d / "tb").rglob("events.out.tfevents.*"))
    assert {"cross_modal_error", "goal_error", "motion_r2", "motion_position_r2", "motion_gradient_r2",
            *(f"masked_mse_{s}_motion" for s in ("gen", "zero", "walk"))} <= summary["map"].keys()
    masked = [summary["map"][f"masked_mse_{s}_motion"] for s in ("gen", "zero", "walk")]
    # (cogmap's untrained Gen^m moves by ~1e-4 a step, so gen and zero agree here; the paper's
    # pipeline below tells all three apart)
    assert all(np.isfinite(masked)) and min(masked) > 0 and masked[1] != masked[2]
    assert 0.0 <= summary["map"]["motion_gradient_r2"] <= 1.0
    for key in ["pretrain", "extend_hearing", "extend_touch", "map"]:
        assert np.isfinite(summary[key]["state_memory"])
    assert np.isfinite(summary["map"]["vision_state_memory"])
    assert summary["map"]["off_sheet_ratio"] > 0
    assert summary["map"]["vision_at_map_mask_off_sheet_ratio"] > 0
    assert np.isfinite([summary["map"][k] for k in ("vision_readout_affine_r2",
                                                     "vision_readout_affine_error")]).all()
    assert {"error_mean", "error_std"} <= summary["navigate"].keys()
    steered = [summary["navigate"][k] for k in ("steered_nav_loss", "steered_error_mean",
                                                 "steered_error_std")]
    assert np.isfinite(steered).all() and steered[0] > 0


def test_a_model_file_builds_its_network_from_the_file_alone(pipeline_dir, tmp_path):
    """model.pt holds the network's config as plain data beside its weights: load_model builds
    the network from it (no config.yaml beside it) and gives the map stage's states back."""
    from cogmap.runs.checkpoints import load_model
    alone = tmp_path / "model.pt"
    shutil.copy(pipeline_dir / "map" / "model.pt", alone)
    net = load_model(alone)
    assert not net.training
    assert_same(net.state_dict(), weights(pipeline_dir / "map" / "model.pt"))
    cfg = OmegaConf.load(pipeline_dir / "map" / "config.yaml")
    assert torch.load(alone, weights_only=True)["net"] == OmegaConf.to_container(cfg.model.net)
    frames = torch.as_tensor(Room().external_map(np.array([[2.0, -3.0], [-6.0, 5.0]])))
    with torch.no_grad():
        torch.testing.assert_close(net.state_of("map", frames)[0],
                                   trained_network(cfg, alone).state_of("map", frames)[0])
    old = tmp_path / "old.pt"   # a model file of the format before: weights only
    torch.save({"format": "cogmap-model-1", "stage": "map",
                "state_dict": net.state_dict()}, old)
    with pytest.raises(CogmapError, match="does not say how to build its network"):
        load_model(old)
    assert_same(read_state_dict(old)[0], net.state_dict())


def part_of(key: str) -> str:
    """The part (cogmap.stages.base.parts) a state-dict key belongs to."""
    first, *rest = key.split(".")
    return f"{first}.{rest[0]}" if first in ("encoders", "decoders") else first


def test_frozen_parts_are_bit_identical(pipeline_dir):
    """Each stage after pretraining moves every parameter of the parts it trains, and leaves
    every other part as the stage before left it, to the bit, buffers included (a frozen
    encoder's batch-norm statistics do not move)."""
    w = {k: weights(pipeline_dir / k / "model.pt") for k in STAGES}
    for previous, key in zip(STAGES, STAGES[1:]):
        trainable = OmegaConf.load(pipeline_dir / key / "config.yaml").stage.module.trainable
        names = sorted({part_of(k) for k in w[key]})
        assert set(trainable) < set(names), key
        for name in names:
            check = assert_changed if name in trainable else assert_same
            check(part(w[previous], name), part(w[key], name))
    bn = [k for k in part(w["pretrain"], "encoders.vision") if k.endswith("running_mean")]
    assert bn  # the frozen vision encoder has batch norm, and its statistics did not move


def test_navigation_test_moves_the_robot_inside_the_room(pipeline_dir, make_cfg):
    """The test's robot starts at each held-out pair's start and executes Gen^nav's motions in
    the room one by one, the walls stopping it; its error is where that leaves it."""
    states = np.load(pipeline_dir / "navigate" / "states.npz")
    path, motions = states["nav_path"], states["nav_motions"]
    cfg = make_cfg("stage=navigate")
    room = instantiate(cfg.room)
    pairs = stage_datamodule(cfg, room).load("test")
    assert path.shape == (len(pairs["start"]), cfg.stage.module.steps + 1, 2)
    np.testing.assert_array_equal(path[:, 0], pairs["start"])
    np.testing.assert_array_equal(states["nav_goal"], pairs["goal"])
    assert motions.shape == (len(path), cfg.stage.module.steps, 2)
    for t in range(motions.shape[1]):
        np.testing.assert_array_equal(path[:, t + 1], room.move(path[:, t], motions[:, t]))
    assert np.abs(motions).max() > 0   # it moved
    metrics = json.loads((pipeline_dir / "navigate" / "metrics.json").read_text())
    err = np.linalg.norm(path[:, -1] - states["nav_goal"], axis=1)
    np.testing.assert_array_equal(states["nav_error"], err)
    assert metrics["error_mean"] == pytest.approx(err.mean(), rel=1e-6)


def test_optimizer_gets_only_trainable_parameters(make_cfg):
    cfg = make_cfg("stage=extend", "modality=touch")
    net = instantiate(cfg.model.net)
    module = instantiate(cfg.stage.module, net=net)
    optimised = {id(p) for group in module.configure_optimizers().param_groups for p in group["params"]}
    expected = {id(p) for p in [*net.encoders["touch"].parameters(), *net.decoders["touch"].parameters()]}
    assert optimised == expected
    module.train()
    assert not net.encoders["vision"].training  # frozen, with batch norm: eval
    assert net.encoders["touch"].training
    assert net.lstm.training and not any(p.requires_grad for p in net.lstm.parameters())


@pytest.mark.parametrize("stage, previous", [("extend", "pretrain"), ("map", "pretrain"),
                                             ("navigate", "map")])
def test_frozen_lstm_runs_in_train_mode_wherever_gradients_pass_it(
        pipeline_dir, make_cfg, tmp_path, stage, previous):
    """cuDNN computes an RNN's backward pass only in train mode, so every training forward of
    the frozen shared LSTM must be in train mode (on CPU the mode changes nothing, which the
    frozen weights and batch-norm statistics below check); CI has no GPU to see cuDNN refuse."""
    import cogmap.models.shared_lstm as shared_lstm
    modes = []
    real = shared_lstm.SharedLSTM.forward

    def forward(self, *args, **kwargs):
        if torch.is_grad_enabled():
            modes.append(self.training)
        return real(self, *args, **kwargs)

    shared_lstm.SharedLSTM.forward = forward
    try:
        init = pipeline_dir / previous / "model.pt"
        run_stage(make_cfg(f"stage={stage}", f"init_from={init}", stage_dir=tmp_path / stage))
    finally:
        shared_lstm.SharedLSTM.forward = real
    assert modes and all(modes)
    before, after = read_state_dict(init)[0], read_state_dict(tmp_path / stage / "model.pt")[0]
    frozen = [k for k in before if k.startswith("lstm.") or "running_" in k and
              k.startswith("encoders.vision")]
    assert frozen and all(torch.equal(before[k], after[k]) for k in frozen)


def test_modality_swap_is_one_override(make_cfg):
    assert make_cfg("stage=extend").modality == "hearing"
    cfg = make_cfg("stage=extend", "modality=touch")
    assert cfg.stage.module.modality == "touch" and cfg.stage.schedule_key == "extend_touch"
    assert cfg.stage.module.trainable == ["encoders.touch", "decoders.touch"]
    data = stage_datamodule(cfg, instantiate(cfg.room))
    assert (data.modality, data.start, data.sense.func) == ("touch", "bump", senses.touch)
    assert make_cfg("stage=map").modality == "map"
    assert make_cfg("stage=navigate").modality == "navigation"


def train_map_variant(pipeline_dir, make_cfg, out_dir, *overrides):
    """A smoke map stage from the smoke pipeline's touch weights -> (weights before, after)."""
    run_stage(make_cfg("stage=map", *overrides,
                       f"init_from={pipeline_dir / 'extend_touch' / 'model.pt'}",
                       stage_dir=out_dir))
    return weights(pipeline_dir / "extend_touch" / "model.pt"), weights(out_dir / "model.pt")


def test_random_lstm_ablation_trains_a_fresh_lstm(pipeline_dir, make_cfg, tmp_path):
    """ablation=random_lstm (Figure 9): the map stage starts from a re-initialised LSTM, not
    the pretrained one, and trains it with the map parts (the full model's stays as pretrained:
    test_frozen_parts_are_bit_identical)."""
    before, after = train_map_variant(pipeline_dir, make_cfg, tmp_path / "map_rl",
                                      "ablation=random_lstm",
                                      *callback("start", WeightsAtTrainStart))
    start = WeightsAtTrainStart.state
    fresh = part(start, "lstm")
    assert_changed(part(before, "lstm"), fresh)     # re-initialised,
    assert_changed(fresh, part(after, "lstm"))      # then trained
    for name in ("encoders.vision", "decoders.touch"):   # (the rest starts as it was)
        assert_same(part(before, name), part(start, name))
        assert_same(part(before, name), part(after, name))


def test_map_driven_by_the_walk_leaves_gen_m_untrained(pipeline_dir, make_cfg, tmp_path):
    """diagnostic.motion_source=walk (a diagnostic): the walk's displacements drive the LSTM,
    so Gen^m gets no gradient from L_pred (L_pair, the method's other loss on Gen^m, off),
    while Enc/Dec^map still learn."""
    before, after = train_map_variant(pipeline_dir, make_cfg, tmp_path / "map_walk",
                                      "diagnostic.motion_source=walk",
                                      "method.pair_weight=0.0")
    # (its scale and mean map frame, running estimates from the walks it sees, move, and its
    # score, taught by its own L_key from the map frames alone; A, what L_pred would teach,
    # does not)
    weights = lambda state: {k: v for k, v in part(state, "motion_generator").items()
                             if not k.endswith((".gain", ".running_rms", ".running_frame",
                                                ".frames_seen", ".log_beta", ".stamp"))
                             and ".score." not in k}
    assert any("to_motion" in k for k in weights(before))
    assert_same(weights(before), weights(after))
    assert_changed(part(before, "encoders.map"), part(after, "encoders.map"))


def test_map_unit_motions_and_grid_correspondence(pipeline_dir, make_cfg, tmp_path):
    overrides = ["diagnostic.unit_motion=true", "method.corr_grid=3"]
    cfg = make_cfg("stage=map", *overrides)
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net))
    data = stage_datamodule(cfg, instantiate(cfg.room))
    module._trainer = SimpleNamespace(datamodule=data)   # setup() reads only the data module
    module.setup("fit")
    assert module.corr_map.shape[0] == module.corr_vision.shape[0] == 9
    train_map_variant(pipeline_dir, make_cfg, tmp_path / "map_unit", *overrides)
    motions = np.load(tmp_path / "map_unit" / "states.npz")["map_motions"]
    np.testing.assert_allclose(np.linalg.norm(motions, axis=-1), 1.0, atol=1e-5)


def test_map_with_another_motion_generator_starts_it_fresh(pipeline_dir, make_cfg, tmp_path):
    """model.net.motion_generator swapped by config: the touch checkpoint's Gen^m (cogmap's
    displacement form, untrained) does not fit the paper's, so the map stage starts that one
    from its own initialisation; every other part loads as usual. Outside `stage.fresh` a
    mismatch is still refused."""
    swap = "model/motion_generator=recurrent"
    before, after = train_map_variant(pipeline_dir, make_cfg, tmp_path / "map_disp", swap)
    assert part(after, "motion_generator").keys() != part(before, "motion_generator").keys()
    assert_same(part(before, "lstm"), part(after, "lstm"))
    assert_same(part(before, "encoders.vision"), part(after, "encoders.vision"))
    states = np.load(tmp_path / "map_disp" / "states.npz")
    assert states["map_motions"].shape == states["map_positions"].shape   # (walks, T, 2)
    with pytest.raises(CogmapError, match="does not fit the model: 'motion_generator"):
        run_stage(make_cfg("stage=map", swap, "stage.fresh=[]",
                           f"init_from={pipeline_dir / 'extend_touch' / 'model.pt'}",
                           stage_dir=tmp_path / "map_refused"))


def test_map_stage_refuses_an_unknown_motion_source(make_cfg):
    cfg = make_cfg("stage=map", "diagnostic.motion_source=robot")
    with pytest.raises(Exception, match="motion_source=robot: must be one of gen, zero, walk"):   # used directly too
        instantiate(cfg.stage.module, net=instantiate(cfg.model.net))


def test_navigation_with_the_vision_goal(pipeline_dir, make_cfg, tmp_path):
    """diagnostic.goal_source=vision (a diagnostic): the goal state is the one-step state of
    the robot's own vision at the goal, not of the map; only Gen^nav trains."""
    cfg = make_cfg("stage=navigate", "diagnostic.goal_source=vision",
                   f"init_from={pipeline_dir / 'map' / 'model.pt'}", stage_dir=tmp_path / "nav")
    run_stage(cfg)
    before, after = weights(pipeline_dir / "map" / "model.pt"), weights(tmp_path / "nav" / "model.pt")
    assert_changed(part(before, "navigator"), part(after, "navigator"))
    assert_same(part(before, "encoders.map"), part(after, "encoders.map"))
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net))
    room = instantiate(cfg.room)
    module._trainer = SimpleNamespace(datamodule=SimpleNamespace(room=room))
    goal = torch.tensor([[5.0, -5.0], [-2.0, 3.0]])
    x = module.goal_input({"goal": goal, "goal_map": torch.zeros(2, 3, 64, 64)})
    np.testing.assert_allclose(x.numpy(), room.vision(goal.numpy()))
    with pytest.raises(Exception, match="goal_source=touch: must be one of map, vision"):
        instantiate(make_cfg("stage=navigate", "diagnostic.goal_source=touch").stage.module,
                    net=instantiate(cfg.model.net))


def test_a_settled_goal_is_the_one_step_goal_run_on_without_input_or_motion(make_cfg):
    """method.goal_settle_steps=n (dense_pairs': n = T_nav): h_goal is the goal map's one-step
    state stepped on n times by the frozen LSTM with zero features and zero motion; 0 is the
    paper's one-step state itself."""
    torch.manual_seed(0)
    net = instantiate(make_cfg("stage=navigate").model.net).eval()
    goal_map = torch.rand(3, 3, 64, 64)
    paper = instantiate(make_cfg("stage=navigate", "method=paper").stage.module, net=net)
    settled = instantiate(make_cfg("stage=navigate", "method=dense_pairs",
                                   "method.goal_settle_steps=4")
                          .stage.module, net=net)
    one_step = net.state_of("map", goal_map)
    torch.testing.assert_close(paper.settle(one_step), one_step[0])
    h, state = one_step[0], one_step
    for _ in range(4):
        h, state = net.lstm.step(torch.zeros(3, net.lstm.feature_size),
                                 torch.zeros(3, net.lstm.motion_size), state)
    torch.testing.assert_close(settled.settle(one_step), h)
    assert not torch.allclose(h, one_step[0], atol=1e-4)   # settling changes the state
    start = net.state_of("vision", torch.rand(3, 3, 16, 64))
    with torch.no_grad():
        out = settled(torch.rand(3, 3, 16, 64), goal_map)
    torch.testing.assert_close(out["goal_h"], settled.settle(net.state_of("map", goal_map)))
    assert out["h"].shape == (3, settled.steps, net.lstm.hidden_size) and start[0].shape == (3, 128)


def test_final_evaluation_reads_every_held_out_walk_whatever_the_validation_limit(
        pipeline_dir, make_cfg, tmp_path):
    """trainer.limit_val_batches shortens only the per-epoch curves (quick: 100 of 400 walks);
    the stage's figures come from all test walks (5: batches of 2, 2 and 1), read in the
    trainer's test loop exactly as one plain loop over them reads them, in eval mode, the masks
    drawn batch after batch from the evaluation's stream."""
    cfg = make_cfg("stage=extend", "modality=hearing", "data.n_test=5",
                   "trainer.limit_val_batches=1",
                   f"init_from={pipeline_dir / 'pretrain' / 'model.pt'}",
                   stage_dir=tmp_path / "hear")
    metrics = run_stage(cfg)
    saved = np.load(tmp_path / "hear" / "states.npz")
    assert saved["hearing_h"].shape[0] == 5

    net = trained_network(cfg, tmp_path / "hear" / "model.pt")
    module = instantiate(cfg.stage.module, net=net, seed=cfg.seed)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    states = held_out_states(net, "hearing", data.held_out_dataloader("test"),
                             cfg.stage.module.prob_mask, module.mask_generator(0, "eval"), "cpu")
    for key in ("h", "positions", "keep", "actual", "predicted"):
        np.testing.assert_array_equal(saved[f"hearing_{key}"], states[key])
    probe = split_probe(states["h"], states["positions"])
    assert (metrics["pred_loss"], metrics["probe_r2"], metrics["probe_error"]) == (
        states["pred_loss"], probe["r2"], probe["error"])


def trained_network(cfg, model_pt: Path):
    net = instantiate(cfg.model.net)
    net.load_state_dict(weights(model_pt))
    return net.eval()


@torch.no_grad()
def test_map_figures_read_the_map_walks_and_the_vision_walks_as_plain_loops_do(pipeline_dir):
    """The map stage's test loop reads the reference vision test walks (mask stream 1) and its
    own map test walks (stream 0), each batch after batch, as one plain loop over each would."""
    cfg = OmegaConf.load(pipeline_dir / "map" / "config.yaml")
    net = trained_network(cfg, pipeline_dir / "map" / "model.pt")
    module = instantiate(cfg.stage.module, net=net, seed=cfg.seed).eval()
    data = stage_datamodule(cfg, instantiate(cfg.room))
    module._trainer = SimpleNamespace(datamodule=data)
    module.setup("test")
    saved = np.load(pipeline_dir / "map" / "states.npz")
    metrics = json.loads((pipeline_dir / "map" / "metrics.json").read_text())

    vision = held_out_states(net, "vision", data.reference.held_out_dataloader("test"),
                             cfg.stage.module.reference_prob_mask, module.mask_generator(1, "eval"),
                             "cpu")
    np.testing.assert_array_equal(saved["vision_h"], vision["h"])
    assert metrics["vision_probe_error"] == split_probe(vision["h"], vision["positions"])["error"]
    generator, h, losses = module.mask_generator(0, "eval"), [], []
    for batch in data.held_out_dataloader("test"):
        out = module(batch, generator)
        h.append(out["h"].numpy())
        losses.append(out["pred_loss"].item() * len(batch["obs"]))
    np.testing.assert_array_equal(saved["map_h"], np.concatenate(h))
    assert metrics["pred_loss"] == float(np.sum(losses) / len(saved["map_h"]))
    # in eval mode, read by the probe fitted on the vision walks, as the final evaluation reads it
    probe = fit_probe(flat(vision["h"]), flat(vision["positions"]))
    assert metrics["goal_error"] == module.goal_alignment("test", probe)["goal_error"]


def test_a_stages_arguments_are_in_its_checkpoint_as_plain_data_and_it_resumes(
        pipeline_dir, make_cfg, tmp_path):
    """Each stage keeps its constructor's arguments (not the network) in its checkpoint, as plain
    lists and dicts: the checkpoint loads with weights_only=True, a stage can be rebuilt from
    them, and a longer run resumes from it."""
    for key in STAGES:
        ckpt = torch.load(pipeline_dir / key / "checkpoints" / "last.ckpt", weights_only=True)
        assert "net" not in ckpt["hyper_parameters"]
    arguments = torch.load(pipeline_dir / "map" / "checkpoints" / "last.ckpt",
                           weights_only=True)["hyper_parameters"]
    assert arguments["trainable"] == ["encoders.map", "decoders.map", "motion_generator"]
    assert type(arguments["trainable"]) is list and arguments["diagnostic"]["map_diagnostics"]
    assert type(arguments["method"]) is dict and arguments["method"]["name"] == "cogmap"
    cfg = make_cfg("stage=map")
    rebuilt = type(instantiate(cfg.stage.module, net=instantiate(cfg.model.net)))(
        net=instantiate(cfg.model.net), **arguments)
    assert rebuilt.hparams == arguments

    # resumed, not restarted: only the second epoch's steps train, from the first's weights
    first = pipeline_dir / "pretrain" / "checkpoints" / "last.ckpt"
    per_epoch = torch.load(first, weights_only=True)["global_step"]
    TrainedSteps.steps = []
    run_stage(make_cfg("schedule.pretrain.epochs=2", f"ckpt_path={first}",
                       *callback("steps", TrainedSteps), *callback("start", WeightsAtTrainStart),
                       stage_dir=tmp_path / "longer"))
    assert per_epoch and TrainedSteps.of("PredictionStage") == list(range(per_epoch, 2 * per_epoch))
    assert_same(weights(pipeline_dir / "pretrain" / "model.pt"), WeightsAtTrainStart.state)
    resumed = torch.load(tmp_path / "longer" / "checkpoints" / "last.ckpt", weights_only=True)
    assert resumed["epoch"] == 1 and resumed["global_step"] == 2 * per_epoch


def test_a_stage_keeps_lightnings_noise_out_of_the_log(pipeline_dir, make_cfg, tmp_path,
                                                     recwarn):
    """Frozen parts are in eval mode on purpose and the litlogger tip says nothing; Lightning's
    other messages (the device lines) still reach the log."""
    seen = []

    class Record(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    handler = Record()
    for name in RANK_ZERO_LOGGERS:
        logging.getLogger(name).addHandler(handler)
    try:
        run_stage(make_cfg("stage=extend", "modality=hearing",
                           f"init_from={pipeline_dir / 'pretrain' / 'model.pt'}",
                           stage_dir=tmp_path / "hear"))
    finally:
        for name in RANK_ZERO_LOGGERS:
            logging.getLogger(name).removeHandler(handler)
    assert seen   # Lightning's other messages (whatever their words)
    assert not [m for m in seen if m.startswith(TIP)]
    assert not [w for w in recwarn if re.search(EVAL_MODE, str(w.message))]


def short(batch: dict, walks: int = 1, steps: int = 3) -> dict:
    """The first steps of a batch's first walks (cheaper: the paper's map decoder is large)."""
    return {k: v[:walks, :steps + (k != "motions")] for k, v in batch.items()}


def loss_and_gradients(module, batch, corr) -> dict[str, torch.Tensor]:
    """The map stage's losses on a batch with these correspondence pairs, and the gradients of
    its loss and of its prediction loss alone."""
    out = module(batch, module.mask_generator(0), corr=corr)
    params = module.trainable_parameters()
    grads = {}
    for key in ("loss", "pred_loss"):
        grads[key] = torch.autograd.grad(out[key], params, retain_graph=True, allow_unused=True)
    return {**{k: out[k].detach() for k in out if k.endswith("loss")}, **{
        f"grad_{k}": torch.cat([(g if g is not None else torch.zeros_like(p)).flatten()
                                for g, p in zip(v, params)]) for k, v in grads.items()}}


@pytest.mark.parametrize("method", ["paper", "cogmap"])
def test_no_corr_ablation_has_no_correspondence_loss(make_cfg, method, one_thread):
    """ablation=no_corr (Figure 8 (b)): what the correspondence pairs say reaches neither the
    map stage's loss nor its gradients (other pairs, the same numbers); with the paper's losses
    the loss is the prediction loss, gradients and all. The full model's loss is L_pred +
    L_corr, and other pairs change it."""
    def run(*overrides):
        module, data = stage_on_smoke_data(make_cfg("stage=map", f"method={method}", *overrides))
        batch = short(next(iter(data.train_dataloader())))
        pairs = module.corr_pairs(0, "corr")
        other = (pairs[0].flip(0), pairs[1])     # each map paired with another place's vision
        return (loss_and_gradients(copy.deepcopy(module), batch, pairs),
                loss_and_gradients(copy.deepcopy(module), batch, other))

    (ablated, elsewhere) = run("ablation=no_corr")
    assert ablated["corr_loss"] > 0 and ablated["corr_loss"] != elsewhere["corr_loss"]
    for key in ("loss", "grad_loss"):
        assert torch.equal(ablated[key], elsewhere[key]), key
    if method == "paper":
        assert torch.equal(ablated["loss"], ablated["pred_loss"])
        assert torch.equal(ablated["grad_loss"], ablated["grad_pred_loss"])

    full, elsewhere = run()
    assert not torch.equal(full["loss"], elsewhere["loss"])
    assert not torch.equal(full["grad_loss"], elsewhere["grad_loss"])
    if method == "paper":
        assert full["loss"].item() == pytest.approx(
            (full["pred_loss"] + full["corr_loss"]).item(), rel=1e-6)


def test_stage_without_its_prerequisite_says_what_to_run(make_cfg, tmp_path):
    with pytest.raises(CogmapError, match="stage 'pretrain'"):
        run_stage(make_cfg("stage=map"))
    with pytest.raises(CogmapError, match="does not exist: run stage 'pretrain' first"):
        run_stage(make_cfg("stage=extend", f"init_from={tmp_path / 'nope.pt'}"))


def test_checkpoint_of_another_size_is_refused(pipeline_dir, make_cfg):
    cfg = make_cfg("stage=extend", "model.hidden_size=64",
                   f"init_from={pipeline_dir / 'pretrain' / 'model.pt'}")
    with pytest.raises(CogmapError, match=r"does not fit the model: 'lstm.*hidden_size"):
        run_stage(cfg)


def test_motion_r2_finds_motions_in_any_axes():
    from cogmap.stages.map_diagnostics import motion_r2
    rng = np.random.default_rng(0)
    actual = rng.normal(size=(500, 2))
    rotated = actual @ np.array([[0.0, -0.5], [0.5, 0.0]]) + 0.1   # turned, shrunk, offset
    assert motion_r2(rotated, actual) > 0.999
    assert motion_r2(rng.normal(size=(500, 2)), actual) < 0.05


def test_motion_position_r2_tells_a_place_code_from_a_motion():
    from cogmap.stages.map_diagnostics import motion_position_r2
    rng = np.random.default_rng(1)
    places = rng.uniform(-9, 9, size=(800, 2))
    code = np.tanh(places / 9) ** 3                    # motions that say where, not how
    displacement = rng.normal(size=(800, 2))           # motions independent of the place
    assert motion_position_r2(code, places) > 0.95
    assert motion_position_r2(displacement, places) < 0.05


@pytest.mark.slow
def test_method_paper_runs_as_a_whole_pipeline_and_is_reported_beside_cogmap(
        smoke_pipeline, tmp_path, data_dir):
    """method=paper through cogmap-pipeline builds the paper's Gen^m in every stage and its 4
    pairs; a report over it and the default (method=cogmap) run checks the paper's claims on each
    method under its own name and puts both, with the baselines, in its first table."""
    import json
    import shutil

    from cogmap.commands.report import write_report
    both = tmp_path / "both"
    shutil.copytree(smoke_pipeline, both / "cogmap")
    summary = run_smoke_pipeline(both / "paper", data_dir, "method=paper",
                                 "diagnostic.map_diagnostics=true", "report=false")
    assert list(summary) == STAGES and np.isfinite(summary["navigate"]["error_mean"])
    for key in STAGES:
        cfg = OmegaConf.load(both / "paper" / key / "config.yaml")
        assert cfg.model.net.motion_generator._target_ == "cogmap.models.MotionGenerator"
    assert OmegaConf.load(both / "paper" / "map" / "config.yaml").stage.module.method.corr_grid is None
    assert "baseline_to_centre_error_mean" in summary["navigate"]
    masked = [summary["map"][f"masked_mse_{s}_motion"] for s in ("gen", "zero", "walk")]
    assert len(set(masked)) == 3   # each motion source drives the LSTM
    text = write_report(both).read_text()
    first = text.split("## Results beside the baselines")[1].split("## Runs")[0]
    assert "method cogmap (smoke; 1 seed)" in first and "method paper (smoke; 1 seed)" in first
    assert "baseline: walk to the room's centre" in first
    assert "## The paper's claims, checked on method cogmap" in text
    assert "## The paper's claims, checked on method paper" in text
    assert text.index("method cogmap") < text.index("method paper")   # the default leads
    rows = json.loads((both / "analysis.json").read_text())["claims"]
    assert {r["method"] for r in rows} == {"cogmap", "paper"}
    # each group's figures from its own runs, not the lead's alone
    for name in ("fig11_navigation", "fig8_map_states", "rate_maps_map"):
        lead_png, paper_png = (both / "figures" / f"{name}.png",
                               both / "figures" / f"{name}_paper.png")
        assert lead_png.is_file() and paper_png.is_file()
        assert lead_png.read_bytes() != paper_png.read_bytes()
    assert "(paper) " in text



def test_joint_pretraining_trains_one_lstm_on_vision_hearing_and_touch(make_cfg, tmp_path):
    """stage=pretrain_joint (footnote 1 of Section 3.3): the shared LSTM and all three
    modalities' encoders and decoders learn at once; each modality is read out as a stage that
    learnt it alone reads it."""
    run_stage(make_cfg("stage=pretrain_joint", stage_dir=tmp_path / "joint"))
    metrics = json.loads((tmp_path / "joint" / "metrics.json").read_text())
    for m in ("vision", "hearing", "touch"):
        assert np.isfinite(metrics[f"{m}_probe_error"]) and f"{m}_pred_mse" in metrics
    assert metrics["probe_error"] == metrics["vision_probe_error"]
    states = np.load(tmp_path / "joint" / "states.npz")
    assert {"vision_h", "hearing_h", "touch_h"} <= set(states.files)
    arguments = torch.load(tmp_path / "joint" / "checkpoints" / "last.ckpt",
                           weights_only=True)["hyper_parameters"]
    assert type(arguments["encode_all"]) is dict   # Hydra's DictConfig, kept as a plain dict
    fresh = build_network(make_cfg("stage=pretrain_joint").model.net, 0).state_dict()  # as run_stage
    after = weights(tmp_path / "joint" / "model.pt")
    for name in ("lstm", "encoders.vision", "encoders.hearing", "encoders.touch",
                 "decoders.touch"):
        assert_changed(part(fresh, name), part(after, name))
    assert_same(part(fresh, "encoders.map"), part(after, "encoders.map"))


def test_joint_pretraining_masks_every_modality_as_the_method_masks_vision(make_cfg,
                                                                          monkeypatch):
    """The joint stage takes the method's training masks for every modality: the rates in
    stretches (here the one rate 0: every frame seen) and two maskings pulled together, each
    modality's loss the two maskings' mean plus the pull."""
    from cogmap.stages import joint
    cfg = make_cfg("stage=pretrain_joint", "method.train_masks=[0.0]", "method.align_weight=0.5")
    stage = instantiate(cfg.stage.module, net=build_network(cfg.model.net, 0), seed=0)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    data.setup()
    batch = next(iter(data.train_dataloader()))[0]   # (batch, its index, the loader's)
    seen, pulls, predict, pull = [], [], stage.net.predict, joint.state_pull
    stage.net.predict = lambda m, obs, motions, keep, **kw: seen.append((m, keep)) or predict(
        m, obs, motions, keep, **kw)
    monkeypatch.setattr(joint, "state_pull", lambda h, other: pulls.append(pull(h, other))
                        or pulls[-1])
    losses = stage.training_losses(batch, torch.Generator().manual_seed(0))
    assert [m for m, _ in seen] == [m for m in stage.modalities for _ in range(2)]
    assert all(keep.all() for _, keep in seen)   # rate 0: every frame of every modality seen
    # both maskings see everything: the same computation twice in this process, no pull
    assert [p.item() for p in pulls] == [0.0] * 3
    stage.align_weight = 0.0
    alone = stage.training_losses(batch, torch.Generator().manual_seed(0))
    assert all(torch.equal(losses[m], alone[m]) for m in stage.modalities)
    stage.train_masks, stage.mask_stretch, stage.align_weight = [0.0, 1.0], 3.0, 0.5
    seen.clear(), pulls.clear()
    stage.training_losses(batch, torch.Generator().manual_seed(0))
    assert any(not keep.all() and keep[:, 1:].any() for _, keep in seen)   # seen and hidden
    assert len(pulls) == 3 and min(p.item() for p in pulls) > 1e-6
    with pytest.raises(CogmapError, match="align_weight"):
        joint.JointPredictionStage(stage.net, ["vision"], ["lstm"], 0.99, 0.001, align_weight=-1)


@pytest.mark.slow
def test_pipeline_with_joint_pretraining_reports_every_modality(tmp_path, data_dir):
    """pretraining=joint: the joint stage replaces pretrain and both extend stages; the map
    and navigation stages follow, and the report finds hearing and touch in the joint stage."""
    run = tmp_path / "joint"
    summary = run_smoke_pipeline(run, data_dir, "pretraining=joint")  # and its report
    assert list(summary) == ["pretrain", "map", "navigate"]
    assert OmegaConf.load(run / "pretrain" / "config.yaml").stage.name == "pretrain_joint"
    analysis = json.loads((run / "analysis.json").read_text())["runs"][0]
    for m in ("vision", "hearing", "touch", "map"):
        assert analysis["modalities"][m] is not None, m
    assert json.loads((run / "analysis.json").read_text())["methods"] == \
        ["cogmap+joint_pretraining"]


def test_the_reports_goal_states_are_the_ones_navigation_steered_to(pipeline_dir, make_cfg):
    """The report's h_goal for Figure 11 and the state-distance ratio must be the stage's own
    goal state, formed as the method forms it (cogmap's: the goal map frame's own state, held
    and run on)."""
    from cogmap.analysis.network import navigation_endpoint_states
    from cogmap.analysis.rundir import Run
    run = Run(pipeline_dir)
    cfg = make_cfg("stage=navigate")
    net = instantiate(cfg.model.net)
    net.load_state_dict(weights(pipeline_dir / "navigate" / "model.pt"))
    module = instantiate(cfg.stage.module, net=net.eval())
    module.read_pairs(run.room)
    assert module.method.goal_route == "held" and module.method.goal_settle_steps > 0
    goal = run.states("navigate")["nav_goal"]
    with torch.no_grad():
        out = module(torch.as_tensor(run.room.vision(run.states("navigate")["nav_path"][:, 0])),
                     torch.as_tensor(run.room.external_map(goal)))
    ends = navigation_endpoint_states(run)
    # (the stage read its goal maps from the data cache's uint8 frames, rendered afresh here)
    np.testing.assert_allclose(ends["h_goal"], out["goal_h"].numpy(), atol=1e-3)


def test_map_stage_draws_its_correspondence_pairs_per_step():
    """corr_batch k: L_corr reads k of the pairs each step, the same k for the same (seed, step)
    (a resumed run draws what an uninterrupted one would), others at other steps; without it,
    every pair at every step (the paper's)."""
    from cogmap.method import Method
    from cogmap.stages import MapStage
    from tests.conftest import paper_network

    def stage(corr_batch):
        module = MapStage(paper_network(), Method(corr_batch=corr_batch), ["encoders.map"],
                          prob_mask=0.8, lr=1e-3, seed=3)
        module.corr_vision = torch.arange(20.0)[:, None]
        module.corr_map = -torch.arange(20.0)[:, None]
        return module

    every = stage(None)
    assert torch.equal(every.corr_pairs(7)[1], every.corr_map)
    some = stage(5)
    vision, maps = some.corr_pairs(7)
    assert len(vision) == 5 and len(set(vision[:, 0].tolist())) == 5
    assert torch.equal(maps, -vision)                     # pairs stay pairs
    assert torch.equal(stage(5).corr_pairs(7)[0], vision)  # drawn from (seed, step) alone
    assert not torch.equal(some.corr_pairs(8)[0], vision)
    with pytest.raises(CogmapError, match="^method.corr_batch=0: must be an integer >= 1"):
        stage(0)


def test_cosine_lr_schedule_decays_the_map_stages_lr_to_zero_and_is_checkpointed(
        pipeline_dir, make_cfg, tmp_path):
    """schedule.map.lr_schedule=cosine: Adam's lr falls from the stage's lr to 0 over its
    training steps (stepped every batch), and the scheduler's state is in the checkpoint, so a
    resumed stage goes on where it stopped. The paper's constant lr stays the default."""
    assert make_cfg("stage=map").stage.module.lr_schedule == "constant"
    cfg = make_cfg("stage=map", "schedule.map.lr_schedule=cosine")
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net))
    module._trainer = SimpleNamespace(estimated_stepping_batches=10)
    configured = module.configure_optimizers()
    optimizer, scheduler = configured["optimizer"], configured["lr_scheduler"]["scheduler"]
    assert configured["lr_scheduler"]["interval"] == "step"
    lrs = []
    for _ in range(10):
        lrs.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    assert lrs[0] == pytest.approx(cfg.schedule.map.lr)
    assert all(a > b for a, b in zip(lrs, lrs[1:]))
    assert optimizer.param_groups[0]["lr"] == pytest.approx(0.0, abs=1e-12)

    train_map_variant(pipeline_dir, make_cfg, tmp_path / "map_cosine",
                      "schedule.map.lr_schedule=cosine")
    checkpoint = torch.load(tmp_path / "map_cosine" / "checkpoints" / "last.ckpt",
                            weights_only=True)
    (state,) = checkpoint["lr_schedulers"]
    assert state["_last_lr"][0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("stage, key", [("pretrain", "pretrain"), ("extend", "extend_touch"),
                                        ("navigate", "navigate"), ("pretrain_joint", "pretrain")])
def test_every_stage_takes_its_schedule_entrys_lr_schedule(make_cfg, stage, key):
    extra = ["modality=touch"] if stage == "extend" else []
    assert make_cfg(f"stage={stage}", *extra).stage.module.lr_schedule == "constant"
    cfg = make_cfg(f"stage={stage}", *extra, f"schedule.{key}.lr_schedule=cosine")
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net))
    module._trainer = SimpleNamespace(estimated_stepping_batches=10)
    assert module.configure_optimizers()["lr_scheduler"]["scheduler"].T_max == 10


def test_an_unknown_lr_schedule_is_refused(make_cfg):
    cfg = make_cfg("stage=map", "schedule.map.lr_schedule=linear")
    with pytest.raises(CogmapError, match=r"^schedule.map.lr_schedule='linear': must be one of "
                                          r"constant, cosine$"):
        validate(cfg)
    with pytest.raises(Exception, match="lr_schedule=linear: must be one of constant, cosine"):   # Hydra wraps it
        instantiate(cfg.stage.module, net=instantiate(cfg.model.net))
