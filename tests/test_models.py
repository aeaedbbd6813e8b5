"""Tests of the networks in cogmap.models (paper sizes, small batches)."""
import math
import os

import pytest
import torch
from hydra.utils import instantiate
from torch import nn

from cogmap.models import (
    CogMap,
    ConvDecoder,
    ConvEncoder,
    DisplacementMotionGenerator,
    StateDisplacementMotionGenerator,
    MotionGenerator,
    NavigationModule,
    SharedLSTM,
    conv3x3,
    sample_keep_mask,
)
from cogmap.models.layers import loop_pad_width, max_pool2x2, upsample_conv3x3
from cogmap.models.runtime import configure_runtime, release_memory, reuse_freed_memory
from cogmap.errors import CogmapError
from cogmap.stages import PredictionStage
from tests.conftest import paper_network

SHAPES = {"vision": (3, 16, 64), "hearing": (4,), "touch": (16,), "map": (3, 64, 64)}
FEATURE, HIDDEN, MOTION = 64, 128, 2


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """These tensors are tiny: a second thread only adds synchronisation, which
    costs ~100x when the other core is busy (e.g. another job on a 2-core box)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def net() -> CogMap:
    torch.manual_seed(0)
    return paper_network()


def randomise_batchnorm_statistics(module: nn.Module, generator: torch.Generator) -> None:
    """So that eval mode is not the identity-like default (mean 0, var 1)."""
    for m in module.modules():
        if isinstance(m, nn.modules.batchnorm._BatchNorm):
            m.running_mean.copy_(0.1 * torch.randn(m.num_features, generator=generator))
            m.running_var.copy_(0.5 + torch.rand(m.num_features, generator=generator))


# --- encoders and decoders ---------------------------------------------------


@pytest.mark.parametrize("modality", SHAPES)
def test_encoder_and_decoder_shapes_for_the_paper_sizes(net, modality):
    x = torch.rand(5, *SHAPES[modality])
    assert net.encode(modality, x).shape == (5, FEATURE)
    y = net.decode(modality, torch.randn(5, HIDDEN))
    assert y.shape == (5, *SHAPES[modality])
    assert y.is_contiguous()
    assert ((y > 0) & (y < 1)).all()


@pytest.mark.parametrize("modality", SHAPES)
@pytest.mark.parametrize("part", ["encoders", "decoders"])
def test_batchnorm_and_relu_after_every_layer_but_the_decoders_last(net, modality, part):
    leaves = [m for m in getattr(net, part)[modality].modules() if not list(m.children())]
    layer_at = [i for i, m in enumerate(leaves) if isinstance(m, (nn.Conv2d, nn.Linear))]
    layers = {  # the paper's layer counts (Secs. 3.3, 4.3): convs + fcs
        "encoders": {"vision": 3 + 2, "map": 4 + 2, "hearing": 3, "touch": 3},
        "decoders": {"vision": 3 + 4, "map": 3 + 5, "hearing": 3, "touch": 3},
    }
    assert len(layer_at) == layers[part][modality]
    if part == "decoders":
        *layer_at, last = layer_at
        assert [type(m) for m in leaves[last:]] == [type(leaves[last]), nn.Sigmoid]
    for i in layer_at:
        layer, bn, relu = leaves[i : i + 3]
        expected_bn = nn.BatchNorm2d if isinstance(layer, nn.Conv2d) else nn.BatchNorm1d
        assert isinstance(bn, expected_bn) and isinstance(relu, nn.ReLU)
        out_size = layer.out_channels if isinstance(layer, nn.Conv2d) else layer.out_features
        assert bn.num_features == out_size


def test_image_sizes_of_the_paper_networks(net):
    assert isinstance(net.encoders["vision"].fcs[0][0], nn.Linear)
    assert net.encoders["vision"].fcs[0][0].in_features == 64 * 2 * 8
    assert net.encoders["map"].fcs[0][0].in_features == 64 * 4 * 4
    assert net.decoders["vision"].start_shape == (64, 2, 8)
    assert net.decoders["map"].start_shape == (64, 4, 4)
    map_convs = [c for c in net.decoders["map"].modules() if isinstance(c, nn.Conv2d)]
    assert [c.out_channels for c in map_convs] == [64, 32, 16, 16, 3]


def test_bad_image_sizes_are_rejected():
    with pytest.raises(ValueError):
        ConvEncoder((3, 12, 64), channels=(16, 32, 64))
    with pytest.raises(ValueError):
        ConvDecoder((3, 16, 64), channels=(32, 16, 16, 4))


# --- loop padding --------------------------------------------------------------


def test_loop_padded_conv_commutes_with_width_shifts():
    torch.manual_seed(1)
    conv = conv3x3(4, 5, loop=True)
    x = torch.randn(2, 4, 6, 8)
    for k in (1, 3, -2):
        torch.testing.assert_close(conv(x.roll(k, dims=-1)), conv(x).roll(k, dims=-1))


def test_loop_padded_encoder_is_invariant_to_shifts_by_its_pooling_stride():
    # Three 2x2 pools: a shift by 8 columns is a shift by 1 column at the end,
    # which the fc layers see, so compare the conv part only.
    torch.manual_seed(2)
    enc = ConvEncoder().eval()
    x = torch.rand(2, 3, 16, 64)
    torch.testing.assert_close(enc.convs(x.roll(8, dims=-1)), enc.convs(x).roll(1, dims=-1))


@pytest.mark.parametrize("loop", [True, False])
def test_only_loop_padding_wraps_the_width_and_neither_wraps_the_height(loop):
    torch.manual_seed(3)
    conv = conv3x3(2, 3, loop=loop)
    x = torch.randn(1, 2, 6, 8)
    y = conv(x)
    x_right = x.clone()
    x_right[..., -1] += 1.0  # last column: the left edge sees it only through the wrap
    # exact: the same convolution twice, in this process, on inputs equal where the edge reads
    left_edge_changed = not torch.equal(conv(x_right)[..., 0], y[..., 0])
    assert left_edge_changed == loop
    x_bottom = x.clone()
    x_bottom[..., -1, :] += 1.0
    assert torch.equal(conv(x_bottom)[..., 0, :], y[..., 0, :])
    if not loop:
        assert not torch.allclose(conv(x.roll(1, dims=-1)), y.roll(1, dims=-1))


def test_loop_pad_gradient_is_right():
    x = torch.randn(2, 3, 4, 5, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda t: loop_pad_width(t, 1), (x,))
    assert torch.autograd.gradcheck(lambda t: loop_pad_width(t, 2), (x,))
    circular = torch.nn.functional.pad(x, (1, 1, 0, 0), mode="circular")
    torch.testing.assert_close(loop_pad_width(x, 1), circular)


# --- the fast paths compute the plain function -------------------------------------


def _plain_upsample_conv(x, conv):
    return conv(nn.functional.interpolate(x, scale_factor=2, mode="nearest"))


@pytest.mark.parametrize("loop", [True, False])
@pytest.mark.parametrize("bias", [True, False])
@pytest.mark.parametrize("channels_last", [True, False])
def test_upsample_then_conv3x3_is_one_transposed_conv_of_the_low_res_map(loop, bias, channels_last):
    torch.manual_seed(11)
    conv = conv3x3(5, 4, loop=loop, bias=bias).double()
    x = torch.randn(3, 5, 4, 6, dtype=torch.float64)
    if channels_last:
        x = x.contiguous(memory_format=torch.channels_last)
    x.requires_grad_()
    fast, plain = upsample_conv3x3(x, conv), _plain_upsample_conv(x, conv)
    assert fast.shape == plain.shape == (3, 4, 8, 12)
    torch.testing.assert_close(fast, plain, rtol=1e-12, atol=1e-12)
    weights = [x, *conv.parameters()]
    g = torch.randn_like(plain)
    for a, b in zip(torch.autograd.grad(fast, weights, g), torch.autograd.grad(plain, weights, g)):
        torch.testing.assert_close(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("modality", ["vision", "map"])  # loop padding and zero padding
@pytest.mark.parametrize("train", [True, False])
def test_decoder_phase_upsampling_equals_plain_upsampling_in_float32(net, modality, train):
    decoder = net.decoders[modality]
    randomise_batchnorm_statistics(decoder, torch.Generator().manual_seed(12))
    decoder.train(train)
    h = torch.randn(6, HIDDEN, generator=torch.Generator().manual_seed(13), requires_grad=True)
    outputs, grads = [], []
    for phase in (True, False):
        decoder.phase_upsample = phase
        y = decoder(h)
        target = torch.rand(y.shape, generator=torch.Generator().manual_seed(14))
        outputs.append(y)
        grads.append(torch.autograd.grad((y - target).pow(2).sum(), [h, *decoder.parameters()]))
    decoder.phase_upsample = True
    decoder.eval()
    assert outputs[0].is_contiguous()
    torch.testing.assert_close(outputs[0], outputs[1])
    names = ["h"] + [n for n, _ in decoder.named_parameters()]
    for name, a, b in zip(names, *grads):
        # float32 sums in another order: errors ~1e-6 of each gradient's scale (a sum over
        # 4,096 pixels per image); element-wise relative error is meaningless for the near-zero
        # entries that training-mode batch norm leaves.
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5 * float(b.abs().max()), msg=name)


def _tied_frames(shape, n=4, seed=15):
    """Images of flat 2x2-aligned and unaligned blocks: many equal values in every pooling window,
    as real frames have, so ties in the max-pool are exercised."""
    g = torch.Generator().manual_seed(seed)
    c, h, w = shape
    coarse = torch.rand(n, c, h // 4, w // 4, generator=g)
    x = coarse.repeat_interleave(4, -2).repeat_interleave(4, -1)
    return x.roll((1, 3), dims=(-2, -1))


@pytest.mark.parametrize("channels_last", [True, False])
def test_compact_max_pool_is_torchs_max_pool_exactly(channels_last):
    x = _tied_frames((3, 8, 12), n=2).mul(4).round()  # ties in most windows
    x = x + 0.1 * torch.randn(x.shape, generator=torch.Generator().manual_seed(17)) * (x > 2)
    if channels_last:
        x = x.contiguous(memory_format=torch.channels_last)
    a, b = x.clone().requires_grad_(), x.clone().requires_grad_()
    ya, yb = max_pool2x2(a), nn.functional.max_pool2d(b, 2)
    # exact: pooling selects values and routes gradients, it does no arithmetic
    assert torch.equal(ya, yb)
    g = torch.randn(ya.shape, generator=torch.Generator().manual_seed(18))
    ya.backward(g)
    yb.backward(g)
    assert torch.equal(a.grad, b.grad)
    assert a.grad.is_contiguous(memory_format=torch.channels_last) == channels_last
    with torch.no_grad():  # no autograd: torch's pool as it is
        assert torch.equal(max_pool2x2(x), yb)
    with pytest.raises(ValueError):
        max_pool2x2(torch.rand(1, 1, 3, 4, requires_grad=True))


@pytest.mark.parametrize("modality", ["vision", "map"])
@pytest.mark.parametrize("train", [True, False])
@pytest.mark.parametrize("flag", ["relu_after_pool", "compact_pool"])
def test_encoder_pooling_levers_compute_exactly_the_plain_function(net, modality, train, flag):
    encoder = net.encoders[modality]
    randomise_batchnorm_statistics(encoder, torch.Generator().manual_seed(16))
    encoder.train(train)
    for x in (_tied_frames(SHAPES[modality]), torch.rand(4, *SHAPES[modality])):
        outputs, grads = [], []
        for on in (True, False):
            setattr(encoder, flag, on)
            f = encoder(x)
            outputs.append(f)
            grads.append(torch.autograd.grad(f.pow(2).sum(), list(encoder.parameters())))
        setattr(encoder, flag, True)
        # exact: max and relu commute and pooling only selects, so both run the same arithmetic
        torch.testing.assert_close(outputs[0], outputs[1], rtol=0, atol=0)
        for a, b in zip(*grads):
            torch.testing.assert_close(a, b, rtol=0, atol=0)
    encoder.eval()


def test_a_centring_encoder_subtracts_the_training_inputs_running_mean_and_nothing_else():
    """centre_input: the first training batch sets the mean input, later ones move it by batch
    norm's momentum (0.1), eval mode keeps it; the encoder is the plain one on the input less
    that mean, and the mean is saved with the weights."""
    torch.manual_seed(3)
    shape = SHAPES["map"]
    centring = ConvEncoder(shape, (16, 32, 64, 64), (64, FEATURE), loop=False, centre_input=True)
    plain = ConvEncoder(shape, (16, 32, 64, 64), (64, FEATURE), loop=False)
    plain.load_state_dict({k: v for k, v in centring.state_dict().items()
                           if not k.startswith("input_")})
    first, second = torch.rand(6, *shape), torch.rand(6, *shape)
    centring(first), plain(first - first.mean(0))   # (the same batch-norm statistics)
    torch.testing.assert_close(centring.input_mean, first.mean(0))
    mean = first.mean(0).lerp(second.mean(0), 0.1)
    centring(second), plain(second - mean)
    torch.testing.assert_close(centring.input_mean, mean)
    centring.eval(), plain.eval()
    torch.testing.assert_close(centring(first), plain(first - mean))
    torch.testing.assert_close(centring.input_mean, mean)
    loaded = ConvEncoder(shape, (16, 32, 64, 64), (64, FEATURE), loop=False, centre_input=True)
    loaded.load_state_dict(centring.state_dict())
    torch.testing.assert_close(loaded.eval()(second), centring(second))
    assert not hasattr(plain, "input_mean")


@pytest.mark.parametrize("modality", ["vision", "map"])
def test_memory_format_does_not_change_the_function(net, modality):
    net.eval()
    x = torch.rand(3, *SHAPES[modality])
    h = torch.randn(3, HIDDEN)
    fast = net.encode(modality, x), net.decode(modality, h)
    for part in (net.encoders[modality], net.decoders[modality]):
        part.channels_last = False
    try:
        plain = net.encode(modality, x), net.decode(modality, h)
    finally:
        for part in (net.encoders[modality], net.decoders[modality]):
            part.channels_last = True
    for a, b in zip(fast, plain):
        torch.testing.assert_close(a, b)
        assert b.is_contiguous()


def flushes_subnormals() -> bool:
    """Does this process's torch flush subnormal floats to zero?"""
    return (torch.tensor([1e-39]) * 1.0).item() == 0.0


