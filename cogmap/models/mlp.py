"""Fully connected encoder and decoder for vector senses: hearing (4) and touch (16).

Paper, Sec. 3.3: three fully connected layers of 64 units each, every one
followed by BN and ReLU, except the decoders' last layer, which has the size of
the input and a logistic sigmoid.
"""
from collections.abc import Sequence

import torch
from torch import nn

from .layers import fc_stack, int_tuple


class MLPEncoder(nn.Module):
    """Sensor vector (N, in_size) -> feature (N, hidden[-1])."""

    def __init__(self, in_size: int, hidden: Sequence[int] = (64, 64, 64)):
        super().__init__()
        hidden = int_tuple(hidden)
        self.fcs = fc_stack(int(in_size), hidden)
        self.out_size = hidden[-1] if hidden else int(in_size)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fcs(x)


class MLPDecoder(nn.Module):
    """LSTM state (N, in_size) -> sensor vector (N, out_size) in (0, 1)."""

    def __init__(self, out_size: int, hidden: Sequence[int] = (64, 64), in_size: int = 128):
        super().__init__()
        hidden = int_tuple(hidden)
        self.fcs = fc_stack(int(in_size), hidden)
        last_in = hidden[-1] if hidden else int(in_size)
        self.out = nn.Sequential(nn.Linear(last_in, int(out_size)), nn.Sigmoid())

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        return self.out(self.fcs(h))
