"""A Gen^m that can only say how far the square moved, not where it is (ours, not the paper's).

The paper's Gen^m (motion_generator.py) sees the next map frame, which is what the LSTM must
predict, so its two outputs can carry the square's next position instead of its displacement,
and they do (docs/findings.md, "The map stage finds a shortcut"). Here the motion is a difference of one
per-frame read-out g of place:

    m_t = g(f_{t+1}) - g(f_t),

so the motions of a walk sum to g(f_{T+1}) - g(f_1) whatever g is: summed by the frozen LSTM
they can only move the state by how far g moved, and the state reached from the first frame's
state must agree with later unmasked frames. g is memoryless on purpose: with an LSTM inside,
g could hold its last output and add any motion it likes, and the constraint would be gone.
At t = 1 the motion is g(f_2) - g(f_1), the footnote's f_1-then-f_2 reading.
"""
import torch
from torch import nn


class DisplacementMotionGenerator(nn.Module):
    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2):
        super().__init__()
        self.place = nn.Sequential(nn.Linear(int(feature_size), int(hidden_size)), nn.ReLU(),
                                   nn.Linear(int(hidden_size), int(motion_size)))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """Unmasked features (B, T + 1, F) -> motions (B, T, M).

        motions[:, t] depends only on features[:, t] and features[:, t + 1].
        """
        if features.shape[1] < 2:
            raise ValueError("need at least two features to generate one motion")
        place = self.place(features)
        return place[:, 1:] - place[:, :-1]
