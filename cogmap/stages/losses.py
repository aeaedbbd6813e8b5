"""The losses of the paper."""
from __future__ import annotations

import torch


def prediction_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Eq. 4: the sum over steps of the per-frame mean squared error, averaged over the batch.
    pred, target: (B, T, *shape)."""
    return (pred - target).pow(2).flatten(2).mean(-1).sum(1).mean()


def state_loss(h: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
    """Eq. 7: the sum over steps of MSE(h_goal, h_t). h: (B, T, H), goal: (B, H) (or (B, T, H):
    a target per step)."""
    target = goal[:, None] if goal.dim() == 2 else goal
    return (h - target).pow(2).mean(-1).sum(1).mean()
