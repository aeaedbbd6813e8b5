"""Training throughput of every stage at the paper's settings, and what each speed-up brings.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/throughput.py --threads 1   # machine shared
    .venv/bin/python benchmarks/throughput.py                                 # alone: 2 threads
    .venv/bin/python benchmarks/throughput.py --levers                        # each lever on/off
    .venv/bin/python benchmarks/throughput.py --compile                       # torch.compile too

Each stage is composed from the project's Hydra configs exactly as `cogmap-train stage=...`
composes it (paper network, trainable and frozen parts, prob_mask, Adam), and trained on one
batch of real simulator sequences (batch 10 of 100 steps, rendered here; the navigation stage
takes 10 start-goal pairs and simulates T_nav = 30 steps). A training step is the stage's own
`training_step` (forward and loss), backward and the optimizer step. After warm-up, the median
of several steps is reported as frames per second, a frame being one time step of one sequence
(batch x steps: 1,000 per step for the prediction and map stages, 300 for navigation).

The naive reference (pretrain) is the same network written the obvious way: the shared LSTM
stepped one step at a time in Python, the encoder run on every frame (masked ones are zeroed
after), plain up-sampling then 3x3 convolution, ReLU before a plain max-pool, NCHW memory. It
is timed in the same process on the same batch, and its loss is checked against the fast path's
(eval mode: the same function; see CogMap's docstring on batch-norm statistics in training).

The process is set up as cogmap.models.runtime.configure_runtime does it: flush-to-zero, huge
pages for torch's large buffers (--no-huge-pages: not), glibc's malloc as it is (--reuse-memory:
freed memory kept for reuse). --levers times each network-level speed-up switched off alone
against all on, round-robin in one process; --compile times torch.compile of the encoders and
decoders against eager, first (compiling) step included.

Peak memory is the resident-set high-water mark of each stage alone (reset between stages
through /proc/self/clear_refs on Linux; elsewhere it is the process's peak so far), the process
itself (torch, Lightning, Hydra: ~0.45 GB) included; the naive reference has its own.

Output (stdout): one JSON object per stage on its own line (with `matmul_gflops` and
`lstm_step_ms`, the machine's speed at the start: benchmarks/machine.py), then a readable table.
The speed-up of the pretrain stage over the naive reference, `speedup_vs_naive`, is the ratio of
the two step times measured round-robin (fast, naive, fast, ...) in that run, not of
`frames_per_s` (timed on its own before) to `naive_frames_per_s`. Other processes on the machine
slow every figure: compare figures of one run, and see benchmarks/README.md for figures measured
alone.
"""
from __future__ import annotations

import argparse
import contextlib
import gc
import json
import os
import statistics
import sys
import time
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import torch
from torch import nn

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from cogmap.models import ConvDecoder, ConvEncoder  # noqa: E402
from cogmap.models.runtime import configure_runtime, release_memory  # noqa: E402
from machine import step_times, yardsticks  # noqa: E402  (benchmarks/machine.py, beside this script)

# key: (stage, modality) as cogmap-pipeline runs them
STAGES = {
    "pretrain": ("pretrain", "vision"),
    "extend_hearing": ("extend", "hearing"),
    "extend_touch": ("extend", "touch"),
    "map": ("map", "map"),
    "navigate": ("navigate", "navigation"),
}

# Flags of the convolutional encoders/decoders, with their fast values (cogmap/models/conv.py).
CONV_FLAGS = {"channels_last": True, "relu_after_pool": True, "compact_pool": True,
              "phase_upsample": True}


# --- memory ---------------------------------------------------------------------------------------

def reset_peak_rss() -> bool:
    """Reset the kernel's resident-set high-water mark of this process (Linux >= 4.0)."""
    gc.collect()
    release_memory()
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def peak_rss_mb() -> float:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024 * 1024 if sys.platform == "darwin" else 1024)


# --- stages ---------------------------------------------------------------------------------------

