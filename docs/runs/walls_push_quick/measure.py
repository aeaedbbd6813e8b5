"""How a pretrained LSTM of a walled room knows its walls, and how sharp its place code stays,
through the Python API, on a run or its pretrain stage:

1. Pushes in the dark: 600 robots, each shown vision for its first 4 steps of a straight walk,
   then 12 more steps commanded the same way with no input. Of those whose straight line meets
   an inner wall (the robot slides along it, `Room.move`), vision's probe reads the last state:
   its distance to where the robot is, and to where it would be had the wall not been there.
   The same for the robots that meet no wall (their two places coincide).
2. Vision's probe error on 400 walks of each kind (every destination in sight; every destination
   drawn regardless of the walls), at the rate vision was learnt.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_push_quick/measure.py RUN [RUN ...]

Prints one JSON line a run.
"""
import dataclasses
import json
import sys

import numpy as np

import cogmap
from cogmap.sim import random_destination_walk

SEEN, DARK = 4, 12


def pushes(run, probe, n: int = 600, seed: int = 11) -> dict:
    room = run.room
    rng = np.random.default_rng(seed)
    start = room.sample_positions(rng, 4 * n)
    angle = rng.uniform(0, 2 * np.pi, 4 * n)
    step = room.step_length * np.stack([np.cos(angle), np.sin(angle)], 1)
    free_end = start + (SEEN + DARK) * step
    # (only walks whose free line stays inside the outer walls: no walk ever met those)
    keep = np.abs(free_end).max(1) < room.half_size - room.walk_margin
    start, step, free_end = start[keep][:n], step[keep][:n], free_end[keep][:n]
    meets = ~room.in_sight(start, free_end)
    pos = [start.astype(np.float32)]
    motions = np.repeat(step[:, None].astype(np.float32), SEEN + DARK, 1)
    for t in range(SEEN + DARK):
        pos.append(room.move(pos[-1], motions[:, t]))
    pos = np.stack(pos, 1)
    mask = np.zeros((len(start), SEEN + DARK), bool)
    mask[:, :SEEN] = True
    h = run.walk_states("vision", positions=pos, motions=motions, mask=mask)["h"]
    read = probe.read(h)[:, -1]
    to_robot = np.linalg.norm(read - pos[:, -1], axis=1)
    to_free = np.linalg.norm(read - free_end, axis=1)
    return {"pushes_meeting_a_wall": int(meets.sum()),
            "read_to_robot_at_wall": float(to_robot[meets].mean()),
            "read_to_through_the_wall": float(to_free[meets].mean()),
            "robot_to_through_the_wall": float(np.linalg.norm(pos[meets, -1] - free_end[meets], axis=1).mean()),
            "read_to_robot_open": float(to_robot[~meets].mean())}


def probe_errors(run, probe) -> dict:
    """Vision's probe error on 400 walks every destination in sight, and every one drawn
    regardless of the walls (pushes until the wall holds the robot), at vision's own rate."""
    errors = {}
    for name, share in (("in_sight", 0.0), ("into_walls", 1.0)):
        room = dataclasses.replace(run.room, walk_into_walls=share, wall_push_steps=0)
        pos, motions = random_destination_walk(room, np.random.default_rng(123), 400, 100)
        walk = run.walk_states("vision", positions=pos, motions=motions, seed=5)
        miss = np.linalg.norm(probe.read(walk["h"]) - walk["positions"], axis=-1)
        errors[f"probe_walks_{name}"] = float(miss.mean())
    return errors


for path in sys.argv[1:]:
    run = cogmap.load_run(path)
    probe = run.position_probe()
    print(json.dumps({"run": path, **pushes(run, probe), **probe_errors(run, probe)}), flush=True)
