"""Gen^nav: a motion that moves the internal state towards a goal state (Sec. 5.1, Eq. 6).

m_t^nav = Gen^nav(h_goal - h_t): one fully connected layer with tanh (Sec. 5.2).
"""
import torch
from torch import nn


class NavigationModule(nn.Module):
    def __init__(self, hidden_size: int = 128, motion_size: int = 2):
        super().__init__()
        self.to_motion = nn.Linear(int(hidden_size), int(motion_size))

    def forward(self, h_goal: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
        """Goal and current states (B, H) -> motion (B, M) in [-1, 1]."""
        return torch.tanh(self.to_motion(h_goal - h))
