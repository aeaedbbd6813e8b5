"""What the walls leave of a commanded motion, as the network expects it from where it is.

A robot commanded into a wall stops at it, or slides along it; its view stops moving. The shared
LSTM integrates whatever motion it is given, so an LSTM whose walks never pressed into a wall
imagines walking through it, and one taught on walks that press (room.walk_into_walls) blurs its
code of place learning when a motion is absorbed (docs/findings.md). This module learns the
absorption in front of the LSTM instead: from the state h_{t-1} and the commanded motion m_t it
gives the motion the LSTM integrates, m'_t = m_t + |m_t| g([h_{t-1}, m_t]), g a small MLP taught
by vision's prediction through the frozen LSTM (the walls stage). A motion of zero stays zero (the
steps in which the LSTM only runs on), and g's last layer starts at zero. Until a stage teaches
it (`taught`, saved with the weights), the network does not call it at all: the LSTM then runs
fused over a sequence, as it does without one, and every figure is what it is without one.
"""
from __future__ import annotations

import torch
from torch import nn


class MotionOutcome(nn.Module):
    def __init__(self, hidden_size: int = 128, motion_size: int = 2, width: int = 64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(hidden_size + motion_size, width), nn.ReLU(),
                                 nn.Linear(width, width), nn.ReLU(),
                                 nn.Linear(width, motion_size))
        nn.init.zeros_(self.net[-1].weight)
        nn.init.zeros_(self.net[-1].bias)
        self.register_buffer("taught", torch.tensor(False))

    def forward(self, h: torch.Tensor, motion: torch.Tensor) -> torch.Tensor:
        """h (B, H) before the step, motion (B, M) commanded -> the motion executed (B, M)."""
        motion = motion.to(h.dtype)
        return motion + motion.norm(dim=-1, keepdim=True) * self.net(torch.cat([h, motion], -1))
