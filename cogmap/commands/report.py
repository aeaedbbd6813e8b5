"""cogmap-report DIR: the reproduction report of a cogmap-pipeline run, or of a multirun sweep.

    cogmap-report outputs/2026-01-01/12-00-00        # one run
    cogmap-report multirun/2026-01-01/12-00-00       # a sweep: seeds aggregated, ablations side by side

Writes DIR/report.md (figures in DIR/figures/), DIR/analysis.json (every number) and
DIR/tb_report/ (TensorBoard: figures, scalars, the states as an embedding). Stages a run has not
finished are reported as "not run"."""
from __future__ import annotations

import argparse
import csv
import io
import json
import logging
import re
import shutil
import sys
import tempfile
from collections import defaultdict
from contextlib import nullcontext
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # before anything imports pyplot (TensorBoard's add_figure does)

from cogmap.analysis import markdown as md  # noqa: E402
from cogmap.analysis.claims import SMOKE, claims, get, targets  # noqa: E402
from cogmap.analysis.curves import curve_table, curves, figure_curve  # noqa: E402
from cogmap.analysis.labels import ROOM_SEPARATOR, with_rooms  # noqa: E402
from cogmap.analysis.measures import analyse_run, nav_endpoints  # noqa: E402
from cogmap.analysis.run_figures import all_figures, lead  # noqa: E402
from cogmap.analysis.rundir import Run, open_dir  # noqa: E402
from cogmap.analysis.tensorboard import log_report  # noqa: E402
from cogmap.analysis.walks import walk_tables  # noqa: E402
from cogmap.config import CONF_DIR  # noqa: E402
from cogmap.errors import CogmapError  # noqa: E402
from cogmap.runs.io import save_figure, write_json, write_text  # noqa: E402
from cogmap.runs.lock import serialised  # noqa: E402
from cogmap.runs.machine import machine_label  # noqa: E402
from cogmap.runs.owned_files import OwnedFiles  # noqa: E402
from cogmap.runs.trusted import trust_config_dirs  # noqa: E402

log = logging.getLogger("cogmap")
FIGURE_DIR = "figures"
TB_DIR = "tb_report"
OWNED = ("report.md", "analysis.json", "summary.csv", FIGURE_DIR, TB_DIR)   # what a report may write
SCRATCH = ".cogmap-tb-"   # the TensorBoard files are written here first, then moved in


def group_labels(runs: list[Run]) -> list[str]:
    """Each run's group in the report, whose runs are its seeds and ablations: its method, with
    its room where the runs walked in more than one (cogmap.analysis.labels.with_rooms)."""
    return with_rooms([r.method for r in runs], [r.room_name for r in runs])


def methods_of(labels: list[str]) -> list[str]:
    """The groups the runs hold (each run's label), cogmap's first, then the paper's, then the
    rest in run order."""
    found = list(dict.fromkeys(labels))
    return sorted(found, key=lambda m: (method_of(m) != "cogmap", method_of(m) != "paper",
                                        found.index(m)))


def method_of(label: str) -> str:
    return label.split(ROOM_SEPARATOR)[0]


def shown_runs(runs: list[Run], labels: list[str], method: str) -> dict[str, Run]:
    """One run of the group `method` per ablation, its lowest seed: the one whose figures the
    report shows."""
    shown: dict[str, Run] = {}
    for run, label in sorted(zip(runs, labels), key=lambda r: r[0].seed):
        if label == method:
            shown.setdefault(run.ablation, run)
    return shown


def seed_groups(runs: list[Run], labels: list[str], analyses: list[dict],
                method: str) -> dict[int, dict[str, dict]]:
    """The analyses of the group `method`'s runs, by seed, then by ablation: what claims.py
    checks."""
    groups: dict[int, dict[str, dict]] = defaultdict(dict)
    for run, label, a in zip(runs, labels, analyses):
        if label == method:
            groups[run.seed].setdefault(run.ablation, a)
    return dict(sorted(groups.items()))


