"""The table of docs/runs/walls_planner_quick/README.md from its runs' folders: each run's
measure.json (the planner's measure, test split) and its walls stage's walls_metrics.json.

    python3 docs/runs/walls_planner_quick/table.py docs/runs/walls_planner_quick/<run> ...
"""
import json
import sys
from pathlib import Path

print("| run | vision probe; map via vision | pushes: at the wall / through (untaught) | "
      "imagined route: all (SE) / behind (SE; SPL) | drawing's route: all / behind | "
      "Gen^nav alone: all / behind | straight line: all / behind | pairs behind |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for path in map(Path, sys.argv[1:]):
    m = json.loads((path / "measure.json").read_text().splitlines()[-1])
    w = json.loads((path / "walls_metrics.json").read_text())
    i, r, a, s = m["imagined_route"], m["drawing_route"], m["alone"], m["straight_line"]
    print(f"| {path.name} | {m['vision_probe']:.2f}; {m['map_via_vision']:.2f} | "
          f"{w['push_at_wall']:.2f} / {w['push_through_wall']:.2f} "
          f"({w['untaught_push_at_wall']:.2f} / {w['untaught_push_through_wall']:.2f}) | "
          f"{i['all']:.2f} ({i['all_sem']:.3f}) / {i['behind']:.2f} ({i['behind_sem']:.3f}; "
          f"{i['behind_spl']:.2f}) | {r['all']:.2f} / {r['behind']:.2f} | "
          f"{a['all']:.2f} / {a['behind']:.2f} | {s['all']:.2f} / {s['behind']:.2f} | "
          f"{m['behind_a_wall']} |")
