"""Gen^m that learns where the map's square is (KeypointMotionGenerator): its score is taught by
L_key alone, from the map frames alone, and finds the square from a random start."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from cogmap.models import KeypointMotionGenerator
from cogmap.sim import Room, random_destination_walk


def map_frames(room: Room, n: int, steps: int, seed: int):
    positions, _ = random_destination_walk(room, np.random.default_rng(seed), n, steps)
    frames = room.external_map(positions.reshape(-1, 2)).reshape(n, steps + 1, 3, 64, 64)
    return torch.as_tensor(frames), positions


def affine_miss(c: np.ndarray, positions: np.ndarray) -> float:
    """Mean distance (room units) of the positions from the best affine map of c."""
    x = np.c_[c, np.ones(len(c))]
    w, *_ = np.linalg.lstsq(x, positions, rcond=None)
    return float(np.linalg.norm(positions - x @ w, axis=1).mean())


def test_only_l_key_teaches_the_score_and_it_never_teaches_a():
    torch.manual_seed(0)
    gen = KeypointMotionGenerator()
    frames, _ = map_frames(Room(), 2, 4, 0)
    motions = gen(frames)
    motions.sum().backward()
    assert all(p.grad is None for p in gen.score.parameters())   # c is cut from the score
    assert gen.to_motion.weight.grad.abs().sum() > 0
    gen.zero_grad()
    gen.own_loss(frames.flatten(0, 1)).backward()
    assert gen.stamp.grad.abs().sum() > 0   # the stamp starts blank: it learns first
    with torch.no_grad():
        gen.stamp.fill_(0.01)
    gen.zero_grad()
    gen.own_loss(frames.flatten(0, 1)).backward()
    assert gen.score[0].weight.grad.abs().sum() > 0
    # exact: A is not in L_key's graph, so its gradient is none (or zeros from zero_grad)
    assert gen.to_motion.weight.grad is None or gen.to_motion.weight.grad.abs().sum() == 0


def test_l_key_is_least_with_the_softmax_on_the_square():
    """With the stamp the square's change, a softmax on the square draws the frame's change
    better than drawing nothing does, and the same softmax elsewhere worse."""
    room = Room()
    gen = KeypointMotionGenerator(stamp_size=7)
    frames = torch.as_tensor(room.external_map(np.array([[2.0, -3.0], [-6.0, 4.0]])))
    walks, _ = map_frames(room, 10, 20, 1)
    with torch.no_grad():
        gen.update_running_frame(walks)
        change = frames - gen.running_frame
        centre = [tuple(int(i) for i in np.unravel_index(change[k].abs().sum(0).argmax(), (64, 64)))
                  for k in range(2)]
        patch = change[0, :, centre[0][0] - 3:centre[0][0] + 4, centre[0][1] - 3:centre[0][1] + 4]
        # (flipped: conv2d correlates, so a softmax all on one pixel draws the stamp turned)
        gen.stamp.copy_(patch.flip(-2, -1)[:, None] / gen.lr_scale)

    del gen.score   # the score set by hand below

    def loss_with_peak_at(pixel):
        scores = torch.full((1, 1, 64, 64), -50.0)
        scores[0, 0, pixel[0], pixel[1]] = 50.0
        gen.score = lambda x: scores.expand(len(x), -1, -1, -1)
        return gen.own_loss(frames[:1]).item()

    on_square, elsewhere = loss_with_peak_at(centre[0]), loss_with_peak_at(centre[1])
    with torch.no_grad():
        gen.stamp.zero_()
    nothing = loss_with_peak_at(centre[0])
    assert on_square < nothing < elsewhere


@pytest.mark.slow
def test_from_a_random_start_the_score_finds_the_square_beside_a_pillar():
    """Trained on L_key alone for 60 steps of the pillar room's map walks (no position read),
    c follows the square: the best affine map from c to the place misses by well under half a
    unit, less than half of what it missed at the start."""
    torch.manual_seed(0)
    room = Room(obstacles=[[-3.0, -3.0, 3.0, 3.0]])
    gen = KeypointMotionGenerator()
    optimiser = torch.optim.Adam(gen.parameters(), lr=1e-3)
    held_out, positions = map_frames(room, 8, 15, 99)

    def miss():
        with torch.no_grad():
            c = gen.eval().coordinates(held_out.flatten(0, 1)).numpy()
        gen.train()
        return affine_miss(c, positions.reshape(-1, 2))

    before = miss()
    for step in range(60):
        frames, _ = map_frames(room, 8, 15, step)
        gen(frames)
        loss = gen.own_loss(frames.flatten(0, 1))
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    after = miss()
    assert after < 0.4 and after < 0.5 * before
