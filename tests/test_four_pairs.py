"""Map reading from the paper's four correspondence pairs: a Gen^m that reads displacement from
the map frames alone, and a map stage whose training never sees where the walk went."""
from __future__ import annotations

import copy

import numpy as np
import torch

from cogmap.models import SoftArgmaxMotionGenerator
from cogmap.sim import Room, random_destination_walk
from cogmap.stages.losses import state_loss
from cogmap.stages.map import consistency_loss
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


# the default method, its walks started from the zero state and half of them at a pair (the
# anchored walks, an option of its own): the walk-start test below covers the method's own start
FOUR_PAIRS = ("method.walk_start=zero", "method.anchored_walks=0.5")


def test_the_four_pairs_map_stage_trains_on_the_map_frames_and_the_pairs_alone(make_cfg):
    """Every option on: a batch's walk motions and positions replaced by noise leave the losses
    and gradients exactly as they were."""
    from tests.test_method import loss_and_gradients, with_noise
    module, data = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS))
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    assert (batch["anchor"] >= 0).any() and (batch["anchor"] < 0).any()
    runs = [loss_and_gradients(m, lambda m=m, b=b: m.training_step(b, 0))
            for m, b in ((copy.deepcopy(module), batch),
                         (copy.deepcopy(module), with_noise(batch, ("motions", "positions"))))]
    (loss, grads), (noisy_loss, noisy_grads) = runs
    # exact: same process, same computation twice; the noise must not enter it at all
    assert torch.equal(loss, noisy_loss)
    assert any(k.startswith("net.motion_generator.to_motion") for k in grads)
    assert all(torch.equal(grads[k], noisy_grads[k]) for k in grads)


def test_anchored_walks_start_at_the_pairs_from_their_vision_state(make_cfg):
    module, data = stage_on_smoke_data(make_cfg("stage=map", *FOUR_PAIRS))
    train = data.load("train")
    places = Room().correspondence_positions
    anchored = train["anchor"][:, 0] >= 0
    assert anchored.sum() == round(0.5 * len(anchored))
    np.testing.assert_allclose(train["positions"][anchored, 0],
                               np.asarray(places, np.float32)[train["anchor"][anchored, 0]])
    assert "anchor" not in data.load("val") and "anchor" not in data.load("test")
    batch = {"anchor": torch.as_tensor(train["anchor"])}
    h, c = module.start_state(batch)
    own_h, own_c = module.net.state_of("vision", module.anchor_vision[batch["anchor"][anchored, 0]])
    torch.testing.assert_close(h[torch.as_tensor(anchored)], own_h)
    assert not h[torch.as_tensor(~anchored)].any() and not c[torch.as_tensor(~anchored)].any()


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
    # held 5 steps, as navigation holds its goal frame: the state after the frame seen 5 times
    held = net.lstm.held_state(f.detach().flatten(0, 1), 5)[0].unflatten(0, (2, 3))
    assert not torch.allclose(held, h)
    # exact: the same held_state call twice, in this process
    assert consistency_loss(net, f.detach(), held.detach(), feed_steps=5).item() == 0.0
    one_by_one = f.detach().flatten(0, 1)
    state = net.lstm.one_step_state(one_by_one)
    for _ in range(4):
        state = net.lstm.step(one_by_one, one_by_one.new_zeros(6, 2), state)[1]
    torch.testing.assert_close(state[0].unflatten(0, (2, 3)), held)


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
    assert module.goal_feed_steps == 3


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
    assert module.goal_route == "from_pair" and module.gain == 1.0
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
            torch.testing.assert_close(h[n], net.lstm.run_on(state, module.goal_settle_steps)[0],
                                       rtol=1e-4, atol=1e-5)
        assert nearest[3] == 3 and motions[3, 3].abs().max() < 1e-5   # the pair's own place
        assert 1.0 < motions.norm(dim=-1).max() < 50 and len(set(nearest.tolist())) > 1
    held = net.settled_state("map", goal_map, 1, module.goal_settle_steps)
    assert not torch.allclose(h, held)   # the other route, the map frame held