def mmapped_bytes() -> int | None:
    """glibc's count of heap memory served by mmap (mallinfo2().hblkhd), None off glibc."""
    import ctypes
    import ctypes.util

    class MallInfo2(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in (
            "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
            "fordblks", "keepcost")]
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.mallinfo2.restype = MallInfo2
    except (OSError, AttributeError):
        return None
    return libc.mallinfo2().hblkhd


def mmapped_while_held(nbytes: int) -> int:
    """How much more memory glibc serves by mmap while a tensor of `nbytes` lives (allocated,
    never touched: no page is faulted in)."""
    before = mmapped_bytes()
    x = torch.empty(nbytes, dtype=torch.uint8)
    grown = mmapped_bytes() - before
    del x
    return grown


def test_runtime_settings_apply_and_can_be_undone(monkeypatch):
    """configure_runtime sets torch's threads, flushes subnormal floats to zero, asks torch for
    huge pages and (reuse_memory) keeps freed memory for reuse: a large tensor then comes from
    the heap instead of a fresh mmap. Each is undone: subnormals kept again, glibc's mmap back."""
    threads, flushing = torch.get_num_threads(), flushes_subnormals()
    monkeypatch.delenv("THP_MEM_ALLOC_ENABLE", raising=False)  # and restored afterwards
    try:
        torch.set_flush_denormal(False)
        assert not flushes_subnormals()
        settings = configure_runtime(threads=1, reuse_memory=False)
        assert torch.get_num_threads() == 1 and flushes_subnormals()
        assert os.environ["THP_MEM_ALLOC_ENABLE"] == "1" and settings["huge_pages"]
        torch.set_flush_denormal(False)
        assert not flushes_subnormals()
        if mmapped_bytes() is not None:
            # Past glibc's largest mmap threshold (32 MB: it raises the threshold as mmapped
            # blocks are freed), each tensor larger than the last, so that no free block of the
            # heap fits it (glibc would serve that from the heap whatever the setting).
            release_memory()
            assert mmapped_while_held(128 << 20) >= 128 << 20   # glibc's default: an mmap
            assert reuse_freed_memory(True)
            assert mmapped_while_held(256 << 20) == 0           # from the heap, kept
            reuse_freed_memory(False)
            assert mmapped_while_held(512 << 20) >= 512 << 20   # undone
            release_memory()
    finally:
        reuse_freed_memory(False)
        torch.set_flush_denormal(flushing)
        torch.set_num_threads(threads)


