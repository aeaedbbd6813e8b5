"""Convolutional encoder and decoder for images: robot vision and external maps.

Defaults are the vision networks of the paper (Sec. 3.3, Fig. 3). The map
networks (Sec. 4.3, Fig. 7) are the same with one more convolution and no loop
padding: `ConvEncoder((3, 64, 64), channels=(16, 32, 64, 64), loop=False)` and
`ConvDecoder((3, 64, 64), channels=(64, 32, 16, 16, 3), loop=False)`.

The modules are laid out as the paper draws the networks (conv -> BN -> ReLU,
then pooling or up-sampling), so the state dict and the layer list read like
the figures. The forward passes compute exactly that function, faster; each
speed-up is a flag, so benchmarks and tests can run the plain version on the
same weights (benchmarks/README.md has the measured effect of each):

- `channels_last` only changes the memory layout inside the convolutions: on
  CPU (oneDNN) it makes these small-channel convolutions 2-3x faster. Inputs
  and outputs stay ordinary contiguous (N, C, H, W) tensors.
- `relu_after_pool` (encoder): max(relu(a), relu(b)) == relu(max(a, b)), so
  the ReLU runs after the 2x2 max-pool, on a quarter of the elements; the
  gradients are the same too (the pool picks the same element either way, and
  ReLU's gradient is zero wherever the pooled maximum is not positive).
- `compact_pool` (encoder): the 2x2 max-pool keeps int16 window offsets of its maxima instead
  of int64 indices and its (full-resolution) input (layers.max_pool2x2): the same gradients,
  ~0.5 GB less memory held between forward and backward in the map stage.
- `phase_upsample` (decoder): an up-sampling by 2 followed by a 3x3 convolution
  is one stride-2 transposed convolution of the low-resolution map with sums of
  the 3x3 taps (layers.upsample_conv3x3): 2.25x fewer multiply-adds, and the
  up-sampled map is never built.
"""
from collections.abc import Sequence

import torch
from torch import nn

from .layers import (
    conv3x3,
    conv_bn_relu,
    fc_bn_relu,
    fc_stack,
    int_tuple,
    is_same_conv3x3,
    max_pool2x2,
    upsample_conv3x3,
)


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
        relu_after_pool: bool = True,
        compact_pool: bool = True,
        centre_input: bool = False,
    ):
        super().__init__()
        self.channels_last = channels_last
        # ours: each input less the inputs' running mean (per pixel and colour, kept from the
        # training batches as batch norm keeps its statistics): what every image shows alike
        # (an external map's plan) is gone before the first convolution.
        self.centre_input = bool(centre_input)
        if self.centre_input:
            self.register_buffer("input_mean", torch.zeros(int_tuple(in_shape)))
            self.register_buffer("input_seen", torch.zeros((), dtype=torch.bool))
        self.relu_after_pool = relu_after_pool
        self.compact_pool = compact_pool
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
        if self.centre_input:
            if self.training:
                with torch.no_grad():
                    seen = x.detach().mean(0).to(self.input_mean.dtype)
                    self.input_mean.copy_(self.input_mean.lerp(seen, 0.1) if self.input_seen
                                          else seen)
                    self.input_seen.fill_(True)
            x = x - self.input_mean
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        blocks = list(self.convs)  # (conv, bn, relu), pool, (conv, bn, relu), pool, ...
        for (conv, bn, relu), pool in zip(blocks[::2], blocks[1::2]):
            if self.compact_pool:
                pool = max_pool2x2
            x = relu(pool(bn(conv(x)))) if self.relu_after_pool else pool(relu(bn(conv(x))))
        return self.fcs(x.flatten(1))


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
        phase_upsample: bool = True,
    ):
        super().__init__()
        self.channels_last = channels_last
        self.phase_upsample = phase_upsample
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
        if not self.phase_upsample:
            return self.convs(x).contiguous()
        upsample = False
        for block in self.convs:
            for layer in block if isinstance(block, nn.Sequential) else (block,):
                if isinstance(layer, nn.Upsample):
                    upsample = True  # done by the next convolution
                elif upsample:
                    x, upsample = self._upsample_conv(x, layer), False
                else:
                    x = layer(x)
        return x.contiguous()

    @staticmethod
    def _upsample_conv(x: torch.Tensor, conv: nn.Module) -> torch.Tensor:
        if not is_same_conv3x3(conv):
            raise TypeError(f"phase_upsample needs a 3x3 'same' convolution after each "
                            f"up-sampling, found {conv}")
        return upsample_conv3x3(x, conv)
