"""Navigation round the walls planned by internal simulation, measured on a finished run's test
pairs with the code of this commit (the run's own navigate test may predate the planner):
Gen^nav alone, Gen^nav along the route planned by imagined legs (cogmap.planning.imagined_route),
along the route read off the drawing, and walking straight to the goal; on every pair and on the
pairs whose straight line meets a wall: final error (SE), share within 1.5 units, SPL. Also how
often the planned route's waypoints lie inside a wall or an obstacle (the floor as imagination
found it), and the vision probe and map via vision's probe of the run's report.

    PYTHONPATH=. .venv/bin/python docs/runs/walls_imagined_quick/measure.py RUN [--pairs N] [--places drawing] [--legs-from place]

Prints one JSON line.
"""
import argparse
import json
import time

import numpy as np
import torch

from cogmap.api import load_run
from cogmap.measures.around_walls import controller
from cogmap.measures.navigation import baseline_paths
from cogmap.sim.shortest_path import shortest_path_lengths
from cogmap.stages.route_trials import RouteTrials
from cogmap.sim.walls import distance_to_walls, inside_rectangles


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run")
    parser.add_argument("--pairs", type=int, default=1000)
    parser.add_argument("--places", default="grid", help="the planner's places: grid or drawing")
    parser.add_argument("--legs-from", default="arrival", help="arrival or place")
    args = parser.parse_args()
    torch.set_num_threads(1)
    run = load_run(args.run)
    room = run.room
    nav = run.saved.states("navigate")
    start, goal = nav["nav_path"][:args.pairs, 0], nav["nav_goal"][:args.pairs]
    began = time.time()
    planned = run.navigate(start, goal, along_route=False)
    trials = RouteTrials(run.module("navigate"), room, 1.0, "imagined", places=args.places,
                         legs_from=args.legs_from)
    routed = [trials.trial(a, f) for a, f in zip(start, room.external_map(goal))]
    planned["route_path"] = np.stack([t["path"] for t in routed])
    planned["waypoints"] = [t["waypoints"] for t in routed]
    seconds = time.time() - began
    drawn = run.navigate(start, goal, along_route=True, planner="drawing")
    start64, goal64 = start.astype(np.float64), goal.astype(np.float64)
    blocked = ~room.in_sight(start64, goal64)
    shortest = shortest_path_lengths(room, start64, goal64)
    paths = {"alone": planned["path"], "imagined_route": planned["route_path"],
             "drawing_route": drawn["route_path"],
             "straight_line": baseline_paths(room, start64, goal64, planned["path"].shape[1] - 1)[
                 "straight_line"]}
    out = {"run": args.run, "places": args.places, "legs_from": args.legs_from, "pairs": len(goal), "behind_a_wall": int(blocked.sum()),
           "planner_seconds": round(seconds, 1)}
    for name, path in paths.items():
        every, behind = controller(path, goal64, shortest), controller(
            path[blocked], goal64[blocked], shortest[blocked])
        out[name] = {"all": round(every["error_mean"], 3), "all_sem": round(every["error_sem"], 3),
                     "all_spl": round(every["spl"], 3), "behind": round(behind["error_mean"], 3),
                     "behind_sem": round(behind["error_sem"], 3),
                     "behind_within_1_5": round(behind["within_1_5"], 3),
                     "behind_spl": round(behind["spl"], 3)}
    bends = np.concatenate([w[:-1] for w in planned["waypoints"] if len(w) > 1] or [np.zeros((0, 2))])
    out["bends_per_route"] = round(float(np.mean([len(w) - 1 for w in planned["waypoints"]])), 2)
    # a bend on a wall's line or inside an obstacle: a place the robot cannot stand on
    on_a_wall = (distance_to_walls(bends, np.asarray(room.inner_segments)) < 0.25) | \
        inside_rectangles(bends, room.obstacles)
    out["bends_on_walls"] = round(float(on_a_wall.mean()), 3) if len(bends) else None
    analysis = json.loads((run.path / "analysis.json").read_text())["runs"][0]
    out["vision_probe"] = analysis["modalities"]["vision"]["probe"]["error"]
    out["map_via_vision"] = analysis["modalities"]["map"]["vision_probe"]["error"]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
