"""A Gen^m that learns where the map frame's change is by drawing it from one spot (ours, not
the paper's): the soft-argmax Gen^m with a learnt score of the frame less the running mean
frame, trained by its own loss, a keypoint's reconstruction,

    c(x) = sum_ij softmax_ij(k((x - x_mean)^2)) (u_j, v_i),
    L_key = mean (x - x_mean - S * softmax(k(...)))^2,      m_t = A (c(x_{t+1}) - c(x_t)),

k a small learnt convolution of the squared change, S a learnt stamp, drawn where the softmax
puts its mass (a conv of the softmax's weights with S).

Why: every map frame draws the same plan and only the gray square moves, so the frame less the
mean frame is the square alone, and the one spot that draws it best is the square's: c must
find the square, beside walls and obstacles as on open floor, to draw the frame. The score sees
the squared change, so that the square reads alike over floor and over a drawn wall (its change
is of one sign over the one and of the other over the other). The score
learns from L_key alone (the motions see c cut from it): L_pred, L_pair and L_path are content
with a c that codes the walk's motion well enough to predict the map, and, let into the score,
they pull c off the square where the square covers drawn walls (docs/findings.md). A (and its
scale) is what the other losses teach, as before. L_key reads the map frames alone: no position.
"""
from collections.abc import Sequence

import torch
from torch import nn

from cogmap.models.soft_argmax_generator import SoftArgmaxMotionGenerator


class KeypointMotionGenerator(SoftArgmaxMotionGenerator):
    reads = "frames"

    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2,
                 frame_shape: Sequence[int] = (3, 64, 64), channels: int = 8,
                 momentum: float = 0.1, lr_scale: float = 30.0, stamp_size: int = 7,
                 frames_per_step: int = 100):
        """stamp_size: the side of the learnt stamp in pixels (odd; the square is about 3).
        frames_per_step: the walk frames L_key draws in a training step."""
        frame_shape = tuple(int(n) for n in frame_shape)
        super().__init__(feature_size, hidden_size, motion_size, frame_shape[0], channels,
                         momentum=momentum, lr_scale=lr_scale, centre_input=True,
                         frame_shape=frame_shape)
        if int(stamp_size) < 1 or int(stamp_size) % 2 == 0:
            raise ValueError(f"stamp_size must be an odd number of pixels, got {stamp_size!r}")
        # (stored divided by lr_scale, as A is: it must learn its sign before the score can)
        self.stamp = nn.Parameter(torch.zeros(frame_shape[0], 1, int(stamp_size), int(stamp_size)))
        self.frames_per_step = int(frames_per_step)

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        """Map frames (B, T + 1, C, H, W) -> motions (B, T, 2); their c cut from the score."""
        if frames.shape[1] < 2:
            raise ValueError("need at least two frames to generate one motion")
        if self.training:
            self.update_running_frame(frames)
        c = self.coordinates(frames.flatten(0, 1)).unflatten(0, frames.shape[:2])
        return self.motion(c[:, 1:] - c[:, :-1])

    def coordinates(self, frames: torch.Tensor) -> torch.Tensor:
        """The soft-argmax (N, 2) cut from the score: only L_key teaches the score."""
        return self.soft_argmax(self.weights(frames)).detach()

    def weights(self, frames: torch.Tensor) -> torch.Tensor:
        """The softmax of the learnt score over the pixels (N, H, W)."""
        beta = (self.log_beta * self.lr_scale).exp()
        scores = self.score((frames - self.running_frame).pow(2)).flatten(1) * beta
        return scores.softmax(dim=1).view(-1, *frames.shape[-2:])

    def own_loss(self, frames: torch.Tensor) -> torch.Tensor:
        """L_key on frames_per_step of the walk's frames (N, C, H, W), the loss that teaches the
        score (the map stage adds it in training): the frame less the running mean frame
        against the learnt stamp drawn where the score's softmax puts its mass."""
        chosen = torch.linspace(0, len(frames) - 1, min(self.frames_per_step, len(frames)),
                                device=frames.device).long()
        frames = frames[chosen]
        mass = self.weights(frames)[:, None]                              # (N, 1, H, W)
        drawn = nn.functional.conv2d(mass, self.stamp * self.lr_scale,
                                     padding=self.stamp.shape[-1] // 2)   # (N, C, H, W)
        return (frames - self.running_frame - drawn).pow(2).mean()
