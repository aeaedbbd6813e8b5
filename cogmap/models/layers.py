"""Building blocks shared by the encoders and decoders.

The paper (Sec. 3.3) follows every convolution and fully connected layer with
batch normalisation and ReLU, except the decoders' last layer (sigmoid).
Convolutions on omnidirectional camera images use *loop padding*: the
horizontal (azimuth) axis wraps around, the vertical axis is zero padded.
"""
from collections.abc import Iterable

import torch
import torch.nn.functional as F
from torch import nn


def int_tuple(values: Iterable) -> tuple[int, ...]:
    """Sizes as a tuple of ints, whether given as list, tuple or OmegaConf ListConfig."""
    return tuple(int(v) for v in values)


class _LoopPadWidth(torch.autograd.Function):
    """Wrap `p` columns of each side of the width axis around to the other side.

    A hand-written backward because autograd's one for the concatenation (and
    for F.pad(mode='circular')) builds a zero-filled full-size gradient per
    slice and adds them up: 2-3x slower than folding the pad columns back.
    """

    @staticmethod
    def forward(ctx, x: torch.Tensor, p: int) -> torch.Tensor:
        ctx.p = p
        return torch.cat([x[..., -p:], x, x[..., :p]], dim=-1)

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad: torch.Tensor):
        p = ctx.p
        grad_x = grad[..., p:-p].clone()
        grad_x[..., -p:] += grad[..., :p]  # the left pad was a copy of the right edge
        grad_x[..., :p] += grad[..., -p:]  # and the right pad one of the left edge
        return grad_x, None


def loop_pad_width(x: torch.Tensor, p: int) -> torch.Tensor:
    """(..., W) -> (..., W + 2p), the width axis padded circularly."""
    return _LoopPadWidth.apply(x, p) if p else x


class LoopPadConv2d(nn.Conv2d):
    """A 'same' convolution whose width axis is circular and height axis zero padded.

    Only the width is padded explicitly (one copy of the input, the minimum for
    a wrap-around); the height padding is left to the convolution itself.
    """

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int = 3, bias: bool = True):
        if kernel_size % 2 != 1:
            raise ValueError(f"'same' padding needs an odd kernel size, got {kernel_size}")
        self.loop_pad = kernel_size // 2
        super().__init__(in_channels, out_channels, kernel_size, padding=(self.loop_pad, 0), bias=bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(loop_pad_width(x, self.loop_pad))


def conv3x3(in_channels: int, out_channels: int, loop: bool, bias: bool = True) -> nn.Conv2d:
    """3x3 stride-1 'same' convolution, loop padded on the width axis if `loop`."""
    if loop:
        return LoopPadConv2d(in_channels, out_channels, 3, bias=bias)
    return nn.Conv2d(in_channels, out_channels, 3, padding=1, bias=bias)


# Row k of this matrix says which taps of a 3x3 kernel make tap k of the 4x4 transposed kernel
# (the same along both axes). Up-sampled by 2, output row 2i sees input rows i-1, i, i (kernel
# taps 0, 1, 2) and row 2i+1 sees i, i, i+1: two 2-tap kernels, (w0, w1 + w2) and (w0 + w1, w2),
# one per output phase, which a stride-2 transposed convolution applies as taps 3, 1 and 2, 0.
_PHASE_TAPS = ((0.0, 0.0, 1.0), (0.0, 1.0, 1.0), (1.0, 1.0, 0.0), (1.0, 0.0, 0.0))
_phase_taps: dict[tuple[torch.device, torch.dtype], torch.Tensor] = {}  # one copy per device


def _taps(like: torch.Tensor) -> torch.Tensor:
    key = (like.device, like.dtype)
    if key not in _phase_taps:
        _phase_taps[key] = torch.tensor(_PHASE_TAPS, dtype=like.dtype, device=like.device)
    return _phase_taps[key]


def upsample_conv3x3(x: torch.Tensor, conv: nn.Conv2d) -> torch.Tensor:
    """conv(nearest x2 up-sampling of x), computed on x itself: the same function.

    Each output phase (row and column parity) of a 3x3 convolution of the up-sampled map is
    a 2x2 convolution of the low-resolution map (see _PHASE_TAPS); together they are one
    stride-2 transposed convolution with a 4x4 kernel made of sums of the 3x3 taps. That is
    16 instead of 36 multiply-adds per input pixel and channel pair (2.25x fewer), and the
    up-sampled map (4x the input) is never built. `conv` is a 3x3 'same' convolution from
    conv3x3: zero padded, or loop padded on the width (then the input is wrapped by one
    column first, and the transposed convolution crops the wrapped part away again).
    Gradients reach conv.weight through the kernel's sums, so training is unchanged.
    """
    taps = _taps(conv.weight)
    # (out, in, 3, 3) -> the transposed convolution's (in, out, 4, 4)
    kernel = torch.einsum("kp,lq,oipq->iokl", taps, taps, conv.weight)
    if isinstance(conv, LoopPadConv2d):
        x, padding = loop_pad_width(x, 1), (1, 3)
    else:
        padding = (1, 1)
    return F.conv_transpose2d(x, kernel, conv.bias, stride=2, padding=padding)


def is_same_conv3x3(conv: nn.Module) -> bool:
    """Whether `conv` is a plain 3x3 stride-1 'same' convolution as conv3x3 builds them."""
    if not isinstance(conv, nn.Conv2d) or type(conv) not in (nn.Conv2d, LoopPadConv2d):
        return False
    padding = (1, 0) if isinstance(conv, LoopPadConv2d) else (1, 1)
    return (conv.kernel_size == (3, 3) and conv.stride == (1, 1) and conv.dilation == (1, 1)
            and conv.groups == 1 and conv.padding == padding and conv.padding_mode == "zeros")


class _MaxPool2x2(torch.autograd.Function):
    """2x2 stride-2 max-pool that keeps less for its backward than torch's.

    torch's max-pool keeps its int64 indices and its input (the input for its shape only); in an
    encoder the input is the batch-norm output, a full-resolution tensor that nothing else
    needs. Here the forward is torch's own (the same maxima, ties and NaNs included) and keeps
    only where in its 2x2 window each maximum is, as int16 (index - top-left index of the
    window: 0, 1, W or W + 1); the backward rebuilds the indices and runs torch's own backward
    kernel. For the map encoder on 1,014 frames that is ~0.5 GB less held from forward to
    backward, for one cheap pass over the indices each way.
    """

    @staticmethod
    def forward(ctx, x: torch.Tensor) -> torch.Tensor:
        out, indices = F.max_pool2d(x, 2, return_indices=True)
        corner = _window_corners(x)
        offsets = torch.empty_like(indices, dtype=torch.int16)
        torch.sub(indices, corner, out=offsets)
        ctx.save_for_backward(offsets)
        ctx.input_shape, ctx.input_format = x.shape, _memory_format(x)
        return out

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad: torch.Tensor):
        (offsets,) = ctx.saved_tensors
        indices = torch.empty_like(offsets, dtype=torch.int64)
        torch.add(offsets, _window_corners_of(ctx.input_shape, offsets.device), out=indices)
        # torch's kernel reads only the shape and memory format of its input: an untouched one.
        like = torch.empty(ctx.input_shape, dtype=grad.dtype, device=grad.device,
                           memory_format=ctx.input_format)
        return torch.ops.aten.max_pool2d_with_indices_backward(
            grad, like, [2, 2], [2, 2], [0, 0], [1, 1], False, indices)