# --- masking ---------------------------------------------------------------------


def test_keep_mask_never_hides_step_0_and_hides_prob_mask_of_the_rest():
    prob = 0.3
    keep = sample_keep_mask(200, 101, prob, generator=torch.Generator().manual_seed(0))
    assert keep.dtype == torch.bool and keep.shape == (200, 101)
    assert keep[:, 0].all()
    hidden = (~keep[:, 1:]).float().mean().item()
    n = 200 * 100
    assert abs(hidden - prob) < 5 * math.sqrt(prob * (1 - prob) / n)


def test_keep_mask_extremes_and_bad_probabilities():
    assert sample_keep_mask(4, 10, 0.0).all()
    keep = sample_keep_mask(4, 10, 1.0)
    assert keep[:, 0].all() and not keep[:, 1:].any()
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError):
            sample_keep_mask(4, 10, bad)


def test_keep_mask_at_a_rate_per_sequence():
    rates = torch.tensor([0.0, 1.0, 0.5, 0.0])
    keep = sample_keep_mask(4, 400, rates, generator=torch.Generator().manual_seed(0))
    assert keep[0].all() and keep[3].all() and keep[1, 0] and not keep[1, 1:].any()
    assert abs((~keep[2, 1:]).float().mean().item() - 0.5) < 5 * math.sqrt(0.25 / 399)
    with pytest.raises(ValueError):
        sample_keep_mask(2, 10, torch.tensor([0.5, 1.2]))
    per_step = torch.tensor([[0.0] * 5 + [1.0] * 5, [1.0] * 5 + [0.0] * 5])   # a rate per step
    keep = sample_keep_mask(2, 10, per_step)
    assert keep[0, :5].all() and not keep[0, 5:].any()
    assert keep[1, 0] and not keep[1, 1:5].any() and keep[1, 5:].all()