def run_lines(runs: list[Run], analyses: list[dict]) -> str:
    # every run's stages, in the order of the run that has most (a joint run has no extends)
    by_length = sorted((r.stages for r in runs), key=len, reverse=True)
    stages = list(dict.fromkeys(s for run_stages in by_length for s in run_stages))
    rows = [[r.name, r.method, r.schedule, r.ablation, r.seed, r.room_name,
             md.fmt_places(a.get("corr_places")), machine_label(r.path),
             *("✓" if a["stages"].get(s) == "done" else "not run" for s in stages)]
            for r, a in zip(runs, analyses)]
    return md.table(["run", "method", "schedule", "ablation", "seed", "room",
                     "correspondence places", "computed with", *stages], rows)


def method_note(label: str) -> str:
    method = method_of(label)
    if method == "paper":
        return "the paper's method exactly (`conf/method/paper.yaml`)"
    if (CONF_DIR / "method" / f"{method}.yaml").is_file():   # cogmap, dense_pairs, ...
        return (f"cogmap's method `{method}`: the paper's with the departures listed in "
                f"`conf/method/{method}.yaml`, **not the paper's method**")
    return ("**not the paper's method**: a method with keys changed by hand or a research probe "
            "on it (`conf/method/`, `conf/diagnostic/`)")


def render(out: Path, kind: str, runs: list[Run], labels: list[str], analyses: list[dict],
           checks: dict[str, tuple[list[dict], list[dict]]],
           captions: dict[str, tuple[str | None, str]], main: Run,
           swept: dict[str, dict] | None = None) -> str:
    seeds = sorted({r.seed for r in runs})
    main_analysis = analyses[runs.index(main)]
    smoke = {r.schedule for r in runs} == {SMOKE}
    parts = [
        f"# cogmap reproduction report — {out.name}",
        *(["**The smoke schedule: a few steps for the tests. Its figures mean nothing and no "
           "claim is judged; `make run` (the quick schedule) or experiment=paper give figures "
           "to read.**"] if smoke else []),
        f"Noguchi et al. (2022), *Multi-modal shared module that enables the bottom-up formation of "
        f"map representation and top-down map reading*, against this {kind} "
        f"({len(runs)} run{'s' * (len(runs) > 1)}, seeds {', '.join(map(str, seeds))}).",
        "Numbers: `analysis.json` beside this file. TensorBoard (each stage's training curves, "
        "hyper-parameters and final figures; the report's figures and the internal states in "
        f"the Projector, under `{TB_DIR}/`): `tensorboard --logdir {out}`.",
        "## Results beside the baselines",
        "Probe errors in room units, read on the held-out walks; navigation: the robot's final "
        "distance to the goal in the room, on the held-out pairs, beside controllers that need "
        "no map on the same pairs (walking to the centre ends about 7 units off in the paper's room; "
        "walking straight to the goal is what a perfect map reader reaches). Mean ± std over "
        "seeds where there are several; full model (ablation none) only.",
        md.results_table([(m, [a for r, label, a in zip(runs, labels, analyses)
                               if label == m and r.ablation == "none"],
                           sorted({r.schedule for r, label in zip(runs, labels) if label == m}))
                          for m in checks]),
        *(f"- `{m}`: {method_note(m)}" for m in checks),
        "## Runs", run_lines(runs, analyses),
    ]
    for method, (claim_rows, target_rows) in checks.items():
        parts += [
            f"## The paper's claims, checked on method {method}",
            f"Method: {method_note(method)}. Each verdict follows from the criterion stated in its "
            "row" + (" and holds when it holds on at least 2/3 of the seeds where it could be "
                     "evaluated." if len(seeds) > 1 else ".")
            + " *not run*: the run (or ablation) the check needs is missing.",
            md.checks_table(claim_rows),
            f"### Stage targets, method {method}",
            "cogmap's targets: each must hold on every seed.",
            md.checklist(target_rows),
        ]
    if kind == "sweep":
        by_variant: dict[str, list[dict]] = defaultdict(list)
        for run, label, a in zip(runs, labels, analyses):
            by_variant[label if run.ablation == "none"
                       else f"{label}, {run.ablation}"].append(a)
        parts += ["## Seeds aggregated (mean ± std over seeds)", md.aggregate_table(by_variant)]
    for key, by_method in (swept or {}).items():
        parts += [f"## Curve: against {key}", md.table(*curve_table(key, by_method)),
                  f"Figure: `curve_{key}` below."]
    parts += [
        f"## Numbers of {main.name} (method {main.method}, ablation {main.ablation}, seed {main.seed})",
        "Position probes are linear, fitted on the first half of the held-out sequences and scored "
        "on the other half. *own ICA*: FastICA (2 components) fitted on the modality's own states, "
        "components chosen and signed for the best match with x and y. *vision ICA space*: the "
        "modality's states projected into the ICA fitted on the vision states of the same network, "
        "with vision's orientation (r near +1: lies where vision's states of the same place do; "
        "near −1: mirrored). Participation ratio: (Σλ)²/Σλ² of the states' covariance eigenvalues "
        "(2 for a flat sheet, 128 at most). The untrained-network control is computed for vision "
        "only (a fresh network of the run's model config on the same held-out vision sequences).",
        md.modality_table(main_analysis),
        "### Probe error against steps since the last unmasked input",
        md.steps_table(main_analysis),
        "### Under other walks and mask rates",
        "The vision probe above reads each modality's states along test walks of every shipped "
        "walk model (`conf/walk/`; the paper's is random_destination), its input hidden at each "
        "rate: mean error in room units, and how the error grows along a walk at the rate the "
        "modality was trained with.",
        md.walks_tables(main_analysis),
        "### How the map was learnt", md.map_learning_lines(get(main_analysis, "metrics", "map")),
        "### Navigation", md.navigation_lines(main_analysis["navigation"]),
        "#### Against the goal's distance to the nearest correspondence place",
        md.corr_distance_lines(main_analysis["navigation"], main_analysis.get("corr_places")),
        f"## Figures (method {main.method})",
    ]
    for name, (png, caption) in captions.items():
        parts.append(f"![{name}]({png})\n\n{caption}" if png else f"- {caption}")
    return "\n\n".join(parts) + "\n"