def _window_corners_of(shape, device) -> torch.Tensor:
    """(H/2, W/2) flat index of each 2x2 window's top-left pixel, as max_pool2d counts them."""
    height, width = shape[-2], shape[-1]
    rows = torch.arange(0, height, 2, device=device).mul_(width)
    return rows[:, None] + torch.arange(0, width, 2, device=device)


def _window_corners(x: torch.Tensor) -> torch.Tensor:
    return _window_corners_of(x.shape, x.device)


def _memory_format(x: torch.Tensor) -> torch.memory_format:
    channels_last = x.dim() == 4 and not x.is_contiguous() and x.is_contiguous(
        memory_format=torch.channels_last)
    return torch.channels_last if channels_last else torch.contiguous_format


def max_pool2x2(x: torch.Tensor) -> torch.Tensor:
    """F.max_pool2d(x, 2) on (N, C, H, W) with even H and W, holding less for its backward."""
    if not torch.is_grad_enabled() or not x.requires_grad:
        return F.max_pool2d(x, 2)
    if x.dim() != 4 or x.shape[-1] % 2 or x.shape[-2] % 2 or x.shape[-1] >= 2**15 - 1:
        raise ValueError(f"max_pool2x2 needs (N, C, H, W) with even H and W, got {tuple(x.shape)}")
    return _MaxPool2x2.apply(x)


def conv_bn_relu(in_channels: int, out_channels: int, loop: bool) -> nn.Sequential:
    # No conv bias: the BatchNorm right after subtracts the mean and has its own shift.
    return nn.Sequential(
        conv3x3(in_channels, out_channels, loop, bias=False),
        nn.BatchNorm2d(out_channels),
        nn.ReLU(inplace=True),
    )


def fc_bn_relu(in_size: int, out_size: int) -> nn.Sequential:
    # No bias, for the same reason as in conv_bn_relu.
    return nn.Sequential(
        nn.Linear(in_size, out_size, bias=False),
        nn.BatchNorm1d(out_size),
        nn.ReLU(inplace=True),
    )


def fc_stack(in_size: int, sizes: Iterable[int]) -> nn.Sequential:
    """Consecutive fc -> BN -> ReLU layers of the given output sizes."""
    layers = []
    for size in int_tuple(sizes):
        layers.append(fc_bn_relu(in_size, size))
        in_size = size
    return nn.Sequential(*layers)
