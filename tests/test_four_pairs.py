"""Map reading from the paper's four correspondence pairs: a Gen^m that reads displacement from
the map frames alone, and a map stage whose training never sees where the walk went."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from cogmap.method.pairs import pair_arrival_error, pair_arrival_errors, pair_gain, state_from_pair
from cogmap.models import SoftArgmaxMotionGenerator
from cogmap.sim import Room, random_destination_walk
from cogmap.stages.losses import state_loss
from cogmap.stages.map import consistency_loss, goal_loss
from tests.conftest import stage_on_smoke_data


def map_walks(n=6, steps=12, seed=0):
    room = Room()
    positions, _ = random_destination_walk(room, np.random.default_rng(seed), n, steps)
    frames = room.external_map(positions.reshape(-1, 2)).reshape(n, steps + 1, 3, 64, 64)
    return torch.as_tensor(frames), positions


def test_soft_argmax_motions_are_about_a_robot_step_long_whatever_the_scale_of_c():
    """With its score untrained, c moves by a small fraction of the image per step; divided by
    the batch's root mean square the motions are about as long as the robot's steps (A starts
    orthogonal), and eval mode divides by the running estimate instead."""
    torch.manual_seed(0)
    frames, _ = map_walks()
    gen = SoftArgmaxMotionGenerator()
    motions = gen(frames).detach().numpy()
    assert abs(np.sqrt((motions ** 2).sum(-1).mean()) - 1.0) < 1e-4
    assert 0 < gen.running_rms < 1e-2
    gen.eval()
    torch.testing.assert_close(gen(frames), torch.as_tensor(motions), rtol=1e-5, atol=1e-5)
    gen.running_rms.mul_(2.0)
    torch.testing.assert_close(gen(frames), torch.as_tensor(motions) / 2, rtol=1e-5, atol=1e-5)


def test_soft_argmax_motions_telescope_and_cannot_code_absolute_place():
    torch.manual_seed(1)
    frames, _ = map_walks(n=3, steps=8, seed=1)
    gen = SoftArgmaxMotionGenerator().eval()
    gen.running_rms.fill_(0.01)
    motions = gen(frames)
    c = gen.coordinates(frames.flatten(0, 1)).unflatten(0, frames.shape[:2])
    ends = gen.to_motion(c[:, -1] - c[:, 0]) / 0.01 * gen.lr_scale
    torch.testing.assert_close(motions.sum(1), ends, rtol=1e-4, atol=1e-4)
    # the same two frames give the same motion wherever they sit in a walk
    swapped = torch.stack([frames[:, 3], frames[:, 4]], 1)
    torch.testing.assert_close(gen(swapped)[:, 0], motions[:, 3], rtol=1e-5, atol=1e-5)


def test_soft_argmax_finds_a_square_it_is_told_to_score():
    """A score that responds to the square alone puts c on the square: the coordinates move by
    the square's displacement in image units."""
    gen = SoftArgmaxMotionGenerator(channels=1)
    with torch.no_grad():
        first, _, second = gen.score
        first.weight.zero_(), first.bias.zero_(), second.weight.zero_(), second.bias.zero_()
        first.weight[0, :, 1, 1] = 1.0         # the pixel's brightness
        second.weight[0, 0, 1, 1] = 1.0
        gen.log_beta.fill_(np.log(50.0) / gen.lr_scale)
    frames = torch.zeros(2, 3, 64, 64)
    frames[0, :, 10:12, 20:22] = 1.0
    frames[1, :, 30:32, 40:42] = 1.0
    c = gen.coordinates(frames)
    step = 2.0 / 63
    torch.testing.assert_close(c[1] - c[0], torch.tensor([20 * step, 20 * step]), rtol=0.02, atol=0.02)


# the default method, its walks started from the zero state: the walk-start test below covers
# the method's own start
FOUR_PAIRS = ("method.walk_start=zero",)


