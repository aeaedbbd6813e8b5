"""The default's table from its six runs: the map stage's goal and sheet, navigation from the map
frame's own goal state (the run's navigate stage) and with the goal dead-reckoned
(navigate_reckoned_goal), the walk table's worst vision cell.
usage: table.py ROOT RUN...  (ROOT/RUN/map, navigate, navigate_reckoned_goal, analysis.json)"""
import json
import sys
from pathlib import Path

root, runs = Path(sys.argv[1]), sys.argv[2:]


def metrics(path):
    return json.loads(path.read_text())


def nav(m):
    return f"{m['error_mean']:.2f} ± {m['error_sem']:.3f}"


def worst_vision_cell(run):
    """The report's table of other walks and mask rates: its worst vision cell."""
    analysis = metrics(run / "analysis.json")["runs"][0]
    rows = [r for r in analysis["walks"]["vision"]["rows"] if "error" in r]
    worst = max(rows, key=lambda r: r["error"])
    return f"{worst['error']:.2f} ({worst['walk']}, mask {worst['mask']:g})"


print("| run | goal error: own state | map via vision's probe | Gen^m R² | **navigation** | "
      "navigation, goal dead-reckoned | walk to the room's centre | vision, worst walk × mask cell |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
for r in runs:
    d = root / r
    m, n = metrics(d / "map/metrics.json"), metrics(d / "navigate/metrics.json")
    reckoned = d / "navigate_reckoned_goal/metrics.json"
    print(f"| {r} | {m['goal_error']:.2f} | {m['cross_modal_error']:.2f} | {m['motion_r2']:.3f} | "
          f"**{nav(n)}** | {nav(metrics(reckoned)) if reckoned.exists() else '—'} | "
          f"{n['baseline_to_centre_error_mean']:.2f} | {worst_vision_cell(d)} |")
