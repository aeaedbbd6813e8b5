"""What the method computes, against known answers: the losses by hand, the correspondence loss
aligning the map with vision at the same places, Gen^nav learning to reach a goal, the goal
alignment of constructed map states; and what the stages may not read (no ground truth reaches
training)."""
from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from torch import nn

from cogmap.commands.train import stage_datamodule
from cogmap.method import Method
from cogmap.models import (CogMap, NavigationModule, SharedLSTM, StateDisplacementMotionGenerator,
                           sample_keep_mask)
from cogmap.sim import Room
from cogmap.stages import MapStage, NavigateStage, PredictionStage
from cogmap.stages.losses import prediction_loss, state_loss
from cogmap.stages.navigate import execute
from tests.conftest import smoke_cfg, stage_on_smoke_data

ROOM = Room()


@pytest.fixture(autouse=True)
def small_tensors(one_thread):
    """Toy tensors and smoke batches: one thread (conftest's one_thread)."""


# --- toy networks ------------------------------------------------------------------------------


class PlaceLSTM(SharedLSTM):
    """The shared LSTM's interface around a perfect path integrator: a given (non-zero) feature
    sets the place x to its first two numbers, every step adds its motion, and h = x E for a
    fixed random E (2 x hidden); c carries x. What the paper's pretraining makes of the LSTM,
    exactly, so that what a stage builds on it has a known answer."""

    def __init__(self, feature_size: int = 2, hidden_size: int = 8, seed: int = 0):
        super().__init__(feature_size, 2, hidden_size)
        embed = torch.randn(2, hidden_size, generator=torch.Generator().manual_seed(seed))
        self.register_buffer("embed", embed)

    def forward(self, features, motions, state=None):
        x = features.new_zeros(len(features), 2) if state is None else state[1]
        hs = []
        for t in range(features.shape[1]):
            given = (features[:, t] != 0).any(-1, keepdim=True)
            x = torch.where(given, features[:, t, :2], x) + motions[:, t].to(features.dtype)
            hs.append(x @ self.embed)
        h = torch.stack(hs, 1)
        return h, (h[:, -1], x)


def toy_net(lstm: SharedLSTM, vision: nn.Module, map_encoder: nn.Module) -> CogMap:
    """A CogMap whose frames are 2-D: vision's and the map's frame at place p are given by the
    test, each encoder reads one; decoders predict 2-D frames again."""
    hidden = lstm.hidden_size
    return CogMap(lstm, {"vision": vision, "map": map_encoder},
                  {"vision": nn.Linear(hidden, 2), "map": nn.Linear(hidden, 2)},
                  StateDisplacementMotionGenerator(lstm.feature_size, hidden, 2),
                  NavigationModule(hidden, 2))


def fixed_linear(weight, bias=(0.0, 0.0)) -> nn.Linear:
    layer = nn.Linear(2, len(weight))
    with torch.no_grad():
        layer.weight.copy_(torch.as_tensor(weight, dtype=torch.float32))
        layer.bias.copy_(torch.as_tensor(bias, dtype=torch.float32))
    return layer


def spread_batch_norm(net: nn.Module) -> None:
    """Running statistics of an untrained network set so that, in eval mode, its encoders tell
    frames apart (the defaults, mean 0 and variance 1, leave an untrained one's states nearly
    constant)."""
    g = torch.Generator().manual_seed(0)
    for m in net.modules():
        if isinstance(m, nn.modules.batchnorm._BatchNorm):
            m.running_mean.copy_(0.1 * torch.randn(m.num_features, generator=g))
            m.running_var.copy_(0.01 + 0.05 * torch.rand(m.num_features, generator=g))


