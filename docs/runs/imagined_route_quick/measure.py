"""The route planned by imagined legs (cogmap.imagined_route) on finished doorway runs, through
the Python API:

1. What the imagination knows of the wall: of the legs between the planner's places (at most
   `reach` long), the share imagined complete among those whose straight line is clear of the
   wall, and among those it meets.
2. Pairs navigated along the imagined route, against Gen^nav alone and along the route read off
   the map's drawing: error, share within 1.5 units and SPL on the pairs behind the wall, and
   the error over all pairs. The drawing's route twice: as the navigate stage tests it (on the
   pairs whose straight line meets a wall in the room, elsewhere the stage's one-leg trial) and
   on every pair as the imagined route is (the drawing telling from where the robot locates
   itself whether the way is straight). `--pairs test`: the navigate stage's test pairs (the test split's
   1,000; the other two controllers' paths are the stage's own). `--pairs tuning`: 300 pairs
   drawn afresh (seed 7), on which the planner's options were chosen.

    PYTHONPATH=. .venv/bin/python docs/runs/imagined_route_quick/measure.py [--pairs tuning]
        [--tolerance 1.5 --leg-steps 8 --spacing 2.0 --reach 4.5 --straighten 0.5]
        [--places drawing|square] RUN [RUN ...]

`--places square`: the planner's places every point of the grid, the drawing not read for
which of them are floor.
"""
import argparse
import json

import numpy as np
import torch

import cogmap
from cogmap.planning.imagined_route import PLACES
from cogmap.measures.around_walls import controller
from cogmap.planning.route import walk_straight_along
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.stages.route_trials import RouteTrials

TUNING_PAIRS, TUNING_SEED = 300, 7


def leg_verdicts(routes, room) -> dict:
    nodes = routes.nodes
    distance = np.linalg.norm(nodes[:, None] - nodes[None], axis=-1)
    a, b = np.nonzero((distance > 0) & (distance <= routes.reach))
    clear = room.in_sight(nodes[a], nodes[b])
    opened = routes.open[a, b]
    return {"places": len(nodes), "legs": len(a),
            "open_where_clear": float(opened[clear].mean()),
            "open_where_the_wall_is": float(opened[~clear].mean())}


@torch.no_grad()
def pairs(run, which: str) -> dict:
    """Starts and goals, and the paths of Gen^nav alone and along the drawing's route."""
    if which == "test":
        nav = np.load(run.path / "navigate" / "states.npz")
        return {"start": nav["nav_path"][:, 0].astype(np.float64),
                "goal": nav["nav_goal"].astype(np.float64),
                "gen_nav_alone": nav["nav_path"], "drawing_route": nav["nav_route_path"]}
    rng = np.random.default_rng(TUNING_SEED)
    start, goal = (run.room.sample_positions(rng, TUNING_PAIRS).astype(np.float64)
                   for _ in range(2))
    drawn = run.navigate(start, goal, along_route=True)
    return {"start": start, "goal": goal, "gen_nav_alone": drawn["path"],
            "drawing_route": drawn["route_path"]}


def stage_steps(run) -> int:
    return run.module("navigate").steps


def trials(run, trials_along, which: str) -> dict:
    got = pairs(run, which)
    start, goal = got["start"], got["goal"]
    frames = run.room.external_map(goal)
    routed = [trials_along.trial(a, f) for a, f in zip(start, frames)]
    stage = run.module("navigate")
    drawing = RouteTrials(stage, run.room, stage.room_test.route_clearance, "drawing")
    blocked = ~run.room.in_sight(start, goal)
    shortest = shortest_path_lengths(run.room, start[blocked], goal[blocked])
    bends = np.array([len(t["waypoints"]) - 1 for t in routed])
    paths = {"gen_nav_alone": got["gen_nav_alone"], "drawing_route": got["drawing_route"],
             "drawing_route_every_pair": np.stack([drawing.trial(a, f)["path"]
                                                   for a, f in zip(start, frames)]),
             "imagined_route": np.stack([t["path"] for t in routed])}
    # a perfect reader of the imagined route (straight to each waypoint): the plan's own worth
    paths["imagined_route_walked_straight"] = np.stack([
        walk_straight_along(run.room, a, t["waypoints"], stage_steps(run))
        for a, t in zip(start, routed)])
    out = {"pairs": len(goal), "behind_the_wall": int(blocked.sum()),
           "imagined_bends_behind_the_wall": float(bends[blocked].mean()),
           "imagined_no_route_behind_the_wall": float((bends[blocked] == 0).mean()),
           "imagined_routed_in_sight": float((bends[~blocked] > 0).mean())}
    for name, path in paths.items():
        error = np.linalg.norm(path[:, -1] - goal, axis=1)
        out[name] = {"behind_the_wall": controller(path[blocked], goal[blocked], shortest),
                     "in_sight_error_mean": float(error[~blocked].mean()),
                     "all_pairs_error_mean": float(error.mean()),
                     "all_pairs_error_sem": float(error.std(ddof=1) / np.sqrt(len(error)))}
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--pairs", choices=("test", "tuning"), default="test")
    parser.add_argument("--tolerance", type=float, default=1.5)
    parser.add_argument("--leg-steps", type=int, default=8)
    parser.add_argument("--spacing", type=float, default=2.0)
    parser.add_argument("--reach", type=float, default=4.5)
    parser.add_argument("--straighten", type=float, default=0.5)
    parser.add_argument("--places", choices=PLACES, default="drawing")
    parser.add_argument("--both-ways", action="store_true")
    args = parser.parse_args()
    options = {"tolerance": args.tolerance, "leg_steps": args.leg_steps,
               "spacing": args.spacing, "reach": args.reach, "straighten": args.straighten,
               "places": args.places, "both_ways": args.both_ways}
    for path in args.runs:
        run = cogmap.load_run(path)
        stage = run.module("navigate")
        along = RouteTrials(stage, run.room, stage.room_test.route_clearance, "imagined", **options)
        print(path, json.dumps({"options": options, "pairs": args.pairs,
                                "legs": leg_verdicts(along.imagined, run.room),
                                "trials": trials(run, along, args.pairs)}, indent=1), flush=True)
