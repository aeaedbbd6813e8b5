"""The table of docs/runs/walls_outcome_quick/README.md from its runs' files: each run's
measure.json (the planner's measure, test split) and its walls stage's metrics.json.

    python3 docs/runs/walls_outcome_quick/table.py docs/runs/walls_outcome_quick/<run> ...
"""
import json
import sys
from pathlib import Path

print("| run | vision probe; map via vision | pushes: at the wall / through (untaught) | "
      "imagined route: all (SE) / behind (SPL) | drawing's route: all / behind | "
      "Gen^nav alone: all / behind | straight line: all / behind |")
print("| --- | --- | --- | --- | --- | --- | --- |")
for path in map(Path, sys.argv[1:]):
    m = json.loads((path / "measure.json").read_text())
    w = json.loads((path / "walls_metrics.json").read_text())
    r = lambda k: m[k]
    print(f"| {path.name} | {m['vision_probe']:.2f}; {m['map_via_vision']:.2f} | "
          f"{w['push_at_wall']:.2f} / {w['push_through_wall']:.2f} "
          f"({w['untaught_push_at_wall']:.2f} / {w['untaught_push_through_wall']:.2f}) | "
          f"{r('imagined_route')['all']:.2f} ({r('imagined_route')['all_sem']:.3f}) / "
          f"{r('imagined_route')['behind']:.2f} ({r('imagined_route')['behind_spl']:.2f}) | "
          f"{r('drawing_route')['all']:.2f} / {r('drawing_route')['behind']:.2f} | "
          f"{r('alone')['all']:.2f} / {r('alone')['behind']:.2f} | "
          f"{r('straight_line')['all']:.2f} / {r('straight_line')['behind']:.2f} |")