def places(n: int, seed: int, reach: float = 8.0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return (2 * torch.rand(n, 2, generator=g) - 1) * reach


def map_stage(net: CogMap, **method) -> MapStage:
    """The map stage of the paper's method (`method`: fields changed) on a toy network."""
    return MapStage(net, Method(**method), ["encoders.map", "decoders.map", "motion_generator"],
                    prob_mask=0.5, lr=1e-3)


def walk_batch(frames_of, batch: int = 3, steps: int = 6, seed: int = 0) -> dict:
    """Walks of unit steps from random places: obs (the frames), positions, motions."""
    g = torch.Generator().manual_seed(seed)
    angle = 2 * np.pi * torch.rand(batch, steps, generator=g)
    motions = torch.stack([angle.cos(), angle.sin()], -1)
    start = places(batch, seed + 1, reach=4.0)
    positions = torch.cat([start[:, None], start[:, None] + motions.cumsum(1)], 1)
    return {"obs": frames_of(positions), "positions": positions, "motions": motions}


# --- the losses, by hand -----------------------------------------------------------------------


def test_prediction_loss_is_the_sum_over_steps_of_each_frames_mse_averaged_over_walks():
    pred = torch.tensor([[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]],
                         [[1.0, 3.0], [0.0, 0.0], [0.0, 0.0]]])      # (B 2, T 3, frame 2)
    target = torch.tensor([[[1.0, 1.0], [1.0, 1.0], [0.0, 0.0]],
                           [[1.0, 1.0], [0.0, 2.0], [3.0, 0.0]]])
    # walk 0: steps 1, 0, 2 -> 3; walk 1: steps 2, 2, 4.5 -> 8.5; the mean 5.75
    assert prediction_loss(pred, target).item() == pytest.approx(5.75)
    images = torch.arange(24.0).view(1, 2, 3, 2, 2)                  # frames of any shape
    assert prediction_loss(images, torch.zeros_like(images)).item() == pytest.approx(
        sum((images[0, t] ** 2).mean().item() for t in range(2)))


def test_navigation_loss_is_the_sum_over_steps_of_the_state_mse_to_the_goal():
    h = torch.tensor([[[1.0, 1.0], [0.0, 2.0]],
                      [[3.0, 0.0], [0.0, 0.0]]])                       # (B 2, T 2, H 2)
    goal = torch.tensor([[0.0, 0.0], [1.0, 0.0]])
    # walk 0: 1 + 2 = 3; walk 1: 2 + 0.5 = 2.5; the mean 2.75
    assert state_loss(h, goal).item() == pytest.approx(2.75)


def test_a_prediction_stage_predicts_each_next_frame_from_its_masked_inputs(make_cfg, data_dir):
    """The pretrain stage's training loss is Eq. 4 over the walk's next frames x_1 .. x_T,
    predicted from x_0 .. x_{T-1} with the features the step's mask hides set to zero and the
    walk's own motions, one LSTM step at a time: computed here without the stage."""
    cfg = make_cfg("stage=extend", "modality=hearing")
    torch.manual_seed(0)
    module = instantiate(cfg.stage.module, net=instantiate(cfg.model.net)).eval()
    assert isinstance(module, PredictionStage)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    batch = next(iter(data.train_dataloader()))
    loss = module.training_step(batch, 0)

    net, obs, motions = module.net, batch["obs"], batch["motions"]
    B, T = motions.shape[:2]
    keep = sample_keep_mask(B, T, module.prob_mask, generator=module.mask_generator(0))
    assert not keep.all()
    total, state = torch.zeros(B), None
    with torch.no_grad():
        for t in range(T):
            feature = net.encode("hearing", obs[:, t]) * keep[:, t, None]
            h, state = net.lstm.step(feature, motions[:, t], state)
            total += (net.decode("hearing", h) - obs[:, t + 1]).pow(2).mean(-1)
    assert loss.item() == pytest.approx(total.mean().item(), rel=1e-5)


def test_the_map_stages_prediction_loss_reads_the_next_map_frames():
    torch.manual_seed(0)
    net = toy_net(SharedLSTM(8, 2, 16), nn.Linear(2, 8), nn.Linear(2, 8))
    module = map_stage(net)
    batch = walk_batch(lambda p: p / 10)
    corr = (places(4, 5) / 10, places(4, 5) / 10)
    out = module(batch, torch.Generator().manual_seed(1), corr=corr)
    pred, obs = out["pred"], batch["obs"]
    by_hand = sum((pred[:, t] - obs[:, t + 1]).pow(2).mean(-1) for t in range(obs.shape[1] - 1))
    assert out["pred_loss"].item() == pytest.approx(by_hand.mean().item(), rel=1e-6)
    assert out["loss"].item() == pytest.approx(
        out["pred_loss"].item() + module.method.corr_weight * out["corr_loss"].item(), rel=1e-6)


# --- the correspondence loss -------------------------------------------------------------------