def test_the_four_pairs_map_stage_trains_on_the_map_frames_and_the_pairs_alone(make_cfg):
    """Every option on: a batch's walk motions and positions replaced by noise leave the losses
    and gradients exactly as they were."""
    from tests.test_method import loss_and_gradients, with_noise
    module, data = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS))
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    runs = [loss_and_gradients(m, lambda m=m, b=b: m.training_step(b, 0))
            for m, b in ((copy.deepcopy(module), batch),
                         (copy.deepcopy(module), with_noise(batch, ("motions", "positions"))))]
    (loss, grads), (noisy_loss, noisy_grads) = runs
    # exact: same process, same computation twice; the noise must not enter it at all
    assert torch.equal(loss, noisy_loss)
    assert any(k.startswith("net.motion_generator.to_motion") for k in grads)
    assert all(torch.equal(grads[k], noisy_grads[k]) for k in grads)


def test_consistency_loss_is_zero_where_one_step_states_are_the_walks_and_moves_the_encoder_only(
        make_cfg):
    module, data = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS))
    net = module.net
    f = torch.randn(2, 3, net.lstm.feature_size)
    h = net.lstm.one_step_state(f.flatten(0, 1))[0].unflatten(0, (2, 3)).detach()
    assert consistency_loss(net, f, h).item() == 0.0   # exact: the same one-step call twice
    moved = h + 0.1
    loss = consistency_loss(net, f.requires_grad_(True), moved.requires_grad_(True))
    loss.backward()
    assert moved.grad is None and f.grad.abs().sum() > 0   # the walk's states are the target
    torch.testing.assert_close(loss, state_loss(net.lstm.one_step_state(f.flatten(0, 1))[0]
                                                .unflatten(0, (2, 3)), moved.detach()))


def test_goal_loss_reads_frames_as_the_goal_is_read_and_moves_the_encoder_only(make_cfg):
    """L_goal: each frame's features held 2 steps, run on 3 in the dark (the goal's reading,
    settled_state), against a fixed target; zero where the target is that state, and its
    gradient reaches the features, never the target."""
    module, _ = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS))
    net = module.net.eval()
    frames = torch.rand(5, 3, 64, 64)
    with torch.no_grad():
        f = net.encode("map", frames)
        settled = net.settled_state("map", frames, 2, 3)
    assert goal_loss(net, f, settled, 2, 3).item() == 0.0   # exact: the same calls twice
    moved = (settled + 0.1).requires_grad_(True)
    f = f.clone().requires_grad_(True)
    loss = goal_loss(net, f, moved, 2, 3)
    loss.backward()
    assert moved.grad is None and f.grad.abs().sum() > 0
    # summed over the frames: five frames 0.1 off in every unit
    torch.testing.assert_close(loss, torch.tensor(5 * 0.01), rtol=1e-4, atol=1e-6)


def test_goal_loss_is_off_when_the_stage_is_told_no_correspondence(make_cfg):
    """L_goal reads the pairs (its target is dead reckoning from them): with correspondence
    off the method is told nothing, and the map stage logs no goal_loss."""
    module, data = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS,
                                                "method.goal_weight=5", "ablation=no_corr"))
    assert module.method.goal_weight == 0.0
    batch = next(iter(data.train_dataloader()))
    out = module(batch, torch.Generator().manual_seed(0))
    assert "goal_loss" not in out


def test_a_held_goal_state_is_the_frame_seen_step_after_step(make_cfg):
    """held_state(k): the LSTM stepped k times on the frame's features with zero motion, from
    zeros (k = 1: the one-step state of Eq. 5), as navigation's goal_feed_steps uses it."""
    module, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap",
                                             "method.goal_feed_steps=3"))
    net = module.net.eval()
    frames = torch.rand(2, 3, 64, 64)
    with torch.no_grad():
        for a, b in zip(net.held_state("map", frames, 1), net.state_of("map", frames)):
            torch.testing.assert_close(a, b)
        f = net.encode("map", frames)
        state = None
        for _ in range(3):
            _, state = net.lstm.step(f, f.new_zeros(2, 2), state)
        for a, b in zip(net.held_state("map", frames, 3), state):
            torch.testing.assert_close(a, b)
    assert module.method.goal_feed_steps == 3


