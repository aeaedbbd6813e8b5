"""Gen^m: motions imagined from an external-map sequence (Sec. 4.2, Fig. 7).

A virtual walk on the map has no physical motion, so Gen^m generates one from
the (unmasked) map features: m̂_t should explain the change from x_t to x_{t+1},
so at step t it has seen f_1 .. f_{t+1}. At t = 1 it receives f_1 and then f_2
(footnote of Sec. 4.2); running its LSTM over all T + 1 features and keeping the
outputs after f_2 .. f_{T+1} does exactly that.
"""
import torch
from torch import nn


class MotionGenerator(nn.Module):
    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2):
        super().__init__()
        self.lstm = nn.LSTM(int(feature_size), int(hidden_size), batch_first=True)
        self.to_motion = nn.Linear(int(hidden_size), int(motion_size))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """Unmasked features (B, T + 1, F) -> motions (B, T, M) in [-1, 1].

        motions[:, t] depends only on features[:, : t + 2].
        """
        if features.shape[1] < 2:
            raise ValueError("need at least two features to generate one motion")
        h, _ = self.lstm(features)
        return torch.tanh(self.to_motion(h[:, 1:]))
