"""A sweep over one key of a method, or over a stage's masking rate, drawn as a curve: map
reading and navigation against the key's value, one line per method (e.g. navigation error
against the number of correspondence pairs, for the paper's Gen^m and cogmap's).

    cogmap-pipeline -m method=paper,cogmap method.corr_grid=2,3,4,6,8,10 seed=0,1,2
    cogmap-pipeline -m method=paper mask.map=0.8,0.9,0.95,0.99

A curve is drawn for every such key whose value varies among the sweep's full-model runs of one
method while the others stay; the report adds its figure and table."""
from __future__ import annotations

from collections import defaultdict

import numpy as np
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from cogmap.analysis.claims import get
from cogmap.analysis.labels import option_label, with_rooms
from cogmap.analysis.rundir import Run

FIGURES = {  # what each curve shows: label, keys into an analyse_run() dict
    "navigation error": ("navigation", "error_mean"),
    "map via the vision probe": ("modalities", "map", "vision_probe", "error"),
    "goal error": ("metrics", "map", "goal_error"),
}
# How a key's value reads on the x-axis: corr_grid n puts L_corr on n x n places; null on the
# paper's 4 pairs (a sweep should not hold both null and 2: they would share x = 4).
AXES = {"corr_grid": ("correspondence pairs", lambda v: 4 if v is None else int(v) ** 2)}


def method_values(run: Run) -> dict:
    """The run's method keys ("name", "corr_grid", ...) and masking rates ("mask.map", ...)."""
    values = {}
    for group, prefix in (("method", ""), ("mask", "mask.")):
        node = OmegaConf.select(run.config, group)
        if node is not None:
            values.update({f"{prefix}{k}": v for k, v in
                           OmegaConf.to_container(node, resolve=True).items()})
    return values


def curves(runs: list[Run], analyses: list[dict]) -> dict[str, dict[str, dict]]:
    """{key: {method name: {"x": [...], figure: {"mean": [...], "std": [...], "n": [...]}}}}
    for each method key that varies within one method's full-model runs (a curve needs two
    values at least)."""
    by_method: dict[str, list[tuple[dict, dict]]] = defaultdict(list)
    names = with_rooms([method_values(run).get("name") for run in runs],
                       [r.room_name for r in runs])
    for run, name, analysis in zip(runs, names, analyses):
        probe = option_label(OmegaConf.select(run.config, "diagnostic"), "diagnostic", "none")
        if run.ablation == "none" and probe == "none" and method_values(run).get("name"):
            by_method[name].append((method_values(run), analysis))
    found: dict[str, dict[str, dict]] = defaultdict(dict)
    for name, members in by_method.items():
        keys = {k for values, _ in members for k in values if k != "name"}
        for key in sorted(keys):
            if len({str(values.get(key)) for values, _ in members}) < 2:
                continue
            others = {k for k in keys if k != key}
            if len({str({k: v.get(k) for k in others}) for v, _ in members}) > 1:
                continue  # another key varies too: not a curve of this one
            _, to_x = AXES.get(key, (key, float))
            points: dict[float, list[dict]] = defaultdict(list)
            for values, analysis in members:
                points[to_x(values.get(key))].append(analysis)
            xs = sorted(points)
            curve = {"x": xs}
            for label, path in FIGURES.items():
                cells = [[v for a in points[x] if (v := get(a, *path)) is not None] for x in xs]
                curve[label] = {"mean": [float(np.mean(c)) if c else None for c in cells],
                                "std": [float(np.std(c)) if c else None for c in cells],
                                "n": [len(c) for c in cells]}
            found[key][name] = curve
    return dict(found)


def figure_curve(key: str, by_method: dict[str, dict]) -> Figure:
    xlabel = AXES.get(key, (key, None))[0]
    fig = Figure(figsize=(3.6 * len(FIGURES), 3.2), constrained_layout=True)
    axes = fig.subplots(1, len(FIGURES))
    for ax, label in zip(axes, FIGURES):
        for name, curve in by_method.items():
            ys = curve[label]
            keep = [i for i, m in enumerate(ys["mean"]) if m is not None]
            ax.errorbar([curve["x"][i] for i in keep], [ys["mean"][i] for i in keep],
                        yerr=[ys["std"][i] for i in keep], marker="o", capsize=3,
                        label=f"method {name}")
        ticks = sorted({x for curve in by_method.values() for x in curve["x"]})
        ax.set_xscale("log" if key in AXES else "linear")
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{label} (units)")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7)
    fig.suptitle(f"against {xlabel} (mean ± std over seeds)")
    return fig


def curve_table(key: str, by_method: dict[str, dict]) -> tuple[list[str], list[list[str]]]:
    header = ["method", AXES.get(key, (key, None))[0], *FIGURES, "seeds"]
    rows = []
    for name, curve in by_method.items():
        for i, x in enumerate(curve["x"]):
            cells = [("—" if c["mean"][i] is None else f"{c['mean'][i]:.2f} ± {c['std'][i]:.2f}")
                     for c in (curve[label] for label in FIGURES)]
            rows.append([name, f"{x:g}", *cells, str(max(curve[lb]["n"][i] for lb in FIGURES))])
    return header, rows
