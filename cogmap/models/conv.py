"""Convolutional encoder and decoder for images: robot vision and external maps.

Defaults are the vision networks of the paper (Sec. 3.3, Fig. 3). The map
networks (Sec. 4.3, Fig. 7) are the same with one more convolution and no loop
padding: `ConvEncoder((3, 64, 64), channels=(16, 32, 64, 64), loop=False)` and
`ConvDecoder((3, 64, 64), channels=(64, 32, 16, 16, 3), loop=False)`.

`channels_last` only changes the memory layout inside the convolutions, not
the function: on CPU (oneDNN) it makes these small-channel convolutions and
the up-sampling 2-3x faster. Inputs and outputs stay ordinary contiguous
(N, C, H, W) tensors.
"""
from collections.abc import Sequence

import torch
from torch import nn

from .layers import conv3x3, conv_bn_relu, fc_bn_relu, fc_stack, int_tuple


class ConvEncoder(nn.Module):
    """Image (N, C, H, W) -> feature (N, fc[-1]).

    Each 3x3 conv -> BN -> ReLU is followed by a 2x2 max-pool that halves the
    image, then the flattened maps go through fc -> BN -> ReLU layers.
    """

    def __init__(
        self,
        in_shape: Sequence[int] = (3, 16, 64),
        channels: Sequence[int] = (16, 32, 64),
        fc: Sequence[int] = (64, 64),
        loop: bool = True,
        channels_last: bool = True,
    ):
        super().__init__()
        self.channels_last = channels_last
        in_channels, height, width = int_tuple(in_shape)
        channels, fc = int_tuple(channels), int_tuple(fc)
        halvings = 2 ** len(channels)
        if height % halvings or width % halvings:
            raise ValueError(f"image {height}x{width} cannot be halved {len(channels)} times")

        blocks = []
        for out_channels in channels:
            blocks += [conv_bn_relu(in_channels, out_channels, loop), nn.MaxPool2d(2)]
            in_channels = out_channels
        self.convs = nn.Sequential(*blocks)
        flat_size = channels[-1] * (height // halvings) * (width // halvings)
        self.fcs = fc_stack(flat_size, fc)
        self.in_shape = int_tuple(in_shape)
        self.out_size = fc[-1] if fc else flat_size

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        return self.fcs(self.convs(x).flatten(1))


class ConvDecoder(nn.Module):
    """LSTM state (N, in_size) -> image (N, *out_shape) in (0, 1).

    fc -> BN -> ReLU layers, then one more to the size of the first feature map
    (start_channels x H/2^k x W/2^k, k = len(channels) - 1 up-samplings).
    Then 3x3 convs, each but the last followed by BN, ReLU and a x2 nearest
    up-sampling; the last one ends in a sigmoid, its channels are the colours.
    """

    def __init__(
        self,
        out_shape: Sequence[int] = (3, 16, 64),
        fc: Sequence[int] = (64, 64),
        channels: Sequence[int] = (32, 16, 16, 3),
        loop: bool = True,
        in_size: int = 128,
        start_channels: int = 64,
        channels_last: bool = True,
    ):
        super().__init__()
        self.channels_last = channels_last
        out_channels, height, width = int_tuple(out_shape)
        channels, fc = int_tuple(channels), int_tuple(fc)
        if channels[-1] != out_channels:
            raise ValueError(f"last conv has {channels[-1]} channels, the image {out_channels}")
        doublings = 2 ** (len(channels) - 1)
        if height % doublings or width % doublings:
            raise ValueError(f"image {height}x{width} is not {len(channels) - 1} doublings of a map")
        self.start_shape = (int(start_channels), height // doublings, width // doublings)

        start_size = self.start_shape[0] * self.start_shape[1] * self.start_shape[2]
        self.fcs = nn.Sequential(
            fc_stack(int(in_size), fc),
            fc_bn_relu(fc[-1] if fc else int(in_size), start_size),
        )
        blocks = []
        in_channels = self.start_shape[0]
        for hidden_channels in channels[:-1]:
            blocks += [
                conv_bn_relu(in_channels, hidden_channels, loop),
                nn.Upsample(scale_factor=2, mode="nearest"),
            ]
            in_channels = hidden_channels
        blocks += [conv3x3(in_channels, channels[-1], loop), nn.Sigmoid()]
        self.convs = nn.Sequential(*blocks)
        self.out_shape = int_tuple(out_shape)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        x = self.fcs(h).view(-1, *self.start_shape)
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        return self.convs(x).contiguous()