def test_a_prediction_stage_trained_at_several_mask_rates_masks_each_sequence_at_one(make_cfg):
    """train_masks: each training sequence's rate drawn from the list (here the one rate 0),
    whatever prob_mask (which validation and the final figures keep) says; with mask_stretch,
    each stretch of steps at its own."""
    from cogmap.commands.train import stage_datamodule
    from cogmap.stages.network import build_network
    cfg = make_cfg("stage=pretrain", "method.train_masks=[0.0]")   # (mask.pretrain: 0.99)
    stage = instantiate(cfg.stage.module, net=build_network(cfg.model.net, 0), seed=0)
    data = stage_datamodule(cfg, instantiate(cfg.room))
    data.setup()
    batch = next(iter(data.train_dataloader()))
    seen, original = {}, stage.net.predict

    def spy(modality, obs, motions, keep, **kwargs):
        seen["keep"] = keep
        return original(modality, obs, motions, keep, **kwargs)

    stage.net.predict, stage.log_losses = spy, lambda *args, **kwargs: None
    stage.training_step(batch, 0)
    assert seen["keep"].all()   # every training sequence at rate 0: all seen
    with pytest.raises(CogmapError, match="train_masks"):
        PredictionStage(stage.net, "vision", ["lstm"], 0.99, 0.001, train_masks=[0.5, 2.0])
    # mask_stretch: stretches of a mean length at one rate each, ending at random steps; with
    # the rates 0 and 1 a stretch is all seen or all hidden (step 0 always seen)
    from cogmap.stages.prediction import drawn_rates
    rates = drawn_rates([0.0, 1.0], 400, 100, 10, torch.Generator().manual_seed(0))
    # (rates are picked from the list, not computed: a step's change is exactly 0 or +-1, and
    # `!= 0` below compares no sum whose order a CPU could change)
    changes = (rates.diff(dim=1) != 0).float().mean().item()
    assert abs(changes - 0.1 * 0.5) < 0.01   # a new stretch every 10 steps, half of them new rates
    ends = (rates.diff(dim=1) != 0).float().mean(dim=0)   # not every so many steps: at any step
    assert ends.min().item() > 0.0 and ends.max().item() < 0.15
    assert drawn_rates([0.0, 1.0], 3, 100, 0, torch.Generator()).shape == (3,)   # one a sequence
    stage.train_masks, stage.mask_stretch = [0.0, 1.0], 3
    many = {key: value.repeat(16, *[1] * (value.dim() - 1)) for key, value in batch.items()}
    stage.training_step(many, 0)   # 16 copies: enough draws that sequences switch somewhere
    keep = seen["keep"]
    assert (keep[:, 1:].float().diff(dim=1) != 0).any()   # within a sequence, seen and hidden
    with pytest.raises(CogmapError, match="mask_stretch"):
        PredictionStage(stage.net, "vision", ["lstm"], 0.99, 0.001, mask_stretch=-1)
    # align_weight: the batch predicted under two masks, their states pulled together
    logged = {}
    stage.log_losses = lambda split, losses, n: logged.update(losses)
    stage.align_weight, stage.train_masks = 0.5, [0.0]   # both runs see everything: one state
    loss = stage.training_step(many, 0)
    assert logged["align"].item() < 1e-10 and torch.isclose(loss, logged["mse"] * 10)   # 10 steps
    stage.train_masks = [0.0, 1.0]                       # seen in one, hidden in the other
    loss = stage.training_step(many, 0)
    assert logged["align"].item() > 1e-4
    assert torch.isclose(loss, logged["mse"] * 10 + 0.5 * logged["align"])
    with pytest.raises(CogmapError, match="align_weight"):
        PredictionStage(stage.net, "vision", ["lstm"], 0.99, 0.001, align_weight=-1)
    with pytest.raises(CogmapError, match="mask_stretch"):
        PredictionStage(stage.net, "vision", ["lstm"], 0.99, 0.001, mask_stretch=0.5)


