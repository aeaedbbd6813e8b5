"""What cogmap's method reads from the correspondence places alone (conf/method/cogmap.yaml):
L_pair's arrival error between the places, the gain on Gen^m's motions at which walks between
them arrive best, and dead reckoning from the nearest place. None reads a position: the places'
vision and map frames are the only link between map and vision. Each takes the network first;
`pair_vision` and `pair_frames` (K, *shape) are the places as the robot's vision and the map
render them."""
from __future__ import annotations

import torch
from torch import nn

from cogmap.models.shared_lstm import State


def ordered_pairs(k: int, count: int | None = None,
                  generator: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """Indices (i, j) of every ordered pair of k places, i != j; with count, `count` of them
    drawn without replacement by `generator` (all of them where there are no more)."""
    i, j = torch.meshgrid(torch.arange(k), torch.arange(k), indexing="ij")
    i, j = i[i != j], j[i != j]
    if count is None or count >= len(i):
        return i, j
    chosen = torch.randperm(len(i), generator=generator)[:count]
    return i[chosen], j[chosen]


def pair_arrival_error(net: nn.Module, modality: str, pair_vision: torch.Tensor,
                       pair_frames: torch.Tensor, gain: float = 1.0,
                       pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
    """L_pair's measure: from each correspondence place's vision state, the LSTM walks
    gain x Gen^m's motion to each other place in the dark; the mean squared distance of
    where it arrives from where that place's vision state, run on as long, stands.
    pairs: the ordered pairs (i, j) of places walked (default: every one, ordered_pairs)."""
    return pair_arrival_errors(net, modality, pair_vision, pair_frames, [gain], pairs)[0]


def pair_arrival_errors(net: nn.Module, modality: str, pair_vision: torch.Tensor,
                        pair_frames: torch.Tensor, gains,
                        pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
    """pair_arrival_error at each of the gains (G,): Gen^m and the vision states read once,
    the walks at every gain taken as one batch."""
    i, j = ordered_pairs(len(pair_frames)) if pairs is None else pairs
    i, j = i.to(pair_frames.device), j.to(pair_frames.device)
    motion = net.motion_between(modality, pair_frames[i], pair_frames[j])
    start, end = net.state_of("vision", pair_vision[i]), net.state_of("vision", pair_vision[j])
    gains = torch.as_tensor(gains, dtype=motion.dtype, device=motion.device).view(-1, 1, 1)
    count = len(gains)
    each = lambda state: tuple(s.repeat(count, 1) for s in state)   # noqa: E731
    (h, _), steps = net.lstm.walk_in_the_dark(each(start), (gains * motion).flatten(0, 1))
    target, _ = net.lstm.run_each(each(end), h.new_zeros(len(h), motion.shape[-1]), steps)
    return (h - target).pow(2).view(count, -1).mean(-1)


def pair_gain(net: nn.Module, modality: str, pair_vision: torch.Tensor, pair_frames: torch.Tensor,
              gains: torch.Tensor | None = None,
              pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> float:
    """The gain on Gen^m's motions at which walks between the correspondence places arrive
    best (pair_arrival_error), from a grid of gains (default: 0.25 to 4, 4 % apart):
    Gen^m's scale read from the pairs alone, with every part in eval mode and no gradient.
    pairs: the ordered pairs walked (default: every one)."""
    gains = torch.exp(torch.linspace(-1.386, 1.386, 71)) if gains is None else gains
    modes = {m: m.training for m in net.modules()}
    net.eval()
    try:
        with torch.no_grad():
            errors = pair_arrival_errors(net, modality, pair_vision, pair_frames, gains, pairs)
    finally:
        for m, mode in modes.items():
            m.train(mode)
    return float(gains[int(errors.argmin())])


# Above this many places, dead reckoning is read only with a Gen^m whose motion is a difference of
# per-frame read-outs (`from_each`): any other reads every (place, frame) pair of map frames, and
# from the 400 places of a 20 x 20 grid to 400 goals that is 160,000 pairs.
PLACES_FOR_ANY_GEN = 16


def can_dead_reckon(net: nn.Module, places: int) -> bool:
    """Whether `state_from_pair` from this many places is cheap enough to measure each epoch."""
    return places <= PLACES_FOR_ANY_GEN or hasattr(net.motion_generator, "from_each")


def state_from_pair(net: nn.Module, modality: str, x: torch.Tensor, pair_vision: torch.Tensor,
                    pair_frames: torch.Tensor, gain: float = 1.0) -> State:
    """Where the frames x (N, *shape) of `modality` (the map) put the robot, read from a
    place it knows: Gen^m's motion from each correspondence place's frame (pair_frames
    (K, *shape)) to x; from the nearest pair by that motion's length, the LSTM walks the
    motion in the dark from that place's vision state (pair_vision (K, *shape)). gain scales
    Gen^m's motion (pair_gain)."""
    n = len(x)
    from_each = net.motions_from_each(modality, pair_frames, x)
    nearest = from_each.norm(dim=-1).argmin(0)
    motion = gain * from_each[nearest, torch.arange(n, device=x.device)]
    # (each pair's vision state once, then one per frame: the frames may be many)
    h, c = net.state_of("vision", pair_vision)
    return net.lstm.walk_in_the_dark((h[nearest], c[nearest]), motion)[0]