def write_report(path: str | Path) -> Path:
    """Write DIR/report.md, DIR/analysis.json, DIR/figures/*.png and DIR/tb_report/ for a run or
    a sweep directory; returns the report.md path. Missing stages are reported as "not run";
    a directory that is neither a run nor a sweep raises CogmapError. Two reports on one
    directory are written one after the other."""
    out = Path(path)
    with serialised(out) if out.is_dir() else nullcontext():  # (open_dir refuses a non-folder)
        kind, runs = open_dir(out)
        return _write_report(out, kind, runs)


def final_figures_csv(runs: list[Run], labels: list[str]) -> str:
    """A sweep's final figures, one row a run: its group, seed, ablation, room and every
    stage's scalar metrics (`<stage>/<metric>`), for a spreadsheet or pandas."""
    rows = [{"run": r.name, "group": label, "seed": r.seed, "ablation": r.ablation,
             "room": r.room_name, **{f"{stage}/{k}": v for stage in r.stages
                                     for k, v in (r.metrics(stage) or {}).items()
                                     if isinstance(v, (int, float)) and not isinstance(v, bool)}}
            for r, label in zip(runs, labels)]
    columns = list(dict.fromkeys(k for row in rows for k in row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def _write_report(out: Path, kind: str, runs: list[Run]) -> Path:
    # A report's scratch folder that is there now was left by a report that was stopped.
    for stale in out.glob(f"{SCRATCH}*"):
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale, ignore_errors=True)
    endpoints = [nav_endpoints(r) for r in runs]
    analyses = [analyse_run(r, e) for r, e in zip(runs, endpoints)]
    labels = group_labels(runs)
    methods = methods_of(labels)
    checks = {}
    for method in methods:
        groups = seed_groups(runs, labels, analyses, method)
        checks[method] = ([{**row, "method": method} for row in claims(groups)],
                          [{**row, "method": method} for row in targets(groups)])

    # The figures are the lead method's (cogmap's, where it ran).
    shown = shown_runs(runs, labels, methods[0])
    shown_analyses = {ab: analyses[runs.index(r)] for ab, r in shown.items()}
    shown_endpoints = {ab: endpoints[runs.index(r)] for ab, r in shown.items()}
    figures = all_figures(shown, shown_analyses, shown_endpoints)
    main = shown[lead(shown)]
    analyses[runs.index(main)]["walks"] = walk_tables(main)
    for method in methods[1:]:  # every other group's figures too, each of its own runs
        other = shown_runs(runs, labels, method)
        drawn = all_figures(other, {ab: analyses[runs.index(r)] for ab, r in other.items()},
                            {ab: endpoints[runs.index(r)] for ab, r in other.items()})
        tag = re.sub(r"[^\w.=-]+", "_", method)
        for name, (fig, caption) in drawn.items():
            figures[f"{name}_{tag}"] = (fig, f"({method}) {caption}")
    swept = curves(runs, analyses) if kind == "sweep" else {}
    for key, by_method in swept.items():
        figures[f"curve_{key}"] = (figure_curve(key, by_method),
                                   f"Map reading and navigation against {key} (mean ± std over "
                                   f"seeds; table in the report's section on curves).")
    # The report's files share the directory with whatever the user keeps there: each is listed
    # as cogmap's, and a rewrite replaces or removes only listed files (no figure or event file
    # of an earlier report, of a run that had fewer stages then, is left behind).
    owned = OwnedFiles(out, OWNED)
    captions = {n: (f"{FIGURE_DIR}/{n}.png" if fig is not None else None, caption)
                for n, (fig, caption) in figures.items()}
    tables = ["summary.csv"] if kind == "sweep" else []
    paths = {p: owned.claim(p) for p in ["analysis.json", "report.md", *tables,
                                         *(png for png, _ in captions.values() if png)]}
    # Every path claimed and listed first: an interrupted report leaves only listed files.
    owned.record()
    for name, (fig, _) in figures.items():
        if fig is not None:
            save_figure(paths[captions[name][0]], fig, dpi=110)

    write_json(paths["analysis.json"], {
        "kind": kind, "methods": methods,
        "claims": [row for rows, _ in checks.values() for row in rows],
        "targets": [row for _, rows in checks.values() for row in rows],
        "figures": {n: {"png": p, "caption": c} for n, (p, c) in captions.items()},
        "curves": swept, "runs": analyses})
    if tables:
        write_text(paths["summary.csv"], final_figures_csv(runs, labels))
    report = paths["report.md"]
    text = render(out, kind, runs, labels, analyses, checks, captions, main, swept)
    write_text(report, text)

    drawn = {n: paths[png] for n, (png, _) in captions.items() if png}
    scratch = Path(tempfile.mkdtemp(prefix=SCRATCH, dir=out))
    try:
        if kind == "run":
            log_report(scratch, drawn, analyses[0], runs[0], text)
        else:  # one TensorBoard run per job: seeds and ablations side by side in the scalars
            for run, label, a in zip(runs, labels, analyses):
                job = (f"{run.name.split('_', 1)[0]}_{label.replace(ROOM_SEPARATOR, '_')}_"
                       f"{run.ablation}_seed{run.seed}")
                log_report(scratch / job, drawn if run is main else {}, a,
                           run if run in shown.values() else None, text if run is main else None)
        owned.move_in(scratch, TB_DIR)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    owned.commit()
    return report


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="cogmap-report", description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path, help="a cogmap-pipeline run directory or a multirun sweep directory")
    parser.add_argument("--config-dir", action="append", default=[], metavar="DIR",
                        help="a config directory of your own whose classes the run may name "
                             "(a run's files build no other class than cogmap's)")
    args = parser.parse_args(argv)
    try:
        trust_config_dirs(args.config_dir)
        report = write_report(args.dir)
    except CogmapError as err:
        print(f"cogmap-report: error: {err}", file=sys.stderr)
        sys.exit(2)
    except OSError as err:  # a read-only or full disk, ...
        print(f"cogmap-report: error: cannot write the report into {args.dir} "
              f"({err.strerror}: {err.filename}); copy the run somewhere writable and report "
              f"that", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print(f"cogmap-report: interrupted; run cogmap-report {args.dir} again to finish the "
              f"report", file=sys.stderr)
        sys.exit(130)
    print(report)
    summary = json.loads((report.parent / "analysis.json").read_text())
    for row in summary["claims"]:
        print(f"  {row['status']:>15}  {row['name']} (method {row['method']})")


if __name__ == "__main__":
    main()