def test_walking_in_the_dark_is_the_motion_cut_into_unit_steps_with_no_input(make_cfg):
    module, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap"))
    lstm = module.net.lstm
    start = (torch.randn(3, lstm.hidden_size), torch.randn(3, lstm.hidden_size))
    motion = torch.tensor([[2.5, 0.0], [0.3, -0.4], [0.0, 0.0]])
    with torch.no_grad():
        (h, c), steps = lstm.walk_in_the_dark(start, motion)
        # 2.5 units need three steps of at most a unit, 0.5 one, none one (of no motion)
        assert steps.tolist() == [3, 1, 1]
        for b, n in enumerate((3, 1, 1)):
            state = (start[0][b:b + 1], start[1][b:b + 1])
            for _ in range(n):
                _, state = lstm.step(torch.zeros(1, lstm.feature_size), motion[b:b + 1] / n, state)
            torch.testing.assert_close(h[b:b + 1], state[0])
            torch.testing.assert_close(c[b:b + 1], state[1])
        # each item's walk is its own, whatever shares its batch
        alone, _ = lstm.walk_in_the_dark((start[0][1:2], start[1][1:2]), motion[1:2])
        torch.testing.assert_close(alone[0], h[1:2])


def test_a_goal_read_from_a_pair_walks_gen_m_motion_from_the_nearest_pairs_vision_state(make_cfg):
    """goal_route=from_pair: the goal map's state is the LSTM walked, in the dark, along Gen^m's
    motion from the correspondence place whose map frame is nearest by that motion, starting
    from that place's vision state; at a pair's own place the motion is zero and the goal is
    that place's vision state, one dark step on. No goal position is read."""
    # (unsettled: a small untrained LSTM settles every state to one fixed point)
    module, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap",
                                             "method.goal_route=from_pair",
                                             "method.goal_settle_steps=0",
                                             "method.pair_gain=false"))
    assert module.method.goal_route == "from_pair" and module.gain == 1.0
    net = module.net.eval()
    room = Room()
    pairs = np.asarray(room.correspondence_positions, np.float32)
    goals = np.array([[4.0, 4.5], [-6.0, 5.0], [3.0, -4.0], pairs[3]], np.float32)
    goal_map = torch.as_tensor(room.external_map(goals))
    with torch.no_grad():
        # an untrained Gen^m's scale is arbitrary: make its motions a few units long, as a
        # trained one's are, so that the LSTM is not saturated
        scale = net.motion_between("map", module.pair_map[:1].expand_as(goal_map), goal_map)
        rms = net.motion_generator.running_rms.clamp_min(1e-12)   # (0 before any training)
        net.motion_generator.running_rms.copy_(rms * scale.norm(dim=-1).max() / 4)
        h = module.goal_state(goal_map)
        motions = torch.stack([net.motion_between("map", module.pair_map[k].expand_as(goal_map),
                                                  goal_map) for k in range(len(pairs))])
        nearest = motions.norm(dim=-1).argmin(0)
        for n in range(len(goals)):
            start = net.state_of("vision", module.pair_vision[nearest[n]][None])
            steps = int(motions[nearest[n], n].norm().ceil().clamp(1, 50))
            state = start
            for _ in range(steps):
                _, state = net.lstm.step(torch.zeros(1, net.lstm.feature_size),
                                         motions[nearest[n], n][None] / steps, state)
            settled = net.lstm.run_on(state, module.method.goal_settle_steps)[0]
            torch.testing.assert_close(h[n], settled, rtol=1e-4, atol=1e-5)
        assert nearest[3] == 3 and motions[3, 3].abs().max() < 1e-5   # the pair's own place
        assert 1.0 < motions.norm(dim=-1).max() < 50 and len(set(nearest.tolist())) > 1
    held = net.settled_state("map", goal_map, 1, module.method.goal_settle_steps)
    assert not torch.allclose(h, held)   # the other route, the map frame held


