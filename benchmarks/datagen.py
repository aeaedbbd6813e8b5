"""Time generating the paper-scale data set of each modality from the simulator.

    .venv/bin/python benchmarks/datagen.py [--sequences 1100] [--steps 100] [--room doorway]

1,100 walks of 100 steps (1,000 for training and 100 for analysis, Sections 3.3, 4.3)
= 1,100 x 101 frames per modality: the walk, then the sensor rendered along it in
blocks of walks, stored as the data cache stores it (images as uint8, hearing and
touch as float32). "seconds" is walk + rendering (target: <= 10 s per modality);
storing is timed apart. Prints one JSON line per modality, then a table. --room times a room of
conf/room/ (default: the paper's), e.g. one with inner walls, whose every ray and step is also
cast against them.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from cogmap.commands.world import load_room
from cogmap.sim import Room, random_destination_walk, senses

# The paper's modalities and their senses (conf/modalities/<m>.yaml name the same functions).
SENSES = {"vision": senses.vision, "hearing": senses.hearing, "touch": senses.touch,
          "map": senses.external_map}

# Walks rendered at once: bounds the float32 frames held before they are stored.
BLOCK = 50


def generate(room: Room, modality: str, n_sequences: int, n_steps: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    start = "bump" if modality == "touch" else "uniform"  # Section 3.3: touch walks start on a bump
    t0 = time.perf_counter()
    positions, _ = random_destination_walk(room, rng, n_sequences, n_steps, start=start)
    t1 = time.perf_counter()
    shape = SENSES[modality](room, room.inside(positions[0, :1])).shape[1:]
    image = len(shape) == 3
    store = np.empty((n_sequences, n_steps + 1, *shape), dtype=np.uint8 if image else np.float32)
    render = 0.0
    for lo in range(0, n_sequences, BLOCK):
        t_block = time.perf_counter()
        frames = SENSES[modality](room, room.inside(positions[lo : lo + BLOCK].reshape(-1, 2)))
        render += time.perf_counter() - t_block
        frames = frames.reshape(-1, n_steps + 1, *shape)
        if image:
            # round(255 * x) in place, then cast on assignment: no block-sized temporaries.
            np.multiply(frames, 255.0, out=frames)
            frames += 0.5
        store[lo : lo + BLOCK] = frames
    t2 = time.perf_counter()
    frames_total = n_sequences * (n_steps + 1)
    return {
        "modality": modality,
        "frames": int(frames_total),
        "seconds": round(t1 - t0 + render, 3),  # walk + sensor rendering
        "walk_seconds": round(t1 - t0, 3),
        "render_seconds": round(render, 3),
        "store_seconds": round(t2 - t1 - render, 3),  # quantising to uint8 / copying into the cache array
        "us_per_frame": round((t1 - t0 + render) / frames_total * 1e6, 2),
        "stored_mb": round(store.nbytes / 2**20, 1),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=1100)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--room", default="paper", help="the room: conf/room/<ROOM>.yaml")
    parser.add_argument("--smoke", action="store_true",
                        help="2 walks of 3 steps: checks that the script runs")
    args = parser.parse_args(argv)
    if args.smoke:
        args.sequences, args.steps = 2, 3

    room = load_room(args.room)
    results = []
    for modality in SENSES:
        result = generate(room, modality, args.sequences, args.steps, args.seed)
        print(json.dumps(result), flush=True)
        results.append(result)

    print(f"\n{'modality':<10}{'frames':>9}{'walk+render s':>15}{'walk s':>9}{'render s':>10}"
          f"{'store s':>9}{'us/frame':>10}{'MB':>8}")
    for r in results:
        print(f"{r['modality']:<10}{r['frames']:>9}{r['seconds']:>15.2f}{r['walk_seconds']:>9.2f}"
              f"{r['render_seconds']:>10.2f}{r['store_seconds']:>9.2f}{r['us_per_frame']:>10.1f}{r['stored_mb']:>8.0f}")


if __name__ == "__main__":
    main()
