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

import statistics
import time

import torch


def matmul_gflops(threads: int | None = None, size: int = 2048, repeats: int = 8) -> float:
    """Best-of-`repeats` GFLOP/s of a size x size float32 matrix product on `threads` threads
    (default: torch's current setting), restored afterwards."""
    before = torch.get_num_threads()
    if threads:
        torch.set_num_threads(threads)
    try:
        a, b = torch.randn(size, size), torch.randn(size, size)
        a @ b  # warm-up: thread pool, caches
        best = float("inf")
        for _ in range(repeats):
            t = time.perf_counter()
            a @ b
            best = min(best, time.perf_counter() - t)
    finally:
        torch.set_num_threads(before)
    return round(2 * size ** 3 / best / 1e9, 1)


def lstm_step_ms(threads: int | None = None, repeats: int = 20) -> float:
    """Median milliseconds of one forward + backward of an nn.LSTM(66, 128) over (10, 100, 66)."""
    before = torch.get_num_threads()
    if threads:
        torch.set_num_threads(threads)
    try:
        lstm = torch.nn.LSTM(66, 128, batch_first=True)
        x = torch.randn(10, 100, 66, requires_grad=True)
        times = []
        for i in range(repeats + 3):  # 3 warm-up steps
            t = time.perf_counter()
            lstm(x)[0].square().mean().backward()
            if i >= 3:
                times.append(time.perf_counter() - t)
    finally:
        torch.set_num_threads(before)
    return round(1e3 * statistics.median(times), 2)


def yardsticks(threads: int | None = None) -> dict[str, float]:
    return {"matmul_gflops": matmul_gflops(threads), "lstm_step_ms": lstm_step_ms(threads)}


if __name__ == "__main__":
    for n in sorted({1, torch.get_num_threads()}):
        print(f"{n} thread(s): {yardsticks(n)}")