def test_walks_started_from_a_pair_start_where_their_first_map_frame_is_read_and_see_no_position(
        make_cfg):
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    assert module.method.walk_start == "from_pair"
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    module.training_step(batch, 0)   # Gen^m's scale, as a trained one has it
    net = module.net
    with torch.no_grad():
        h, c = module.start_state(batch)
        want_h, want_c = state_from_pair(net, "map", batch["obs"][:, 0], module.anchor_vision,
                                             module.anchor_map)
    torch.testing.assert_close(h, want_h)
    torch.testing.assert_close(c, want_c)
    assert h.abs().sum() > 0 and not torch.allclose(h[0], h[1])
    from tests.test_method import loss_and_gradients, with_noise
    runs = [loss_and_gradients(m, lambda m=m, b=b: m.training_step(b, 1))
            for m, b in ((copy.deepcopy(module), batch),
                         (copy.deepcopy(module), with_noise(batch, ("motions", "positions"))))]
    (loss, grads), (noisy_loss, noisy_grads) = runs
    # exact: same process, same computation twice; the noise must not enter it at all
    assert torch.equal(loss, noisy_loss) and all(torch.equal(grads[k], noisy_grads[k]) for k in grads)


def test_the_pair_gain_is_where_walks_between_the_pairs_arrive_best_and_the_goal_walks_with_it(
        make_cfg):
    """pair_gain reads Gen^m's scale from the pairs alone: the grid's gain of least
    pair_arrival_error; a gain multiplies the motion walked (halve Gen^m and twice the gain
    walks the same); the navigate stage's goal walks Gen^m's motion times its gain."""
    module, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=reckoned_goal"))
    assert module.method.pair_gain
    net, room = module.net.eval(), Room()
    vision, maps = module.pair_vision, module.pair_map
    with torch.no_grad():
        # an untrained Gen^m's scale is arbitrary: make its motions a few units long, as a
        # trained one's are, so that the LSTM is not saturated; then read the pairs again
        rms = net.motion_generator.running_rms.clamp_min(1e-12)
        scale = net.motion_between("map", maps[[0, 0, 1]], maps[[1, 3, 2]])
        net.motion_generator.running_rms.copy_(rms * scale.norm(dim=-1).max() / 10)
        module.read_pairs(room)
        gains = torch.tensor([0.5, 1.0, 2.0, 4.0])
        errors = pair_arrival_errors(net, "map", vision, maps, gains)
        assert pair_gain(net, "map", vision, maps, gains) == float(gains[errors.argmin()])
        assert module.gain == pair_gain(net, "map", vision, maps)
        assert len(set(errors.tolist())) == 4   # the gain changes where the walks arrive
        goal_map = torch.as_tensor(room.external_map(np.array([[2.0, -3.0], [-7.0, 1.0]])))
        torch.testing.assert_close(module.goal_state(goal_map), state_from_pair(
            net, "map", goal_map, vision, maps, module.gain)[0])
        net.motion_generator.to_motion.weight.mul_(0.5)
        torch.testing.assert_close(pair_arrival_errors(net, "map", vision, maps, 2 * gains), errors)


