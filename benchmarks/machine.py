"""How fast this machine is right now: float32 matrix-product throughput, as a yardstick printed
beside every benchmark figure.

The 2-core machine these figures come from runs at different speeds from one hour to the next:
on 2026-12-14 the same quick pipeline took 8 min 48 s in the afternoon and 24 min 36 s in the
evening, alone both times, and in the evening this product ran at 72 GFLOP/s on 2 threads (the
figure given for this machine in the speed issue is ~145). A figure measured at another
yardstick is not comparable; a ratio measured in the same run is.
"""
from __future__ import annotations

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


if __name__ == "__main__":
    for n in sorted({1, torch.get_num_threads()}):
        print(f"{n} thread(s): {matmul_gflops(n)} GFLOP/s")