# --- motion generator and navigation ----------------------------------------------


def test_motion_generator_is_causal_with_one_step_lookahead():
    torch.manual_seed(4)
    gen = MotionGenerator(FEATURE, HIDDEN, MOTION)
    features = torch.randn(3, 7, FEATURE)  # f_1 .. f_{T+1}, T = 6
    motions = gen(features)
    assert motions.shape == (3, 6, MOTION)
    for t in range(6):
        later = features.clone()
        later[:, t + 2 :] += 1.0  # f_{t+2} onwards (0-based index t+2)
        torch.testing.assert_close(gen(later)[:, : t + 1], motions[:, : t + 1])
        nxt = features.clone()
        nxt[:, t + 1] += 1.0  # f_{t+1}: what m_t must explain
        assert not torch.allclose(gen(nxt)[:, t], motions[:, t])
    assert gen(100 * features).abs().max() <= 1.0


def test_displacement_generator_motions_are_differences_of_one_place_read_out():
    """m_t = g(f_{t+1}) - g(f_t): each motion sees only its two frames, and a walk's motions sum
    to g(last) - g(first), so they cannot carry where the square is, only how far it moved."""
    torch.manual_seed(6)
    gen = DisplacementMotionGenerator(FEATURE, HIDDEN, MOTION)
    features = torch.randn(3, 7, FEATURE)
    motions = gen(features)
    assert motions.shape == (3, 6, MOTION)
    place = gen.place(features)
    torch.testing.assert_close(motions.sum(1), place[:, -1] - place[:, 0])
    for t in range(6):
        other = features.clone()
        other[:, [i for i in range(7) if i not in (t, t + 1)]] += 1.0
        torch.testing.assert_close(gen(other)[:, t], motions[:, t])
    # no move, no motion: zero up to float32 rounding (a BLAS kernel may round one row of a
    # matrix product differently by its position in the batch; seen on an Intel Xeon)
    still = gen(features[:, [2, 2, 2]])
    torch.testing.assert_close(still, torch.zeros_like(still), rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="two features"):
        gen(features[:, :1])


