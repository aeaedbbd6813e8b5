"""Can the network tell floor from wall? On a finished run of a walled room, through the API:
every point of a grid over the room's square (the drawing not read), the state its map frame
evokes (the navigate stage's goal state), and its distance to the nearest of vision's states
along walks (the sheet the robot's own experience spans; no position is read). The floor test:
a place is floor where that distance is at most the `quantile` of the same distance for the map
frames of places the robot walked (the training walks' squares: floor by construction). Scored
here (only here) against the room: floor, inside an obstacle, and within NEAR units of a wall.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_push_quick/floor.py RUN [RUN ...]
"""
import json
import sys

import numpy as np
import torch

import cogmap
from cogmap.sim import random_destination_walk
from cogmap.sim.walls import distance_to_walls, inside_rectangles

SPACING = 1.0
NEAR = 0.75   # units from a wall: the points on a wall's line and their nearest neighbours off it


@torch.no_grad()
def distances(run, stage, sheet: torch.Tensor, positions: np.ndarray) -> np.ndarray:
    frames = torch.as_tensor(run.room.external_map(positions))
    goal = torch.cat([stage.goal_state(f) for f in frames.split(256)])
    return torch.cdist(goal, sheet).min(1).values.numpy()


for path in sys.argv[1:]:
    run = cogmap.load_run(path)
    stage, room = run.module("navigate"), run.room
    rng = np.random.default_rng(21)
    pos, motions = random_destination_walk(room, rng, 200, 100)
    walk = run.walk_states("vision", positions=pos, motions=motions, seed=5)
    sheet = torch.as_tensor(walk["h"].reshape(-1, walk["h"].shape[-1]))
    walked = random_destination_walk(room, np.random.default_rng(22), 20, 50)[0].reshape(-1, 2)
    reference = distances(run, stage, sheet, walked)
    h = room.half_size - room.walk_margin
    grid = np.arange(-h, h + 1e-9, SPACING)
    places = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2)
    d = distances(run, stage, sheet, places)
    inside = inside_rectangles(places, room.obstacles) if room.obstacles else np.zeros(len(places), bool)
    near_wall = distance_to_walls(places, np.asarray(room.inner_segments)) < NEAR
    floor = ~inside & ~near_wall
    out = {"run": path, "walked_distance_median": float(np.median(reference))}
    for q in (0.9, 0.95, 0.99):
        said = d <= np.quantile(reference, q)
        out[f"q{q}"] = {"floor_said_floor": float(said[floor].mean()),
                        "inside_obstacle_said_floor": float(said[inside].mean()) if inside.any() else None,
                        "near_a_wall_said_floor": float(said[near_wall & ~inside].mean())}
    print(json.dumps(out), flush=True)