def test_walks_started_from_a_pair_start_where_their_first_map_frame_is_read_and_see_no_position(
        make_cfg):
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    assert module.walk_start == "from_pair"
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    module.training_step(batch, 0)   # Gen^m's scale, as a trained one has it
    net = module.net
    with torch.no_grad():
        h, c = module.start_state(batch)
        want_h, want_c = net.state_from_pair("map", batch["obs"][:, 0], module.anchor_vision,
                                             module.anchor_map, module.gain)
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
    module, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap",
                                             "method.goal_route=from_pair",
                                             "method.goal_settle_steps=0"))
    assert module.pair_gain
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
        errors = net.pair_arrival_errors("map", vision, maps, gains)
        assert net.pair_gain("map", vision, maps, gains) == float(gains[errors.argmin()])
        assert module.gain == net.pair_gain("map", vision, maps)
        assert len(set(errors.tolist())) == 4   # the gain changes where the walks arrive
        goal_map = torch.as_tensor(room.external_map(np.array([[2.0, -3.0], [-7.0, 1.0]])))
        torch.testing.assert_close(module.goal_state(goal_map), net.state_from_pair(
            "map", goal_map, vision, maps, module.gain)[0])
        net.motion_generator.to_motion.weight.mul_(0.5)
        torch.testing.assert_close(net.pair_arrival_errors("map", vision, maps, 2 * gains), errors)


def test_the_map_stage_walks_gen_m_motions_times_the_pairs_gain_read_before_every_step(
        make_cfg):
    """pair_gain in the map stage (an option): the gain is the pairs' (CogMap.pair_gain), read
    again before each training step; the walks run on gain x Gen^m's motions (twice the gain
    and half Gen^m's scale walk the same states), and L_pair walks between the pairs at that
    gain."""
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap",
                                                "method.map_pair_gain=true"))
    assert module.pair_gain
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    net = module.net
    module.training_step(batch, 0)   # Gen^m's scale, as a trained one has it
    module.gain = None
    module.on_train_batch_start(batch, 0)
    assert module.gain == net.pair_gain("map", module.anchor_vision, module.anchor_map)
    module.eval()
    keep = torch.ones(batch["obs"].shape[0], 4, dtype=torch.bool)
    with torch.no_grad():
        module.gain = 2.0
        doubled = module({**batch, "keep": keep}, torch.Generator().manual_seed(0))
        pair_doubled = module.pair_loss()
        rms = net.motion_generator.running_rms.clone()
        net.motion_generator.running_rms.copy_(rms / 2)   # Gen^m's motions twice as long
        module.gain = 1.0
        scaled = module({**batch, "keep": keep}, torch.Generator().manual_seed(0))
        pair_scaled = module.pair_loss()
    torch.testing.assert_close(doubled["h"], scaled["h"], rtol=1e-4, atol=1e-5)
    torch.testing.assert_close(pair_doubled, pair_scaled, rtol=1e-4, atol=1e-7)
    torch.testing.assert_close(doubled["motions"] * 2, scaled["motions"], rtol=1e-4, atol=1e-6)
    assert not torch.allclose(doubled["motions"], scaled["motions"])


def test_path_loss_is_the_walks_states_against_its_walk_in_the_dark_and_moves_the_map_encoder(
        make_cfg):
    """L_path: zero for a walk that sees no map frame (it is its own walk in the dark); where it
    sees frames, the squared distance summed over steps from the same walk with no input from
    the same start; its gradient reaches Enc^map, and the dark walk (the target) is not moved."""
    from cogmap.stages.map import path_loss
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    assert module.path_weight > 0
    batch = {k: v[:, :7] if k != "motions" else v[:, :6] for k, v in
             next(iter(data.train_dataloader())).items()}
    net = module.net
    generator = torch.Generator().manual_seed(0)
    none_seen = torch.zeros(batch["obs"].shape[0], 6, dtype=torch.bool)
    # zero up to float32 rounding: the walk and its walk in the dark are two LSTM calls, which
    # another CPU's kernels may round apart
    blind = module({**batch, "keep": none_seen}, generator)["path_loss"]
    torch.testing.assert_close(blind, torch.zeros_like(blind), rtol=0, atol=1e-12)
    out = module({**batch, "keep": ~none_seen}, generator)
    start = module.start_state(batch)
    dark, _ = net.lstm(torch.zeros(*out["h"].shape[:2], net.lstm.feature_size),
                       (module.gain * out["motions"]).detach(), start)
    want = (out["h"] - dark).pow(2).mean(-1).sum(1).mean()
    torch.testing.assert_close(out["path_loss"], want)
    assert out["path_loss"] > 0
    module.zero_grad()
    path_loss(net, out["h"], out["motions"], start).backward()
    encoder = [p.grad for p in net.encoders["map"].parameters() if p.grad is not None]
    assert encoder and any(g.abs().sum() > 0 for g in encoder)