def test_state_displacement_generator_reads_how_the_one_step_state_moved():
    """m_t = A (h_p(f_{t+1}) - h_p(f_t)) with h_p the shared LSTM's one-step state: CogMap hands
    the generator those states, so each motion sees only its two frames, through the LSTM."""
    torch.manual_seed(7)
    net = paper_network(f"model.feature_size={FEATURE}", f"model.hidden_size={HIDDEN}",
                        f"model.motion_size={MOTION}")
    net.motion_generator = StateDisplacementMotionGenerator(FEATURE, HIDDEN, MOTION)
    features = torch.randn(3, 7, FEATURE)
    motions = net.generate_motions(features)
    assert motions.shape == (3, 6, MOTION)
    gen = net.motion_generator
    # the gain is set by the first walks: their motions are one unit long (RMS), and it stays
    assert gen.gain > 0
    torch.testing.assert_close(motions.pow(2).sum(-1).mean(), torch.tensor(1.0))
    first, last = (net.lstm.one_step_state(features[:, i])[0] for i in (0, -1))
    torch.testing.assert_close(motions.sum(1), gen.gain * gen.read_out(last - first))
    gain = gen.gain.clone()
    net.generate_motions(2 * features)
    assert gen.gain == gain and "gain" in gen.state_dict()
    for t in range(6):
        other = features.clone()
        other[:, [i for i in range(7) if i not in (t, t + 1)]] += 1.0
        torch.testing.assert_close(net.generate_motions(other)[:, t], motions[:, t])
    motions.sum().backward()
    assert net.motion_generator.read_out.weight.grad is not None


def test_navigator_output_is_a_bounded_motion():
    torch.manual_seed(5)
    nav = NavigationModule(HIDDEN, MOTION)
    h_goal, h = torch.randn(4, HIDDEN), torch.randn(4, HIDDEN)
    m = nav(h_goal, h)
    assert m.shape == (4, MOTION)
    assert nav(100 * h_goal, h).abs().max() <= 1.0
    torch.testing.assert_close(nav(h, h), torch.tanh(nav.to_motion.bias).expand(4, MOTION),
                               rtol=1e-6, atol=1e-7)


def test_navigate_steps_the_lstm_with_navigator_motions(net):
    torch.manual_seed(6)
    h0, c0 = torch.randn(2, HIDDEN), torch.randn(2, HIDDEN)
    h_goal = torch.randn(2, HIDDEN)
    out = net.navigate(h_goal, (h0, c0), steps=4)
    assert out["h"].shape == (2, 4, HIDDEN) and out["motions"].shape == (2, 4, MOTION)
    m0 = net.navigator(h_goal, h0)
    h1, _ = net.lstm.step(torch.zeros(2, FEATURE), m0, (h0, c0))
    torch.testing.assert_close(out["motions"][:, 0], m0)
    torch.testing.assert_close(out["h"][:, 0], h1)