def compose(stage: str, modality: str, overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    import cogmap.commands.validate  # noqa: F401  (registers the config nodes and the config's resolvers)

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = hydra_compose("config", overrides=[*overrides, f"stage={stage}",
                                                 f"modality={modality}"])
    GlobalHydra.instance().clear()
    return cfg


def sim_batch(cfg, room, batch: int, steps: int, seed: int) -> dict[str, torch.Tensor]:
    """One batch of real simulator data, as the data loaders deliver it (float32 in [0, 1])."""
    from hydra.utils import instantiate

    from cogmap.data import generate

    rng = np.random.default_rng(seed)
    if cfg.modality == "navigation":
        arrays = generate.navigation_pairs(room, batch, rng)
    else:
        spec = cfg.modalities[cfg.modality]
        arrays = generate.sequences(room, instantiate(spec.sense), batch, steps, rng,
                                    start=spec.datamodule.get("start", "uniform"))
    return {k: torch.from_numpy(np.ascontiguousarray(generate.from_storage(v)))
            for k, v in arrays.items()}


def build_stage(key: str, args, overrides: list[str]):
    """(stage module, batch, frames per step) for one pipeline stage."""
    from hydra.utils import instantiate

    stage, modality = STAGES[key]
    cfg = compose(stage, modality, overrides)
    torch.manual_seed(args.seed)
    room = instantiate(cfg.room)
    net = instantiate(cfg.model.net)
    module = instantiate(cfg.stage.module, net=net, seed=args.seed)
    batch = sim_batch(cfg, room, args.batch, args.steps, args.seed)
    if key == "map":  # what MapStage.setup takes from the data module
        from cogmap.data import MapDataModule

        pairs = MapDataModule(room, modality="map", sense=None).correspondence()
        module.register_buffer("corr_vision", torch.as_tensor(pairs["vision"]), persistent=False)
        module.register_buffer("corr_map", torch.as_tensor(pairs["map"]), persistent=False)
        module.read_anchors(room)
    if key == "navigate":  # what NavigateStage.setup takes from the data module: the pairs,
        module.read_pairs(room)   # and the training pairs' start and goal states (this batch's)
        batch["index"] = torch.arange(len(batch["start"]))
        module.keep_endpoints("train", [{k: v[i] for k, v in batch.items()}
                                        for i in range(len(batch["start"]))])
    frames = args.batch * (module.steps if key == "navigate" else args.steps)
    return module, batch, frames


def set_conv_flags(net: nn.Module, **flags) -> None:
    for m in net.modules():
        if isinstance(m, (ConvEncoder, ConvDecoder)):
            for name, value in flags.items():
                if hasattr(m, name):
                    setattr(m, name, value)


def naive_loss(module, batch: dict) -> torch.Tensor:
    """The pretrain loss through CogMap.predict_naive (step-by-step LSTM, every frame encoded)."""
    from cogmap.models import sample_keep_mask
    from cogmap.stages.losses import prediction_loss

    obs, motions = batch["obs"], batch["motions"]
    keep = sample_keep_mask(motions.shape[0], motions.shape[1], module.prob_mask,
                            generator=module.mask_generator(0))
    out = module.net.predict_naive(module.modality, obs, motions, keep)
    return prediction_loss(out["pred"], obs[:, 1:])


def fast_loss(module, batch: dict) -> torch.Tensor:
    return module.training_step(batch, 0)


def fast_masked_loss(module, batch: dict) -> torch.Tensor:
    """naive_loss's loss through CogMap.predict (the fast path): the same mask, one prediction
    (the stage's own training step may mask at several rates and predict twice)."""
    from cogmap.models import sample_keep_mask
    from cogmap.stages.losses import prediction_loss

    obs, motions = batch["obs"], batch["motions"]
    keep = sample_keep_mask(motions.shape[0], motions.shape[1], module.prob_mask,
                            generator=module.mask_generator(0))
    out = module.net.predict(module.modality, obs, motions, keep)
    return prediction_loss(out["pred"], obs[:, 1:])


def make_step(module, batch: dict, loss_fn=fast_loss):
    if getattr(module, "lr_schedule", "constant") != "constant":
        # an lr schedule reads the stage's length from its trainer; the scheduler is not timed.
        # Only while it is built: the step itself runs without a trainer (step 0, no logging).
        module._trainer = SimpleNamespace(estimated_stepping_batches=1000)
    optimizer = module.configure_optimizers()
    module._trainer = None
    if isinstance(optimizer, dict):
        optimizer = optimizer["optimizer"]

    def step() -> float:
        optimizer.zero_grad(set_to_none=True)
        loss = loss_fn(module, batch)
        loss.backward()
        optimizer.step()
        return float(loss.detach())

    return step


@contextlib.contextmanager
def quiet():
    """Lightning warns that self.log has no trainer: the benchmark calls training_step bare."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def measure_stage(key: str, args, overrides: list[str]) -> dict:
    scoped = reset_peak_rss()
    module, batch, frames = build_stage(key, args, overrides)
    module.train()
    with quiet():
        times = step_times(make_step(module, batch), args.warmup, args.repeats)
    step_s = statistics.median(times)
    result = {"stage": key, "frames_per_s": round(frames / step_s, 1),
              "step_s": round(step_s, 4), "frames_per_step": frames,
              "epoch_s": round(step_s * args.n_train / args.batch, 1)}
    result["peak_rss_mb"] = round(peak_rss_mb(), 1)
    result["peak_rss_scope"] = "stage" if scoped else "process"
    if key == "pretrain" and not args.no_naive:
        reset_peak_rss()
        result.update(naive_reference(module, batch, frames, args))
        result["naive_peak_rss_mb"] = round(peak_rss_mb(), 1)
    result["threads"] = torch.get_num_threads()
    return result


def naive_reference(module, batch: dict, frames: int, args) -> dict:
    """Time the naive pretrain step against the fast one, round-robin (so that load from other
    processes slows both alike and the ratio stays honest on a shared machine), each on its own
    copy of the module and both at prob_mask with one prediction; then compare their losses for
    the same weights."""
    import copy

    fast = copy.deepcopy(module)
    naive = copy.deepcopy(module)
    set_conv_flags(naive.net, **{k: not v for k, v in CONV_FLAGS.items()})
    with quiet():
        medians = interleaved({"fast": make_step(fast, batch, fast_masked_loss), "naive":
                               make_step(naive, batch, naive_loss)},
                              max(1, args.warmup // 2), max(3, args.repeats // 2))
    naive_s, fast_s = medians["naive"], medians["fast"]
    del fast
    # Same weights, same batch, same mask, eval mode: the two losses must agree.
    module.eval()
    naive.load_state_dict(module.state_dict())
    naive.eval()
    with torch.no_grad(), quiet():
        loss_fast = float(fast_masked_loss(module, batch))
        loss_naive = float(naive_loss(naive, batch))
    module.train()
    return {"naive_frames_per_s": round(frames / naive_s, 1), "naive_step_s": round(naive_s, 4),
            "fast_step_s_beside_naive": round(fast_s, 4),
            "speedup_vs_naive": round(naive_s / fast_s, 2),
            "eval_loss": loss_fast, "naive_eval_loss": loss_naive,
            "loss_rel_diff": abs(loss_fast - loss_naive) / max(abs(loss_naive), 1e-12)}


# --- levers ---------------------------------------------------------------------------------------

def interleaved(variants: dict, warmup: int, repeats: int) -> dict[str, float]:
    """Median step time of each variant, measured round-robin so that load from other
    processes hits every variant alike."""
    for step in variants.values():
        for _ in range(warmup):
            step()
    times = {name: [] for name in variants}
    for _ in range(repeats):
        for name, step in variants.items():
            t = time.perf_counter()
            step()
            times[name].append(time.perf_counter() - t)
    return {name: statistics.median(ts) for name, ts in times.items()}


class Toggled:
    """A step run with some settings changed, restored afterwards."""

    def __init__(self, step, enter, leave):
        self.step, self.enter, self.leave = step, enter, leave

    def __call__(self):
        self.enter()
        try:
            return self.step()
        finally:
            self.leave()


def lever_rows(key: str, args, overrides: list[str]) -> list[dict]:
    """For one stage: all levers on, then each lever off alone, in the same run."""
    import copy

    module, batch, frames = build_stage(key, args, overrides)
    module.train()
    nets = {}

    def variant(name, **flags):
        m = copy.deepcopy(module)
        set_conv_flags(m.net, **flags)
        nets[name] = m
        return make_step(m, batch)

    variants = {"all levers on": variant("on")}
    for flag in CONV_FLAGS:
        variants[f"{flag} off"] = variant(flag, **{flag: False})
    # The networks as they were before issue 5's conv levers (channels-last was there already).
    variants["phase_upsample + relu_after_pool + compact_pool off"] = variant(
        "before", phase_upsample=False, relu_after_pool=False, compact_pool=False)
    on = variants["all levers on"]
    variants["flush_denormal off"] = Toggled(on, lambda: torch.set_flush_denormal(False),
                                             lambda: torch.set_flush_denormal(True))
    if key == "pretrain":
        m = copy.deepcopy(module)
        variants["fused LSTM + kept-only encoder off"] = make_step(m, batch, naive_loss)
    with quiet():
        medians = interleaved(variants, args.warmup, args.repeats)
    base = medians["all levers on"]
    return [{"stage": key, "variant": name, "step_s": round(s, 4),
             "frames_per_s": round(frames / s, 1), "slowdown_vs_all_on": round(s / base, 3)}
            for name, s in medians.items()]


def compile_rows(key: str, args, overrides: list[str]) -> list[dict]:
    """torch.compile of the stage's network: compile time and step time, against eager."""
    import copy

    module, batch, frames = build_stage(key, args, overrides)
    module.train()
    eager = make_step(module, batch)
    compiled_module = copy.deepcopy(module)
    for name in ("encoders", "decoders"):
        parts = getattr(compiled_module.net, name)
        for k in list(parts.keys()):
            parts[k] = torch.compile(parts[k])
    compiled = make_step(compiled_module, batch)
    with quiet():
        t = time.perf_counter()
        compiled()
        compile_s = time.perf_counter() - t
        medians = interleaved({"eager": eager, "compiled": compiled}, args.warmup, args.repeats)
    return [{"stage": key, "variant": name, "step_s": round(s, 4),
             "frames_per_s": round(frames / s, 1), **({"first_step_s": round(compile_s, 1)}
                                                      if name == "compiled" else {})}
            for name, s in medians.items()]


# --- output ---------------------------------------------------------------------------------------

def table(rows: list[dict], columns: list[str]) -> str:
    cells = [[str(r.get(c, "")) for c in columns] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(columns)]
    line = lambda values: "  ".join(v.rjust(w) if i else v.ljust(w)
                                    for i, (v, w) in enumerate(zip(values, widths)))
    return "\n".join([line(columns), line(["-" * w for w in widths]), *map(line, cells)])


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stages", default=",".join(STAGES),
                   help=f"comma-separated subset of {', '.join(STAGES)}")
    p.add_argument("--batch", type=int, default=10, help="sequences per batch (paper: 10)")
    p.add_argument("--steps", type=int, default=100, help="steps per sequence (paper: 100)")
    p.add_argument("--n-train", type=int, default=1000,
                   help="training sequences, for the epoch-time estimate (paper: 1,000)")
    p.add_argument("--warmup", type=int, default=2)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=None,
                   help="torch threads (default: torch's, i.e. every core)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-naive", action="store_true", help="skip the naive pretrain reference")
    p.add_argument("--no-huge-pages", action="store_true",
                   help="do not ask torch for transparent huge pages (cogmap/models/runtime.py)")
    p.add_argument("--reuse-memory", action="store_true",
                   help="keep freed memory in the heap (faster, more resident memory)")
    p.add_argument("--levers", action="store_true",
                   help="instead: each speed-up switched off alone, against all on")
    p.add_argument("--compile", action="store_true",
                   help="instead: torch.compile of the encoders and decoders against eager")
    p.add_argument("--override", action="append", default=[],
                   help="extra Hydra override for the composed configs (repeatable)")
    p.add_argument("--smoke", action="store_true",
                   help="the smallest sizes (2 sequences of 3 steps, one step timed, tiny "
                        "yardsticks): checks that the script runs; its figures mean nothing")
    args = p.parse_args(argv)
    if args.smoke:
        args.batch, args.steps, args.warmup, args.repeats = 2, 3, 0, 1
    return args