def test_with_a_grid_of_places_every_use_of_the_pairs_reads_the_grid(make_cfg):
    """method.corr_grid n: L_corr, L_pair, the walks' start and the goal's route all read the
    same n x n places, rendered as the room's senses there."""
    from cogmap.data.modules import correspondence_places
    room = Room()
    places = correspondence_places(room, 3)
    assert len(places) == 9
    mapping, _ = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap", "method.corr_grid=3"))
    navigate, _ = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap",
                                               "method.corr_grid=3"))
    np.testing.assert_array_equal(mapping.corr_positions, places)
    # exact: the same frames rendered twice, in this process
    for frames in (mapping.anchor_map, navigate.pair_map, mapping.corr_map):
        np.testing.assert_array_equal(frames.numpy(), room.external_map(places))
    for frames in (mapping.anchor_vision, navigate.pair_vision, mapping.corr_vision):
        np.testing.assert_array_equal(frames.numpy(), room.vision(places))


def test_ordered_pairs_draw_distinct_pairs_of_distinct_places_and_all_when_there_are_no_more():
    from cogmap.models.cogmap_net import ordered_pairs
    i, j = ordered_pairs(4)
    assert len(i) == 12 and (i != j).all()
    assert len({(a, b) for a, b in zip(i.tolist(), j.tolist())}) == 12
    same = ordered_pairs(4, 12, torch.Generator().manual_seed(1))
    assert all(torch.equal(a, b) for a, b in zip(same, (i, j)))   # nothing drawn: every pair
    drawn = ordered_pairs(36, 12, torch.Generator().manual_seed(1))
    pairs = {(a, b) for a, b in zip(*(t.tolist() for t in drawn))}
    assert len(pairs) == 12 and all(a != b and 0 <= a < 36 and 0 <= b < 36 for a, b in pairs)
    again = ordered_pairs(36, 12, torch.Generator().manual_seed(1))
    other = ordered_pairs(36, 12, torch.Generator().manual_seed(2))
    assert all(torch.equal(a, b) for a, b in zip(drawn, again))
    assert not all(torch.equal(a, b) for a, b in zip(drawn, other))


def test_soft_argmax_motions_from_each_frame_to_each_are_the_two_frame_walks_motions():
    """from_each reads each frame once; it gives what Gen^m gives for every two-frame walk
    from a source to a target, in eval mode (what CogMap.motions_from_each relies on)."""
    frames, _ = map_walks(n=2, steps=4)
    sources, targets = frames[0, :3], frames[1]
    generator = SoftArgmaxMotionGenerator()
    generator(frames)   # a training batch sets the running scale
    generator.eval()
    walks = torch.stack([sources.repeat_interleave(5, 0), targets.repeat(3, 1, 1, 1)], 1)
    with torch.no_grad():
        expected = generator(walks)[:, 0].view(3, 5, 2)
        torch.testing.assert_close(generator.from_each(sources, targets), expected,
                                   rtol=1e-5, atol=1e-6)


def test_on_a_dense_grid_l_pair_walks_the_steps_draw_of_pairs_and_the_gain_one_fixed_draw(
        make_cfg):
    """pair_batch k: L_pair at each step walks k ordered pairs of places drawn from (seed,
    step) alone, a different draw at another step; the gain is read on one fixed draw; with the
    four pairs (12 ordered pairs) and k = 12 every pair is walked, as without pair_batch."""
    module, _ = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap", "method.corr_grid=6"))
    assert module.pair_batch == 12 and len(module.anchor_map) == 36
    net = module.net
    net.eval()
    with torch.no_grad():
        for step in (0, 7):
            i, j = module.pair_indices(36, 12, step, "pair")
            expected = net.pair_arrival_error("map", module.anchor_vision, module.anchor_map,
                                              module.gain, (i, j))
            torch.testing.assert_close(module.pair_loss(step), expected)
        assert not torch.equal(module.pair_loss(0), module.pair_loss(7))
        every = net.pair_arrival_error("map", module.anchor_vision, module.anchor_map, 1.0)
        assert not torch.equal(module.pair_loss(0), every)
    assert module.pair_indices(36, 12)[0].tolist() == module.pair_indices(36, 12)[0].tolist()
    four, _ = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap"))
    four.net.eval()
    with torch.no_grad():
        torch.testing.assert_close(four.pair_loss(3), four.net.pair_arrival_error(
            "map", four.anchor_vision, four.anchor_map, four.gain))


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
