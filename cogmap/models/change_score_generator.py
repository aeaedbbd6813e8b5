"""A Gen^m whose soft-argmax score is learnt from what a map frame shows that the mean map frame
does not (ours, not the paper's): ChangeArgmaxMotionGenerator with a learnt score of the squared
change in place of its sum,

    k(x) = conv(relu(conv((x - x_mean)^2))),   c(x) = sum_ij softmax_ij(beta * k(x)) (u_j, v_i),

m_t = A (c(x_{t+1}) - c(x_t)) as before, beta fixed.

Why: the frame less the running mean frame is the gray square alone (the plan cancels), so a
score of it keeps the prior that made the fixed detector follow the square beside walls, and
what picks the square out of it is learnt. Its weights start non-negative, so that the score
starts rising with the change (a score that started falling with it would put the softmax
anywhere but on the square, and c would not move with the square at all); L_pred and L_pair
then shape it. A learnt score of the whole frame (SoftArgmaxMotionGenerator) has the drawn plan
to respond to and slides off the square where the square covers the walls (docs/findings.md).
"""
from collections.abc import Sequence

import torch
from torch import nn

from cogmap.models.change_argmax_generator import ChangeArgmaxMotionGenerator


class ChangeScoreMotionGenerator(ChangeArgmaxMotionGenerator):
    reads = "frames"

    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2,
                 frame_shape: Sequence[int] = (3, 64, 64), sharpness: float = 30.0,
                 momentum: float = 0.1, lr_scale: float = 30.0, channels: int = 8):
        super().__init__(feature_size, hidden_size, motion_size, frame_shape, sharpness,
                         momentum, lr_scale)
        in_channels = int(tuple(frame_shape)[0])
        self.learnt_score = nn.Sequential(
            nn.Conv2d(in_channels, int(channels), 3, padding=1), nn.ReLU(),
            nn.Conv2d(int(channels), 1, 3, padding=1))
        with torch.no_grad():
            for layer in self.learnt_score[::2]:
                layer.weight.abs_()
                layer.bias.zero_()
            # (the fixed detector's scale at the start: the score about the summed change)
            first, last = self.learnt_score[0], self.learnt_score[2]
            first.weight.div_(first.weight.sum(dim=(1, 2, 3), keepdim=True))
            last.weight.div_(last.weight.sum())

    def score(self, change: torch.Tensor) -> torch.Tensor:
        """Frames less the running mean frame (N, C, H, W) -> one learnt score per pixel
        (N, 1, H, W) of their squared change."""
        return self.learnt_score(change.pow(2))
