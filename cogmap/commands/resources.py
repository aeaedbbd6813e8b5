"""Whether a stage fits the machine's memory, estimated from its config before any work: its
data set (every split it loads, as the cache stores it), its network (weights, gradients, Adam's
moments, a checkpoint's copy) and one training batch's activations. A config that would not fit
is refused in one line saying what it would need and what there is, instead of growing until
the kernel kills it (or the machine with it).

The estimate is cheap: the network is built on the meta device (shapes, no memory), one frame
of each sense is drawn for its shape, and the data modules are built without their data."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import nn

from cogmap.config.modalities import learnt_by
from cogmap.errors import CogmapError
from cogmap.runs.io import size_text
from cogmap.stages.data import stage_datamodule
from cogmap.stages.network import build_network

# Bytes per parameter: float32 weights and gradients, Adam's two moments, and the copy a
# checkpoint is serialised into before it is written (cogmap.runs.io).
PARAM_BYTES = 4 * 6
# float32 values the shared LSTM keeps per frame and state unit for the backward pass (its four
# gates, the cell and the state, roughly).
LSTM_VALUES = 8
# Sequences the data generator renders at once (cogmap.data.generate.CHUNK), as float32 frames
# beside their stored copy.
RENDER_CHUNK = 50


def available_bytes() -> int:
    """Memory this process could still use: the kernel's MemAvailable, or less where a control
    group caps the process."""
    found = []
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                found.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError):
        pass
    if not found:
        found.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES"))
    for limit, usage in (("memory.max", "memory.current"),                          # cgroup v2
                         ("memory/memory.limit_in_bytes", "memory/memory.usage_in_bytes")):
        try:
            cap = (Path("/sys/fs/cgroup") / limit).read_text().strip()
            used = (Path("/sys/fs/cgroup") / usage).read_text().strip()
            if cap.isdigit() and int(cap) < 1 << 60:
                found.append(max(int(cap) - int(used), 0))
        except (OSError, ValueError):
            pass
    return min(found)


def frame(sense, room) -> tuple[tuple[int, ...], int]:
    """The shape of one frame of `sense` and the bytes the cache stores it in (images as
    uint8, other senses as float32: cogmap.data.generate.to_storage)."""
    shape = np.asarray(sense(room, room.inside(np.zeros((1, 2))))).shape[1:]
    return shape, int(np.prod(shape)) * (1 if len(shape) == 3 else 4)


def data_bytes(module, room) -> tuple[int, int]:
    """(bytes a data module holds once loaded, bytes its generation holds besides at its
    peak), from its sizes and the shape of one frame."""
    from cogmap.data import JointDataModule, NavigationDataModule, SequenceDataModule
    if isinstance(module, JointDataModule):
        parts = [data_bytes(p, room) for p in module.parts.values()]
        return sum(p[0] for p in parts), max(p[1] for p in parts)
    held, peak = data_bytes(module.reference, room) if getattr(module, "reference", None) \
        else (0, 0)
    n = sum(module.n.values())
    if isinstance(module, NavigationDataModule):
        (_, vision), (_, external) = frame(type(room).vision, room), frame(type(room).external_map, room)
        return held + n * (vision + external + 16), max(peak, n * 4 * (vision + external))
    if isinstance(module, SequenceDataModule):
        frames = module.steps + 1
        walk = frames * 8 + module.steps * 8   # positions and motions, float32
        shape, stored = frame(module.sense, room)
        own = n * (walk + (0 if module.render_frames else frames * stored))
        render = 0 if module.render_frames else \
            min(n, RENDER_CHUNK) * frames * int(np.prod(shape)) * 4 * 2
        return held + own, max(peak, render + n * frames * 16)   # (the walk drawn in float64)
    return held, peak   # a data module of one's own: its size is not known here


def activation_values(module: nn.Module, make_input) -> int:
    """float32 values the leaf layers of `module` (built on the meta device) output for one
    input frame."""
    values = []
    leaves = [m for m in module.modules() if not list(m.children())]
    hooks = [m.register_forward_hook(lambda _m, _i, out: values.append(
        out.numel() if isinstance(out, torch.Tensor) else 0)) for m in leaves]
    # Batch norm gives its input's shape; on the meta device it is decomposed into many small
    # operations (a quarter of a second per network), so it passes its input on here.
    norms = [m for m in leaves if isinstance(m, nn.modules.batchnorm._NormBase)]
    for norm in norms:
        norm.forward = lambda x: x
    try:
        with torch.device("meta"), torch.no_grad():
            module.eval()(make_input(1))
    finally:
        for hook in hooks:
            hook.remove()
        for norm in norms:
            del norm.forward
    return sum(values)


def stage_sensed(cfg: DictConfig) -> tuple[list[str], int]:
    """The modalities a training step of the stage encodes and decodes, and the frames of
    each in one batch."""
    batch, steps = cfg.data.batch_size, cfg.schedule[cfg.stage.schedule_key].steps
    if cfg.modality == "joint":
        return learnt_by(cfg.modalities, "pretrain", "extend"), batch * (steps + 1)
    if cfg.modality in cfg.modalities:
        return [cfg.modality], batch * (steps + 1)
    return [m for m in cfg.modalities if m in ("vision", "map")], batch   # start and goal frames


def estimate(cfg: DictConfig) -> dict[str, int]:
    """Bytes the stage of `cfg` would hold at once: {"data set", "network", "one batch"}."""
    room = instantiate(cfg.room)
    held, generating = data_bytes(stage_datamodule(cfg, room), room)
    sensed, frames = stage_sensed(cfg)
    per_frame = LSTM_VALUES * cfg.model.hidden_size
    try:
        with torch.device("meta"):
            net = build_network(cfg.model.net, cfg.seed)
    except Exception:  # a part of one's own that cannot be built without memory: not estimated
        net, sensed = nn.Module(), []
    network = sum(p.numel() for p in net.parameters()) * PARAM_BYTES
    for m in sensed:
        shape, _ = frame(instantiate(cfg.modalities[m].sense), room)
        per_frame += activation_values(net.encoders[m], lambda n: torch.empty(n, *shape))
        per_frame += activation_values(net.decoders[m],
                                       lambda n: torch.empty(n, cfg.model.hidden_size))
    batch = frames * per_frame * 4
    # The final evaluation gathers the held-out states (every step of every test walk).
    states = cfg.data.n_test * (cfg.data.steps + 1) * cfg.model.hidden_size * 4 * 2
    return {"data set": held + generating, "network": network, "one batch": batch + states}


HINTS = {"data set": "data.n_train, data.n_val, data.n_test or data.steps",
         "network": "model.hidden_size or model.feature_size",
         "one batch": "data.batch_size, data.steps or model.hidden_size"}


def check_fits(cfg: DictConfig, available: int | None = None) -> None:
    """Refuse the stage in one line if its estimate is more than the memory available."""
    parts = estimate(cfg)
    need = sum(parts.values())
    available = available_bytes() if available is None else available
    if need > available:
        largest = max(parts, key=parts.get)
        raise CogmapError(
            f"stage {cfg.stage.name} would need about {size_text(need)} of memory ("
            + ", ".join(f"{k} {size_text(v)}" for k, v in parts.items())
            + f") and {size_text(available)} is available; lower {HINTS[largest]}")