def test_the_correspondence_loss_is_the_mse_of_one_step_map_and_vision_states_of_the_same_places(
        make_cfg):
    """Eq. 5 on the real network and the room's own pairs: L_corr = MSE(h_p^map, h_p^vision),
    the one-step states of the map frame and of the robot's vision at the same place p; the
    pairs the stage reads are the room's senses at its correspondence places."""
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=paper"))
    module.eval()
    spread_batch_norm(module.net)
    where = module.corr_positions
    assert len(where) == 4
    # exact: the same frames rendered twice, in this process
    np.testing.assert_array_equal(module.corr_vision.numpy(), ROOM.vision(where))
    np.testing.assert_array_equal(module.corr_map.numpy(), ROOM.external_map(where))

    batch = next(iter(data.train_dataloader()))
    with torch.no_grad():
        out = module(batch, module.mask_generator(0))
        h_map = module.net.state_of("map", module.corr_map)[0]
        h_vision = module.net.state_of("vision", module.corr_vision)[0]
    expected = (h_map - h_vision).pow(2).mean()
    assert out["corr_loss"].item() == pytest.approx(expected.item(), rel=1e-6)
    # (the same frames paired otherwise give another loss, well beyond the tolerance above)
    crossed = (h_map - h_vision.roll(1, 0)).pow(2).mean()
    assert abs(crossed.item() - expected.item()) > 1e-3 * expected.item()


