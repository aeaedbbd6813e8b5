"""Pushes into a wall in the dark: does the network's state stop at the wall?

Robots walk straight at a step's length in a random direction: the first `seen` steps with vision,
then `dark` more steps commanded the same way with no input. Of those whose straight line meets an
inner wall or an obstacle (the room stops the robot or lets it slide along, `Room.move`), a
position read-out of the last state is compared with where the robot is and with where it would
be had the wall not been there; the robots that meet no wall say what the dark steps cost on open
floor. An LSTM whose walks never pressed into a wall reads near the point through the wall."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch


@torch.no_grad()
def pushes_in_the_dark(net, room, frames: Callable, read: Callable, modality: str = "vision",
                       n: int = 600, seen: int = 4, dark: int = 12, seed: int = 11) -> dict:
    """frames: positions (N, 2) -> what the modality senses there (N, *shape), float32; read:
    states h (N, T, H) -> positions (N, T, 2). Returns the pushes that met a wall, the
    mean distance of the read-out from the robot there (`at_wall`) and from the point through the
    wall (`through_wall`), that of the robot from that point, and the read-out's distance from
    the robot where no wall was met (`open`)."""
    rng = np.random.default_rng(seed)
    start = room.sample_positions(rng, 4 * n)
    angle = rng.uniform(0, 2 * np.pi, 4 * n)
    step = room.step_length * np.stack([np.cos(angle), np.sin(angle)], 1)
    free_end = start + (seen + dark) * step
    # only walks whose free line stays inside the outer walls: no walk ever pressed into those
    inside = np.abs(free_end).max(1) < room.half_size - room.walk_margin
    start, step, free_end = start[inside][:n], step[inside][:n], free_end[inside][:n]
    meets = ~room.in_sight(start, free_end)
    motions = np.repeat(step[:, None].astype(np.float32), seen + dark, 1)
    positions = [start.astype(np.float32)]
    for t in range(seen + dark):
        positions.append(room.move(positions[-1], motions[:, t]))
    positions = np.stack(positions, 1)
    keep = torch.zeros(len(start), seen + dark, dtype=torch.bool)
    keep[:, :seen] = True
    device = next(net.parameters()).device
    obs = torch.as_tensor(np.asarray(frames(positions.reshape(-1, 2)), np.float32))
    obs = obs.reshape(*positions.shape[:2], *obs.shape[1:]).to(device)
    out = net.predict(modality, obs, torch.as_tensor(motions, device=device), keep.to(device))
    last = np.asarray(read(out["h"].cpu().numpy()))[:, -1]
    to_robot = np.linalg.norm(last - positions[:, -1], axis=1)
    to_free = np.linalg.norm(last - free_end, axis=1)
    return {"pushes": int(meets.sum()),
            "at_wall": float(to_robot[meets].mean()) if meets.any() else float("nan"),
            "through_wall": float(to_free[meets].mean()) if meets.any() else float("nan"),
            "robot_to_through_wall": float(np.linalg.norm(positions[meets, -1] - free_end[meets],
                                                          axis=1).mean()) if meets.any() else 0.0,
            "open": float(to_robot[~meets].mean())}
