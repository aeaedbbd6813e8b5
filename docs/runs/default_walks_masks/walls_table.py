"""The default in the walled rooms, one row a run: the place code, the map's sheet, the goal,
navigation over all test pairs and on those whose straight line meets a wall (Gen^nav alone, along
the route read off the map's drawing, along the route planned by imagined legs, straight to the
goal). usage: walls_table.py ROOT RUN...  (ROOT/RUN/summary.json, analysis.json)"""
import json
import sys
from pathlib import Path

root, runs = Path(sys.argv[1]), sys.argv[2:]
print("| run | vision probe | map via vision's probe | goal error: own state | navigation, all pairs | "
      "behind a wall: Gen^nav | along the drawing's route | along the imagined route | "
      "straight to the goal | all pairs: drawing's route / imagined route |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
for r in runs:
    s = json.loads((root / r / "summary.json").read_text())
    walls = json.loads((root / r / "analysis.json").read_text())["runs"][0]["navigation"]["around_walls"]
    c = walls["controllers"]
    n = s["navigate"]
    print(f"| {r} | {s['pretrain']['probe_error']:.2f} | {s['map']['cross_modal_error']:.2f} | "
          f"{s['map']['goal_error']:.2f} | {n['error_mean']:.2f} ± {n['error_sem']:.3f} | "
          f"{c['navigation']['error_mean']:.2f} | {c['route']['error_mean']:.2f} | "
          f"{c['imagined_route']['error_mean']:.2f} | {c['straight_line']['error_mean']:.2f} | "
          f"{n['route_error_mean']:.2f} / {n['imagined_route_error_mean']:.2f} |")
