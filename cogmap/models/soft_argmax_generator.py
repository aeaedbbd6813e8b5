"""A Gen^m that reads how the map moved, in the map's own coordinates (ours, not the paper's).

    c(x) = sum_ij softmax_ij(beta * k(x)) (u_j, v_i),     m_t = A (c(x_{t+1}) - c(x_t)),

k a small convolution of the map frame x giving one score per pixel, (u_j, v_i) the pixel's
coordinates in [-1, 1], c the expected coordinates under the softmax of the scores (a spatial
soft-argmax), A a learnt 2 x 2 map.

Why this form: a difference of per-frame read-outs lets a walk's motions sum only to
c(x_{T+1}) - c(x_1), so they cannot code absolute place (the paper's Gen^m codes where the
square goes instead of how it moved); and c is a position in the image, so its difference is a
displacement of whatever k picks out, the same at every place of the map. The one thing that
moves between two map frames is the gray square: any k that responds to it makes c follow it.
A is what is left to learn, and the map's correspondence pairs fix it, with the offset: nothing
here says which image axis is which room axis or which way is up (A starts random).

The differences are divided by their root mean square over the batch (a running estimate in
eval mode, as batch norm keeps one), so that the motions are about as long as the robot's steps
were when the LSTM learnt to integrate them, whatever the scale of c: with k untrained, c hardly
moves, yet it already moves along with the square. A starts as a random rotation or reflection.
Its four entries, and the softmax's sharpness, are stored divided by `lr_scale`, so that Adam,
which moves every weight by about the learning rate a step, moves them `lr_scale` times faster
than the convolution's (an equalised learning rate): at the stage's lr a wrong rotation would
take thousands of steps to turn. CogMap.generate_motions hands over the frames (`reads`).
"""
from collections.abc import Sequence

import torch
from torch import nn


class SoftArgmaxMotionGenerator(nn.Module):
    reads = "frames"   # what CogMap.generate_motions passes in place of the features

    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2,
                 in_channels: int = 3, channels: int = 8, momentum: float = 0.1,
                 lr_scale: float = 30.0, centre_input: bool = False,
                 frame_shape: Sequence[int] | None = None):
        """centre_input: the score sees each frame less the map frames' running mean frame
        (frame_shape: the map modality's; kept from the training walks as batch norm keeps its
        statistics): every map frame draws the same plan and only the gray square moves, so
        what is left is the square, and a score learnt on it cannot slide onto drawn walls."""
        super().__init__()
        if int(motion_size) != 2:
            raise ValueError("a soft-argmax reads 2-D displacements: motion_size must be 2")
        self.score = nn.Sequential(nn.Conv2d(int(in_channels), int(channels), 3, padding=1),
                                   nn.ReLU(), nn.Conv2d(int(channels), 1, 3, padding=1))
        self.lr_scale = float(lr_scale)
        self.log_beta = nn.Parameter(torch.zeros(()))   # softmax sharpness / lr_scale, learnt
        self.to_motion = nn.Linear(2, 2, bias=False)     # A / lr_scale
        nn.init.orthogonal_(self.to_motion.weight, gain=1.0 / self.lr_scale)
        self.momentum = float(momentum)
        self.register_buffer("running_rms", torch.zeros(()))   # 0: no training batch yet
        self.centre_input = bool(centre_input)
        if self.centre_input:
            if frame_shape is None:
                raise ValueError("centre_input needs the map frames' frame_shape")
            # The running mean map frame, set by the first training walk.
            self.register_buffer("running_frame", torch.zeros(tuple(int(n) for n in frame_shape)))
            self.register_buffer("frames_seen", torch.zeros((), dtype=torch.bool))

    def coordinates(self, frames: torch.Tensor) -> torch.Tensor:
        """Frames (N, C, H, W) -> expected pixel coordinates (N, 2) in [-1, 1] (column, row)."""
        beta = (self.log_beta * self.lr_scale).exp()
        seen = frames - self.running_frame if self.centre_input else frames
        scores = self.score(seen).flatten(1) * beta                     # (N, H * W)
        return self.soft_argmax(scores.softmax(dim=1).view(-1, *frames.shape[-2:]))

    @staticmethod
    def soft_argmax(weights: torch.Tensor) -> torch.Tensor:
        """Weights over the pixels (N, H, W), each summing to 1 -> their expected coordinates
        (N, 2) in [-1, 1] (column, row)."""
        rows = torch.linspace(-1.0, 1.0, weights.shape[-2], device=weights.device, dtype=weights.dtype)
        cols = torch.linspace(-1.0, 1.0, weights.shape[-1], device=weights.device, dtype=weights.dtype)
        return torch.stack([(weights.sum(1) * cols).sum(-1), (weights.sum(2) * rows).sum(-1)], -1)

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        """Map frames (B, T + 1, C, H, W) -> motions (B, T, 2).

        motions[:, t] depends only on frames[:, t] and frames[:, t + 1]."""
        if frames.shape[1] < 2:
            raise ValueError("need at least two frames to generate one motion")
        if self.centre_input and self.training:
            self.update_running_frame(frames)
        c = self.coordinates(frames.flatten(0, 1)).unflatten(0, frames.shape[:2])
        return self.motion(c[:, 1:] - c[:, :-1])

    @torch.no_grad()
    def update_running_frame(self, frames: torch.Tensor) -> None:
        """A training walk's frames (B, T + 1, C, H, W) into the running mean frame (the pairs'
        frames, read by from_each, do not enter it)."""
        seen = frames.detach().flatten(0, 1).mean(0).to(self.running_frame.dtype)
        self.running_frame.copy_(self.running_frame.lerp(seen, self.momentum)
                                 if self.frames_seen else seen)
        self.frames_seen.fill_(True)

    def from_each(self, sources: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """The motion (K, N, 2) from each of the frames sources (K, C, H, W) to each of the
        frames targets (N, C, H, W), each frame read once: what forward gives for every
        two-frame walk from a source to a target."""
        return self.motion(self.coordinates(targets)[None] - self.coordinates(sources)[:, None])

    def motion(self, moved: torch.Tensor) -> torch.Tensor:
        """Displacements of c (..., 2) -> motions (..., 2): divided by their root mean square
        (the batch's, kept as a running estimate; in eval mode the estimate), then mapped by A."""
        if self.training:
            rms = moved.pow(2).sum(-1).mean().sqrt().clamp_min(1e-12)
            with torch.no_grad():
                seen = rms.detach().to(self.running_rms.dtype)
                self.running_rms.copy_(self.running_rms.lerp(seen, self.momentum)
                                       if self.running_rms > 0 else seen)
        else:
            rms = self.running_rms.clamp_min(1e-12)
        return self.to_motion(moved / rms) * self.lr_scale