def test_the_correspondence_loss_alone_lines_the_map_up_with_vision_on_a_toy_network():
    """A toy room: vision's frame at p is p, the map's is p mirrored (x -> -x); both encoders
    linear, the shared LSTM a small random one, frozen. The goal error (a probe fitted on
    one-step vision states, read on one-step map states at places that are not correspondence
    places) starts off as a mirror's; Adam on L_corr alone, on a 5 x 5 grid of places, brings
    it down to the probe's own error."""
    torch.manual_seed(0)
    net = toy_net(SharedLSTM(8, 2, 16), nn.Linear(2, 8), nn.Linear(2, 8))
    module = map_stage(net)
    mirror = torch.tensor([-1.0, 1.0])
    g = torch.linspace(-8, 8, 5)
    grid = torch.stack(torch.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    module.corr_vision, module.corr_map = grid / 8, grid * mirror / 8
    goals = places(200, 3)
    module.goals = {"test": {"positions": goals.numpy(), "vision": goals / 8,
                             "map": goals * mirror / 8}}
    batch = walk_batch(lambda p: p * mirror / 8)
    vision_before = [p.clone() for p in net.encoders["vision"].parameters()]

    before = module.goal_alignment()["goal_error"]
    optimizer = torch.optim.Adam(module.trainable_parameters(), lr=0.03)
    losses = []
    for step in range(300):
        out = module(batch, module.mask_generator(step), corr=module.corr_pairs(step, "corr"))
        optimizer.zero_grad()
        out["corr_loss"].backward()
        optimizer.step()
        losses.append(out["corr_loss"].item())
    after = module.goal_alignment()["goal_error"]

    # vision's own probe error at the goal places: what a perfect map reading would leave
    with torch.no_grad():
        h = net.state_of("vision", goals / 8)[0].numpy()
    from sklearn.linear_model import LinearRegression
    floor = np.linalg.norm(LinearRegression().fit(h, goals).predict(h) - goals.numpy(), axis=1).mean()
    assert before > 3.0                                    # read as the mirror image
    assert losses[-1] < 0.01 * losses[0]
    assert after < 0.1 * before and after < floor + 0.2
    assert all(torch.equal(a, b) for a, b in zip(vision_before, net.encoders["vision"].parameters()))


def test_goal_alignment_reads_constructed_map_states_with_the_vision_probe():
    """Map states that stand for the place itself (error 0), for the place one unit to the
    right (error 1), and for its mirror image (error 2|x|), read by the probe fitted on vision
    states at the same goal places."""
    goals = places(300, 4)

    def error(weight, bias=(0.0, 0.0)):
        net = toy_net(PlaceLSTM(), nn.Identity(), fixed_linear(weight, bias))
        module = map_stage(net)
        module.goals = {"test": {"positions": goals.numpy(), "vision": goals, "map": goals}}
        return module.goal_alignment()["goal_error"]

    assert error([[1.0, 0.0], [0.0, 1.0]]) == pytest.approx(0.0, abs=1e-4)
    assert error([[1.0, 0.0], [0.0, 1.0]], bias=(1.0, 0.0)) == pytest.approx(1.0, abs=1e-4)
    assert error([[-1.0, 0.0], [0.0, 1.0]]) == pytest.approx(
        (2 * goals[:, 0].abs()).mean().item(), rel=1e-4)


# --- navigation --------------------------------------------------------------------------------


def navigate_stage(steps: int = 12, settle: int = 0, seed: int = 0) -> NavigateStage:
    """Navigation on the path integrator: vision's and the map's frame at p are p."""
    torch.manual_seed(seed)
    net = toy_net(PlaceLSTM(), nn.Identity(), nn.Identity())
    return NavigateStage(net, Method(goal_settle_steps=settle), ["navigator"], steps=steps, lr=0.05)


def train_by_internal_simulation(module: NavigateStage, steps: int = 150) -> None:
    """Adam on L_nav alone, on random start and goal places drawn afresh each step."""
    optimizer = torch.optim.Adam(module.trainable_parameters(), lr=module.lr)
    for step in range(steps):
        out = module(places(32, 100 + step), places(32, 1000 + step))
        optimizer.zero_grad()
        out["loss"].backward()
        optimizer.step()


def test_the_navigation_loss_is_the_internal_simulation_by_hand():
    """L_nav (Eq. 7) of the stage: from the start's one-step state the navigator's motions
    m_t = tanh(W (h_goal - h_t) + b) move the state (here: the place it integrates) step by
    step, and the loss sums each step's MSE to the (settled) goal state."""
    module = navigate_stage(steps=5, settle=3)
    start, goal = places(4, 6), places(4, 7)
    out = module(start, goal)
    embed = module.net.lstm.embed
    weight, bias = module.net.navigator.to_motion.weight, module.net.navigator.to_motion.bias
    x, total = start.clone(), torch.zeros(4)
    with torch.no_grad():
        for t in range(5):
            motion = torch.tanh(((goal - x) @ embed) @ weight.T + bias)
            torch.testing.assert_close(out["motions"][:, t], motion)
            x = x + motion
            total += ((x - goal) @ embed).pow(2).mean(-1)
    assert out["loss"].item() == pytest.approx(total.mean().item(), rel=1e-5)
    torch.testing.assert_close(out["goal_h"], goal @ embed)   # settling keeps the place


def test_gen_nav_training_lowers_l_nav_and_brings_the_robot_nearer_its_goal():
    """Trained by internal simulation alone, Gen^nav learns motions that, executed by the
    robot in the room, end near the goal; the untrained one does not."""
    module = navigate_stage(steps=15)
    test_start, test_goal = places(100, 10), places(100, 11)

    def in_the_room():
        with torch.no_grad():
            out = module(test_start, test_goal)
        path = execute(ROOM, test_start.numpy(), out["motions"].numpy())
        return out["loss"].item(), np.linalg.norm(path[:, -1] - test_goal.numpy(), axis=1)

    loss_before, error_before = in_the_room()
    train_by_internal_simulation(module)
    loss_after, error_after = in_the_room()
    start_distance = np.linalg.norm(test_start.numpy() - test_goal.numpy(), axis=1)
    assert loss_after < 0.2 * loss_before
    assert error_after.mean() < 0.2 * error_before.mean() and error_after.mean() < 1.0
    assert (error_after < start_distance).mean() >= 0.95


def test_the_goal_is_read_through_the_map_encoder_so_a_changed_encoder_misleads_navigation():
    """The goal state is the map frame's own (goal_route 'held'): Enc^map's weights changed
    after Gen^nav has learnt, the goal state moves and the robot ends farther from its goal."""
    module = navigate_stage(steps=15)
    module.net.encoders["map"] = fixed_linear([[1.0, 0.0], [0.0, 1.0]])
    train_by_internal_simulation(module)
    start, goal = places(100, 10), places(100, 11)

    def navigated():
        with torch.no_grad():
            out = module(start, goal)
        path = execute(ROOM, start.numpy(), out["motions"].numpy())
        return out["goal_h"], np.linalg.norm(path[:, -1] - goal.numpy(), axis=1).mean()

    goal_h, error = navigated()
    with torch.no_grad():   # the map encoder's weights turned a little
        module.net.encoders["map"].weight.copy_(torch.tensor([[0.8, -0.6], [0.6, 0.8]]))
    moved_h, moved_error = navigated()
    assert (moved_h - goal_h).abs().max() > 0.1
    assert error < 1.0 and moved_error > error + 1.0


def test_the_robot_executes_the_generated_motions_step_by_step_and_the_walls_stop_it():
    start = np.array([[0.0, 0.0], [9.0, -9.0]])
    motions = np.array([[[1.0, 0.5], [-0.5, 1.0], [0.0, -1.0]],
                        [[1.0, -1.0], [1.0, 0.0], [-1.0, 1.0]]])
    path = execute(ROOM, start, motions)
    reach = ROOM.half_size - ROOM.wall_clearance
    expected = [[[0.0, 0.0], [1.0, 0.5], [0.5, 1.5], [0.5, 0.5]],
                [[9.0, -9.0], [min(10.0, reach), -min(10.0, reach)],
                 [reach, -reach], [reach - 1.0, 1.0 - reach]]]
    np.testing.assert_allclose(path, expected, atol=1e-5)


# --- no ground truth reaches training ----------------------------------------------------------


def loss_and_gradients(module, step) -> tuple[torch.Tensor, dict]:
    module.zero_grad()
    loss = step()
    loss.backward()
    return loss.detach(), {n: p.grad.clone() for n, p in module.named_parameters()
                           if p.requires_grad and p.grad is not None}


def with_noise(batch: dict, keys: tuple[str, ...], seed: int = 9) -> dict:
    g = torch.Generator().manual_seed(seed)
    return {**batch, **{k: 20 * torch.rand(batch[k].shape, generator=g) - 10 for k in keys}}


def test_the_map_stage_trains_on_the_map_frames_alone(make_cfg):
    """motion_source=gen (the method): a batch's walk motions and positions replaced by noise
    leave the map stage's losses and gradients exactly as they were; the walk diagnostic, which
    drives the LSTM with the walk's motions, does read them (so the check can see a leak)."""
    def trained(*overrides):
        module, data = stage_on_smoke_data(make_cfg("stage=map", *overrides))
        batch = next(iter(data.train_dataloader()))
        return module, {k: v[:, :4 + (k != "motions")] for k, v in batch.items()}   # 4 steps

    module, batch = trained()
    assert module.diagnostic.motion_source == "gen"
    noisy = with_noise(batch, ("motions", "positions"))
    runs = [loss_and_gradients(m, lambda m=m, b=b: m.training_step(b, 0))
            for m, b in ((copy.deepcopy(module), batch), (copy.deepcopy(module), noisy))]
    (loss, grads), (noisy_loss, noisy_grads) = runs
    # exact: same process, same computation twice; the noise must not enter it at all
    assert torch.equal(loss, noisy_loss)
    assert grads.keys() == noisy_grads.keys() and any(k.startswith("net.encoders.map") for k in grads)
    assert all(torch.equal(grads[k], noisy_grads[k]) for k in grads)

    walk, batch = trained("diagnostic=walk_motion")
    a = copy.deepcopy(walk).training_step(batch, 0)
    b = copy.deepcopy(walk).training_step(with_noise(batch, ("motions", "positions")), 0)
    assert not torch.equal(a, b)


def fit_step(module: NavigateStage, batch: dict) -> torch.Tensor:
    """The navigate stage's training step as fit runs it, on a training split that is `batch`
    alone: its pairs' start and goal states read first (as read_endpoints reads them), then the
    step, which reads them by index."""
    items = [{k: v[i] for k, v in batch.items()} for i in range(len(batch["start"]))]
    module.keep_endpoints("train", items)
    return module.training_step({**batch, "index": torch.arange(len(items))}, 0)


@pytest.mark.parametrize("method", ["paper", "cogmap", "reckoned_goal"])
def test_navigation_trains_on_the_start_vision_and_the_goal_map_alone(make_cfg, method):
    """The goal (and start) positions of a batch replaced by noise leave L_nav and Gen^nav's
    gradients exactly as they were: the goal comes from the goal map image. The vision-goal
    diagnostic renders the goal's position, and so does read it. (The paper's one-step goal
    state: an untrained LSTM run on for T_nav steps forgets its input, and the goal with it.)
    The default's goal, the map frame's own state held and run on, and reckoned_goal's,
    dead-reckoned from a pair, read nothing else either."""
    module, data = stage_on_smoke_data(make_cfg("stage=navigate", f"method={method}"))
    spread_batch_norm(module.net)
    batch = next(iter(data.train_dataloader()))
    noisy = with_noise(batch, ("goal", "start"))
    # (the loss does read the goal: another goal map, another loss)
    other = {**batch, "goal_map": batch["goal_map"].flip(0)}
    assert not torch.equal(fit_step(module, batch), fit_step(module, other))
    (loss, grads), (noisy_loss, noisy_grads) = [
        loss_and_gradients(module, lambda b=b: fit_step(module, b)) for b in (batch, noisy)]
    # exact: same process, same computation twice; the noise must not enter it at all
    assert torch.equal(loss, noisy_loss) and set(grads) == {"net.navigator.to_motion.weight",
                                                            "net.navigator.to_motion.bias"}
    assert all(torch.equal(grads[k], noisy_grads[k]) for k in grads)

    vision = instantiate(make_cfg("stage=navigate", "method=paper",
                                  "diagnostic=vision_goal").stage.module,
                         net=module.net)
    vision._trainer = SimpleNamespace(datamodule=data)
    with torch.no_grad():
        a = vision(batch["start_vision"], vision.goal_input(batch))["loss"]
        b = vision(batch["start_vision"], vision.goal_input(noisy))["loss"]
    assert not torch.equal(a, b)


# --- any method on any schedule ----------------------------------------------------------------


@pytest.fixture(scope="module")
def smoke_batches(data_dir, tmp_path_factory) -> dict[str, dict]:
    """A training batch of the smoke map walks and of the smoke navigation pairs."""
    out = tmp_path_factory.mktemp("batches")
    batches = {}
    for stage in ("map", "navigate"):
        cfg = smoke_cfg(data_dir, out, f"stage={stage}")
        batches[stage] = next(iter(stage_datamodule(cfg, instantiate(cfg.room)).train_dataloader()))
    return batches


@pytest.mark.parametrize("experiment", ["quick", "paper"])
@pytest.mark.parametrize("method", ["cogmap", "dense_pairs", "paper"])
def test_any_method_trains_its_map_and_navigation_on_any_schedule(make_cfg, smoke_batches,
                                                                 experiment, method):
    """Each method's map and navigation stages, built from a schedule's config, train at that
    schedule's settings: Adam at its lr, the trainer for its epochs, the map masked at its rate;
    a step of each (on smoke walks) moves exactly the parts the stage trains."""
    for stage in ("map", "navigate"):
        cfg = make_cfg(f"experiment={experiment}", f"method={method}", f"stage={stage}")
        module, _ = stage_on_smoke_data(cfg)
        assert cfg.method.name == method and cfg.schedule_name == experiment
        entry = cfg.schedule[cfg.stage.schedule_key]
        assert instantiate(cfg.trainer, logger=False, enable_checkpointing=False,
                           enable_progress_bar=False).max_epochs == entry.epochs
        module._trainer = SimpleNamespace(estimated_stepping_batches=10)   # (a cosine schedule)
        optimizer = module.configure_optimizers()
        module._trainer = None
        optimizer = optimizer["optimizer"] if isinstance(optimizer, dict) else optimizer
        assert optimizer.param_groups[0]["lr"] == entry.lr
        if stage == "map":
            assert module.prob_mask == cfg.mask.map
            assert type(module.net.motion_generator).__name__ == \
                cfg.model.net.motion_generator._target_.rsplit(".", 1)[-1]
        before = {k: v.clone() for k, v in module.net.state_dict().items()}
        loss = module.training_step(smoke_batches[stage], 0)
        assert torch.isfinite(loss)
        loss.backward()
        optimizer.step()
        after = module.net.state_dict()
        moved = {k.split(".")[0] if not k.startswith(("encoders", "decoders"))
                 else ".".join(k.split(".")[:2])
                 for k, _ in module.net.named_parameters() if not torch.equal(before[k], after[k])}
        assert moved == set(cfg.stage.module.trainable), stage