# --- shared LSTM and prediction -------------------------------------------------


def test_state_of_is_one_lstm_step_from_zeros_with_zero_motion(net):
    net.eval()
    x = torch.rand(4, *SHAPES["vision"])
    h, c = net.state_of("vision", x)
    # The LSTM equations by hand, gates in PyTorch's order (input, forget, cell, output).
    lstm = net.lstm.lstm
    inputs = torch.cat([net.encode("vision", x), torch.zeros(4, MOTION)], dim=1)
    gates = inputs @ lstm.weight_ih_l0.T + lstm.bias_ih_l0 + lstm.bias_hh_l0  # h_0 = 0
    i, f, g, o = gates.chunk(4, dim=1)
    c_expected = torch.sigmoid(i) * torch.tanh(g)  # c_0 = 0
    torch.testing.assert_close(c, c_expected)
    torch.testing.assert_close(h, torch.sigmoid(o) * torch.tanh(c_expected))


def test_lstm_forward_and_step_agree_and_reset_changes_weights():
    torch.manual_seed(7)
    lstm = SharedLSTM(FEATURE, MOTION, HIDDEN)
    f, m = torch.randn(2, 5, FEATURE), torch.randn(2, 5, MOTION)
    h, (h_n, c_n) = lstm(f, m)
    state = None
    for t in range(5):
        h_t, state = lstm.step(f[:, t], m[:, t], state)
        torch.testing.assert_close(h_t, h[:, t])
    torch.testing.assert_close(state[0], h_n)
    torch.testing.assert_close(state[1], c_n)
    before = lstm.lstm.weight_hh_l0.clone()
    lstm.reset_parameters()
    assert not torch.equal(before, lstm.lstm.weight_hh_l0)


def _sequences(modality, batch=3, steps=6, prob=0.5, seed=8):
    g = torch.Generator().manual_seed(seed)
    obs = torch.rand(batch, steps + 1, *SHAPES[modality], generator=g)
    motions = (2 * torch.rand(batch, steps, MOTION, generator=g) - 1).requires_grad_()
    keep = sample_keep_mask(batch, steps, prob, generator=g)
    state = (torch.randn(batch, HIDDEN, generator=g), torch.randn(batch, HIDDEN, generator=g))
    return obs, motions, keep, state


def _loss_and_grads(net, out, obs, motions):
    loss = ((out["pred"] - obs[:, 1:]) ** 2).mean() + out["h"].pow(2).mean()
    params = [p for p in net.parameters()]
    grads = torch.autograd.grad(loss, params + [motions], allow_unused=True)
    return {name: g for (name, _), g in zip(list(net.named_parameters()) + [("motions", None)], grads)}


@pytest.mark.parametrize("modality", SHAPES)
@pytest.mark.parametrize("with_state", [False, True])
def test_fast_predict_equals_naive_predict_in_eval_mode(net, modality, with_state):
    randomise_batchnorm_statistics(net, torch.Generator().manual_seed(9))
    net.eval()
    obs, motions, keep, state = _sequences(modality)
    state = state if with_state else None
    fast = net.predict(modality, obs, motions, keep, state)
    naive = net.predict_naive(modality, obs, motions, keep, state)
    assert fast["pred"].shape == obs[:, 1:].shape
    assert fast["h"].shape == (3, 6, HIDDEN)
    for key in ("pred", "h", "features"):
        torch.testing.assert_close(fast[key], naive[key])
    assert (fast["features"][~keep] == 0).all()
    torch.testing.assert_close(fast["state"], naive["state"])

    fast_grads = _loss_and_grads(net, fast, obs, motions)
    naive_grads = _loss_and_grads(net, naive, obs, motions)
    assert fast_grads["motions"] is not None
    for name, g in fast_grads.items():
        if g is None:  # parameters of the other modalities
            assert naive_grads[name] is None, name
        else:
            torch.testing.assert_close(g, naive_grads[name], msg=name)
    assert fast_grads[f"encoders.{modality}.fcs.0.0.weight"].abs().sum() > 0


def test_fast_predict_equals_naive_in_training_mode_when_nothing_is_masked(net):
    # With every frame kept both encode the same batch, so BN statistics agree.
    net.train()
    obs, motions, _, _ = _sequences("vision")
    keep = torch.ones(3, 6, dtype=torch.bool)
    fast = net.predict("vision", obs, motions, keep)
    naive = net.predict_naive("vision", obs, motions, keep)
    torch.testing.assert_close(fast["pred"], naive["pred"])
    torch.testing.assert_close(fast["h"], naive["h"])