def main(argv=None) -> list[dict]:
    args = parse(argv)
    runtime = configure_runtime(threads=args.threads, huge_pages=not args.no_huge_pages,
                                reuse_memory=args.reuse_memory)
    keys = [k.strip() for k in args.stages.split(",") if k.strip()]
    unknown = [k for k in keys if k not in STAGES]
    if unknown:
        raise SystemExit(f"unknown stage(s) {unknown}; choose from {list(STAGES)}")
    yardstick = yardsticks(smoke=args.smoke)
    print(f"# torch {torch.__version__}, {runtime}, cpus {os.cpu_count()}, "
          f"machine {yardstick} (benchmarks/machine.py)", file=sys.stderr)
    t0 = time.perf_counter()
    rows = []
    for key in keys:
        if args.levers:
            new = lever_rows(key, args, args.override)
        elif args.compile:
            new = compile_rows(key, args, args.override)
        else:
            new = [measure_stage(key, args, args.override)]
        for row in new:
            row.update(yardstick)
            print(json.dumps(row), flush=True)
        rows += new
    if args.levers or args.compile:
        columns = ["stage", "variant", "step_s", "frames_per_s",
                   "slowdown_vs_all_on" if args.levers else "first_step_s"]
    else:
        columns = ["stage", "frames_per_s", "step_s", "epoch_s", "peak_rss_mb"]
        if any("naive_frames_per_s" in r for r in rows):
            columns += ["naive_frames_per_s", "speedup_vs_naive"]
    print(table(rows, columns))
    print(f"# {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return rows


if __name__ == "__main__":
    main()
