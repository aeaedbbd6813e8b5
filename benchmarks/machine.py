"""How fast this machine is right now: two yardsticks printed beside every benchmark figure.

- matmul_gflops: a large float32 matrix product (arithmetic; the speed issue gives ~145 GFLOP/s
  for this machine);
- lstm_step_ms: forward and backward of the shared LSTM's size over one batch (10 x 100 steps,
  66 inputs, 128 units): many small operations, like most of a training step.

The 2-core machine these figures come from runs at different speeds from one hour to the next.
On 2026-12-14 the same code measured 12,600-15,600 pretrain frames/s at 13:40 and 4,100 at
20:57, alone both times; the quick pipeline took 8 min 48 s in the afternoon and 20-25 min in
the evening, while the matrix product still ran at 119 GFLOP/s (72 in the slowest hour). So the
matrix product alone does not show the slowdown; the LSTM yardstick is closer to the work. A
figure measured at another yardstick is not comparable; a ratio measured in the same run is.
"""
from __future__ import annotations

import contextlib
import statistics
import time

import torch


@contextlib.contextmanager
def torch_threads(threads: int | None):
    """Run the block on `threads` threads (None: torch's current setting), restored after."""
    before = torch.get_num_threads()
    if threads:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def step_times(step, warmup: int, repeats: int) -> list[float]:
    for _ in range(warmup):
        step()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        step()
        times.append(time.perf_counter() - t)
    return times


def matmul_gflops(threads: int | None = None, size: int = 2048, repeats: int = 8) -> float:
    """Best-of-`repeats` GFLOP/s of a size x size float32 matrix product."""
    a, b = torch.randn(size, size), torch.randn(size, size)
    with torch_threads(threads):
        best = min(step_times(lambda: a @ b, 1, repeats))
    return round(2 * size ** 3 / best / 1e9, 1)


def lstm_step_ms(threads: int | None = None, repeats: int = 20) -> float:
    """Median milliseconds of one forward + backward of an nn.LSTM(66, 128) over (10, 100, 66)."""
    lstm = torch.nn.LSTM(66, 128, batch_first=True)
    x = torch.randn(10, 100, 66, requires_grad=True)
    with torch_threads(threads):
        times = step_times(lambda: lstm(x)[0].square().mean().backward(), 3, repeats)
    return round(1e3 * statistics.median(times), 2)


def yardsticks(threads: int | None = None, smoke: bool = False) -> dict[str, float]:
    """smoke: one tiny repeat of each, to check that a script runs (the figures mean nothing)."""
    if smoke:
        return {"matmul_gflops": matmul_gflops(threads, size=64, repeats=1),
                "lstm_step_ms": lstm_step_ms(threads, repeats=1)}
    return {"matmul_gflops": matmul_gflops(threads), "lstm_step_ms": lstm_step_ms(threads)}


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="tiny yardsticks: checks the script")
    smoke = parser.parse_args().smoke
    for n in sorted({1, torch.get_num_threads()}):
        print(f"{n} thread(s): {yardsticks(n, smoke)}")