@pytest.mark.slow   # a dense grid's map stage built and stepped
def test_on_a_dense_grid_l_pair_walks_the_steps_draw_of_pairs_and_the_gain_one_fixed_draw(
        make_cfg):
    """pair_batch k: L_pair at each step walks k ordered pairs of places drawn from (seed,
    step) alone, a different draw at another step; the gain is read on one fixed draw; with the
    four pairs (12 ordered pairs) and k = 12 every pair is walked, as without pair_batch."""
    module, _ = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap", "method.corr_grid=6"))
    assert module.method.pair_batch == 12 and len(module.anchor_map) == 36
    net = module.net
    net.eval()
    with torch.no_grad():
        for step in (0, 7):
            i, j = module.pair_indices(36, 12, step, "pair")
            expected = pair_arrival_error(net, "map", module.anchor_vision, module.anchor_map,
                                         1.0, (i, j))
            torch.testing.assert_close(module.pair_loss(step), expected)
        assert not torch.equal(module.pair_loss(0), module.pair_loss(7))
        every = pair_arrival_error(net, "map", module.anchor_vision, module.anchor_map, 1.0)
        assert not torch.equal(module.pair_loss(0), every)
    assert module.pair_indices(36, 12)[0].tolist() == module.pair_indices(36, 12)[0].tolist()
    four, _ = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    four.net.eval()
    with torch.no_grad():
        torch.testing.assert_close(four.pair_loss(3), pair_arrival_error(four.net, 
            "map", four.anchor_vision, four.anchor_map))


def test_l_pair_and_the_walks_start_leave_the_map_encoders_batch_norm_statistics_alone(make_cfg):
    """Gen^m's motions between pairs and from a pair to a walk's first frame read the frames
    alone: the map encoder's running statistics are those of the walks it encodes, not of the
    pair frames (which would shift what it reads in eval mode)."""
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    batch = next(iter(data.train_dataloader()))
    module.train()
    encoder = module.net.encoders["map"]
    before = {k: v.clone() for k, v in encoder.state_dict().items()}
    module.pair_loss(0)
    module.start_state(batch)
    for key, value in encoder.state_dict().items():
        assert torch.equal(value, before[key]), key


def test_navigation_starts_from_the_start_frame_held_and_run_on_as_the_method_says(make_cfg):
    """start_feed_steps and start_settle_steps: the start's vision frame seen that many steps
    (zero motion, from zeros), then run on without input; at 1 and 0 the one-step state of Eq. 5.
    The internal simulation starts there (its first state is one step on from it)."""
    frames = torch.rand(3, 3, 16, 64)
    starts = {}
    for feed, settle in ((1, 0), (2, 3)):
        module, _ = stage_on_smoke_data(make_cfg(
            "stage=navigate", "method=cogmap", f"method.start_feed_steps={feed}",
            f"method.start_settle_steps={settle}"))
        net = module.net.eval()
        with torch.no_grad():
            starts[feed] = module.start_state(frames)
            out = module(frames, torch.rand(3, 3, 64, 64))
            torch.testing.assert_close(out["start_h"], starts[feed][0])
            first = net.lstm.step(torch.zeros(3, net.lstm.feature_size), out["motions"][:, 0],
                                  starts[feed])[0]
            torch.testing.assert_close(out["h"][:, 0], first)
            if feed == 1:
                for a, b in zip(starts[feed], net.state_of("vision", frames)):
                    torch.testing.assert_close(a, b)
            else:   # held two steps, then three steps of no input and no motion
                f = net.encode("vision", frames)
                state = None
                for features in (f, f, *[torch.zeros_like(f)] * 3):
                    _, state = net.lstm.step(features, f.new_zeros(3, 2), state)
                for a, b in zip(starts[feed], state):
                    torch.testing.assert_close(a, b)
    assert (starts[1][0] - starts[2][0]).abs().max() > 1e-3   # (the same network: same seed)


def test_training_reads_each_pairs_endpoint_states_computed_once_as_they_are_per_batch(make_cfg):
    """The training and validation steps read the start and goal states computed once per pair
    as the stage was set up; they are the states the forward pass computes from the batch's own
    frames (to float tolerance: a frame's encoding differs in its last bits with the frames
    encoded beside it)."""
    module, data = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap"))
    for split, loader in (("train", data.train_dataloader()), ("val", data.val_dataloader())):
        batch = next(iter(loader))
        with torch.no_grad():
            cached = module.simulate_pairs(batch, split)
            fresh = module(batch["start_vision"], module.goal_input(batch))
        for key in ("start_h", "goal_h", "h", "motions", "loss"):
            torch.testing.assert_close(cached[key], fresh[key], rtol=1e-4, atol=1e-5)
