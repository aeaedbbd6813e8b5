"""A Gen^m whose soft-argmax scores what a map frame shows that the mean map frame does not
(ours, not the paper's): SoftArgmaxMotionGenerator with its learnt score replaced by

    k(x) = sum_channels (x - x_mean)^2,     c(x) = sum_ij softmax_ij(beta * k(x)) (u_j, v_i),

x_mean the map frames' running mean (a buffer, kept from the training walks as batch norm keeps
its statistics), beta a fixed sharpness; m_t = A (c(x_{t+1}) - c(x_t)) as before.

Why: every map frame draws the same plan and only the gray square moves, so the frame less the
mean frame is the square alone (the plan cancels, the square's faint trace in the mean aside),
and c is the square's position at every place, beside a wall or an obstacle as on open floor.
A learnt score has the whole plan to respond to: trained, it puts about 1 % of the softmax on
the square, so c is nearly the image's mean, and where the square covers the drawn walls it
hides pixels the score weighs, which moves c off the square (docs/findings.md). What is learnt
here is A alone, and the pairs fix it, as before.
"""
import math
from collections.abc import Sequence

import torch

from cogmap.models.soft_argmax_generator import SoftArgmaxMotionGenerator


class ChangeArgmaxMotionGenerator(SoftArgmaxMotionGenerator):
    reads = "frames"

    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2,
                 frame_shape: Sequence[int] = (3, 64, 64), sharpness: float = 30.0,
                 momentum: float = 0.1, lr_scale: float = 30.0):
        frame_shape = tuple(int(n) for n in frame_shape)
        super().__init__(feature_size, hidden_size, motion_size, frame_shape[0],
                         momentum=momentum, lr_scale=lr_scale, centre_input=True,
                         frame_shape=frame_shape)
        del self.score   # nothing of the frame is learnt: the change from the mean is the score
        if not float(sharpness) > 0:
            raise ValueError(f"sharpness must be > 0, got {sharpness!r}")
        # The sharpness is fixed, not learnt: learnt, it runs off to either end (a softmax so
        # flat that c stops moving, or so sharp that c jumps from pixel to pixel) on some seeds.
        del self.log_beta   # (stored divided by lr_scale, as the parent reads it)
        self.register_buffer("log_beta", torch.tensor(math.log(float(sharpness)) / self.lr_scale))

    def score(self, change: torch.Tensor) -> torch.Tensor:
        """Frames less the running mean frame (N, C, H, W) -> one score per pixel (N, 1, H, W):
        their squared change (before any training walk the mean is zero: then each frame's own
        brightness, so that a frame's c never depends on the frames read with it)."""
        return change.pow(2).sum(1, keepdim=True)