@pytest.mark.parametrize("modality", ["vision", "touch"])
def test_encode_all_is_the_naive_function_in_training_mode(net, modality):
    # With frames masked, batch norm sees every frame (encode_all, the paper's function) or
    # the kept ones only (the fast path): only the first is what predict_naive computes.
    net.train()
    obs, motions, keep, _ = _sequences(modality, prob=0.7)
    assert keep.sum() < keep.numel()
    naive = net.predict_naive(modality, obs, motions, keep)
    every = net.predict(modality, obs, motions, keep, encode_all=True)
    kept_only = net.predict(modality, obs, motions, keep)
    for key in ("pred", "h", "features"):
        torch.testing.assert_close(every[key], naive[key])
    assert (every["features"][~keep] == 0).all()
    assert not torch.allclose(kept_only["h"], naive["h"])
    every_grads = _loss_and_grads(net, every, obs, motions)
    naive_grads = _loss_and_grads(net, naive, obs, motions)
    for name, g in every_grads.items():
        if g is not None:
            torch.testing.assert_close(g, naive_grads[name], msg=name)


def test_predict_reads_only_the_first_T_frames_and_checks_shapes(net):
    net.eval()
    obs, motions, keep, _ = _sequences("hearing")
    with_target = net.predict("hearing", obs, motions, keep)
    inputs_only = net.predict("hearing", obs[:, :-1], motions, keep)
    torch.testing.assert_close(with_target["pred"], inputs_only["pred"])
    with pytest.raises(ValueError):
        net.predict("hearing", obs[:, :-2], motions, keep)
    with pytest.raises(ValueError):
        net.predict("hearing", obs, motions[:, :-1], keep)


# --- construction from the config ------------------------------------------------

# The paper's network written out (Figures 3, 7, 10; Sections 3.3, 4.3, 5.2).
CONFIG = """
_target_: cogmap.models.CogMap
lstm: {_target_: cogmap.models.SharedLSTM, feature_size: 64, motion_size: 2, hidden_size: 128}
encoders:
  vision: {_target_: cogmap.models.ConvEncoder, in_shape: [3, 16, 64], channels: [16, 32, 64], fc: [64, 64], loop: true}
  hearing: {_target_: cogmap.models.MLPEncoder, in_size: 4, hidden: [64, 64, 64]}
  touch: {_target_: cogmap.models.MLPEncoder, in_size: 16, hidden: [64, 64, 64]}
  map: {_target_: cogmap.models.ConvEncoder, in_shape: [3, 64, 64], channels: [16, 32, 64, 64], fc: [64, 64], loop: false}
decoders:
  vision: {_target_: cogmap.models.ConvDecoder, out_shape: [3, 16, 64], fc: [64, 64], channels: [32, 16, 16, 3], loop: true, in_size: 128, start_channels: 64}
  hearing: {_target_: cogmap.models.MLPDecoder, out_size: 4, hidden: [64, 64], in_size: 128}
  touch: {_target_: cogmap.models.MLPDecoder, out_size: 16, hidden: [64, 64], in_size: 128}
  map: {_target_: cogmap.models.ConvDecoder, out_shape: [3, 64, 64], fc: [64, 64], channels: [64, 32, 16, 16, 3], loop: false, in_size: 128, start_channels: 64}
motion_generator: {_target_: cogmap.models.MotionGenerator, feature_size: 64, hidden_size: 128, motion_size: 2}
navigator: {_target_: cogmap.models.NavigationModule, hidden_size: 128, motion_size: 2}
"""


def test_the_config_builds_the_papers_network(net):
    """The network a run builds from its modalities' files and conf/model/ is the paper's, part
    for part and shape for shape."""
    hydra_utils = pytest.importorskip("hydra.utils")
    omegaconf = pytest.importorskip("omegaconf")
    built = hydra_utils.instantiate(omegaconf.OmegaConf.create(CONFIG))
    assert isinstance(built, CogMap)
    # (and ours beside it: the outcome of a motion, which only a walls stage teaches and an
    # untaught network never calls)
    ours = {k: v for k, v in net.state_dict().items() if not k.startswith("outcome.")}
    assert {k for k in net.state_dict() if k not in ours} and not net.knows_walls
    expected = {k: v.shape for k, v in ours.items()}
    assert {k: v.shape for k, v in built.state_dict().items()} == expected
    built.load_state_dict(ours)
