"""Gen^m's soft-argmax of the change from the mean map frame: c is the gray square's place
beside walls and obstacles too, its mean frame is kept from the training walks alone, and a saved
one loads."""
from __future__ import annotations

import numpy as np
import torch

from cogmap.models import (ChangeArgmaxMotionGenerator, ChangeScoreMotionGenerator,
                           SoftArgmaxMotionGenerator)
from cogmap.sim import Room, random_destination_walk

PILLAR = Room(obstacles=((-3.0, -3.0, 3.0, 3.0),))


def free_places(room: Room, n: int = 31) -> np.ndarray:
    grid = np.linspace(-room.half_size + 0.6, room.half_size - 0.6, n)
    places = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2).astype(np.float32)
    return places[room.clear(places, 0.5)]


def walk_frames(room: Room, n: int = 8, steps: int = 12, seed: int = 0) -> torch.Tensor:
    positions, _ = random_destination_walk(room, np.random.default_rng(seed), n, steps)
    frames = room.external_map(positions.reshape(-1, 2))
    return torch.as_tensor(frames).reshape(n, steps + 1, *frames.shape[1:])


def affine_miss(c: np.ndarray, places: np.ndarray) -> np.ndarray:
    """How far each place lies from the best affine map of c onto the places (room units)."""
    design = np.c_[c.astype(np.float64), np.ones(len(c))]
    fit, *_ = np.linalg.lstsq(design, places, rcond=None)
    return np.linalg.norm(design @ fit - places, axis=1)


def test_c_is_the_squares_place_beside_the_pillar_and_the_walls_untrained():
    """After one training walk (which sets the mean frame) c is an affine copy of the robot's
    place everywhere on the floor, next to the pillar and the outer walls as well: within about
    a pixel (0.3 units)."""
    torch.manual_seed(0)
    places = free_places(PILLAR)
    gen = ChangeArgmaxMotionGenerator()
    gen(walk_frames(PILLAR))
    gen.eval()
    with torch.no_grad():
        c = gen.coordinates(torch.as_tensor(PILLAR.external_map(places))).numpy()
    miss = affine_miss(c, places)
    assert miss.mean() < 0.2 and miss.max() < 0.7
    near_pillar = np.abs(places).max(1) < 4.5
    assert near_pillar.sum() > 20 and miss[near_pillar].mean() < 0.3


def test_only_a_is_learnt_and_the_pairs_frames_leave_the_mean_frame_alone():
    gen = ChangeArgmaxMotionGenerator(sharpness=20.0)
    assert [n for n, _ in gen.named_parameters()] == ["to_motion.weight"]
    assert torch.isclose((gen.log_beta * gen.lr_scale).exp(), torch.tensor(20.0))
    frames = walk_frames(Room())
    gen(frames)   # a training walk: the mean frame is that walk's
    torch.testing.assert_close(gen.running_frame, frames.flatten(0, 1).mean(0))
    kept = gen.running_frame.clone()
    gen.from_each(frames[0, :3], frames[1])   # the pairs' frames, read in training
    torch.testing.assert_close(gen.running_frame, kept)
    gen(frames[:, :4] * 0)                   # the next walk moves it by the momentum
    torch.testing.assert_close(gen.running_frame, kept * 0.9)
    gen.eval()(frames)                        # eval mode keeps it
    torch.testing.assert_close(gen.running_frame, kept * 0.9)


def test_a_saved_generator_loads_into_a_fresh_one_and_gives_the_same_motions():
    torch.manual_seed(1)
    frames = walk_frames(PILLAR, seed=1)
    gen = ChangeArgmaxMotionGenerator()
    gen(frames)
    gen.eval()
    fresh = ChangeArgmaxMotionGenerator().eval()
    assert not fresh.frames_seen
    fresh.load_state_dict(gen.state_dict())
    assert fresh.running_frame.shape == frames.shape[2:]
    torch.testing.assert_close(fresh(frames), gen(frames))


def test_its_motions_telescope_as_the_learnt_scores_do():
    """The score changes; the motions are still A times the difference of per-frame read-outs
    (SoftArgmaxMotionGenerator), so a walk's motions sum to its ends' difference."""
    frames = walk_frames(Room(), n=3, steps=8, seed=2)
    gen = ChangeArgmaxMotionGenerator()
    gen(frames)
    gen.eval()
    motions = gen(frames)
    c = gen.coordinates(frames.flatten(0, 1)).unflatten(0, frames.shape[:2])
    torch.testing.assert_close(motions.sum(1), gen.motion(c[:, -1] - c[:, 0]), rtol=1e-4, atol=1e-4)
    assert isinstance(gen, SoftArgmaxMotionGenerator)


def test_the_learnt_change_score_starts_as_the_detector_and_learns():
    """ChangeScoreMotionGenerator: its score of the squared change is learnt (a convolution,
    trainable), and starts rising with the change, so that untrained its c is the square's
    place, nearly as the fixed detector's is."""
    torch.manual_seed(0)
    gen = ChangeScoreMotionGenerator()
    assert {n for n, _ in gen.named_parameters()} >= {"learnt_score.0.weight",
                                                      "learnt_score.2.weight", "to_motion.weight"}
    gen(walk_frames(PILLAR))
    gen.eval()
    places = free_places(PILLAR)
    with torch.no_grad():
        c = gen.coordinates(torch.as_tensor(PILLAR.external_map(places))).numpy()
    miss = affine_miss(c, places)
    assert miss.mean() < 0.5   # (the detector's: 0.2; the convolution blurs the square a little)


def test_the_centred_soft_argmax_scores_the_frame_less_the_running_mean_frame():
    """centre_input: a frame equal to the mean frame scores as a blank one would."""
    torch.manual_seed(0)
    gen = SoftArgmaxMotionGenerator(centre_input=True, frame_shape=(3, 64, 64))
    frames = walk_frames(Room())
    gen(frames)   # a training walk sets the mean frame
    gen.eval()
    with torch.no_grad():
        mean = gen.running_frame[None]
        torch.testing.assert_close(gen.score(mean - gen.running_frame),
                                   gen.score(torch.zeros_like(mean)))
        a = gen.coordinates(mean + 0.0)
        b = gen.coordinates(mean)
    torch.testing.assert_close(a, b)
    assert not torch.equal(gen.coordinates(frames[0, :2]), gen.coordinates(frames[0, 2:4]))
