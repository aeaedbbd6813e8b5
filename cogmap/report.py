"""cogmap-report DIR: the reproduction report of a cogmap-pipeline run, or of a multirun sweep.

    cogmap-report outputs/2026-01-01/12-00-00        # one run
    cogmap-report multirun/2026-01-01/12-00-00       # a sweep: seeds aggregated, ablations side by side

Writes DIR/report.md (figures in DIR/figures/), DIR/analysis.json (every number) and
DIR/tb_report/ (TensorBoard: figures, scalars, the states as an embedding). Stages a run has not
finished are reported as "not run"."""
from __future__ import annotations

import argparse
import json
import logging
import shutil
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # before anything imports pyplot (TensorBoard's add_figure does)

from cogmap.analysis import markdown as md  # noqa: E402
from cogmap.analysis.claims import claims, get, targets  # noqa: E402
from cogmap.analysis.measures import analyse_run, nav_endpoints  # noqa: E402
from cogmap.analysis.rundir import STAGES, Run, open_dir  # noqa: E402
from cogmap.analysis.run_figures import all_figures, lead  # noqa: E402
from cogmap.analysis.tensorboard import log_report  # noqa: E402
from cogmap.errors import CogmapError  # noqa: E402
from cogmap.io import write_json, write_text  # noqa: E402
from cogmap.owned_files import OwnedFiles  # noqa: E402

log = logging.getLogger("cogmap")
FIGURE_DIR = "figures"
TB_DIR = "tb_report"


def shown_runs(runs: list[Run]) -> dict[str, Run]:
    """One run per ablation, its lowest seed: the one whose figures the report shows."""
    shown: dict[str, Run] = {}
    for run in sorted(runs, key=lambda r: r.seed):
        shown.setdefault(run.ablation, run)
    return shown


def seed_groups(runs: list[Run], analyses: list[dict]) -> dict[int, dict[str, dict]]:
    groups: dict[int, dict[str, dict]] = defaultdict(dict)
    for run, a in zip(runs, analyses):
        groups[run.seed].setdefault(run.ablation, a)
    return dict(sorted(groups.items()))


def run_lines(runs: list[Run], analyses: list[dict]) -> str:
    rows = [[r.name, r.ablation, r.seed,
             *(("✓" if a["stages"][s] == "done" else "not run") for s in STAGES)]
            for r, a in zip(runs, analyses)]
    return md.table(["run", "ablation", "seed", *STAGES], rows)


def render(out: Path, kind: str, runs: list[Run], analyses: list[dict], claim_rows: list[dict],
           target_rows: list[dict], captions: dict[str, tuple[str | None, str]]) -> str:
    shown = shown_runs(runs)
    key = lead(shown)
    main = analyses[runs.index(shown[key])]
    seeds = sorted({r.seed for r in runs})
    parts = [
        f"# cogmap reproduction report — {out.name}",
        f"Noguchi et al. (2022), *Multi-modal shared module that enables the bottom-up formation of "
        f"map representation and top-down map reading*, against this {kind} "
        f"({len(runs)} run{'s' * (len(runs) > 1)}, seeds {', '.join(map(str, seeds))}).",
        "Numbers: `analysis.json` beside this file. TensorBoard (figures, scalars, the internal "
        f"states in the Projector): `tensorboard --logdir {out / TB_DIR}`.",
        "## Runs", run_lines(runs, analyses),
        "## The paper's claims beside this " + kind,
        "Each verdict follows from the criterion stated in its row"
        + (" and holds when it holds on at least 2/3 of the seeds where it could be evaluated."
           if len(seeds) > 1 else ".")
        + " *not run*: the run (or ablation) the check needs is missing."
        + (" Runs marked `+<diagnostic>` are not the paper's method (`conf/diagnostic/`): the "
           "checks of the map and navigation never read them, so with no run of the paper's "
           "method they say *not run*; their numbers are in the tables below."
           if any(r.diagnostic != "none" for r in runs) else ""),
        md.checks_table(claim_rows),
        "## Stage targets (issue 3)",
        "Targets of the default CPU experiment; in a sweep each must hold on at least 2 of 3 seeds.",
        md.checklist(target_rows),
    ]
    if kind == "sweep":
        by_ablation: dict[str, list[dict]] = defaultdict(list)
        for run, a in zip(runs, analyses):
            by_ablation[run.ablation].append(a)
        parts += ["## Seeds aggregated (mean ± std over seeds)", md.aggregate_table(by_ablation)]
    parts += [
        f"## Numbers of {shown[key].name} (ablation {shown[key].ablation}, seed {shown[key].seed})",
        "Position probes are linear, fitted on the first half of the held-out sequences and scored "
        "on the other half. *own ICA*: FastICA (2 components) fitted on the modality's own states, "
        "components chosen and signed for the best match with x and y. *vision ICA space*: the "
        "modality's states projected into the ICA fitted on the vision states of the same network, "
        "with vision's orientation (r near +1: lies where vision's states of the same place do; "
        "near −1: mirrored). Participation ratio: (Σλ)²/Σλ² of the states' covariance eigenvalues "
        "(2 for a flat sheet, 128 at most). The untrained-network control is computed for vision "
        "only (a fresh network of the run's model config on the same held-out vision sequences).",
        md.modality_table(main),
        "### Probe error against steps since the last unmasked input",
        md.steps_table(main),
        "### How the map was learnt", md.map_learning_lines(get(main, "metrics", "map")),
        "### Navigation", md.navigation_lines(main["navigation"]),
        "## Figures",
    ]
    for name, (png, caption) in captions.items():
        parts.append(f"![{name}]({png})\n\n{caption}" if png else f"- {caption}")
    return "\n\n".join(parts) + "\n"


def write_report(path: str | Path) -> Path:
    """Write DIR/report.md, DIR/analysis.json, DIR/figures/*.png and DIR/tb_report/ for a run or
    a sweep directory; returns the report.md path. Missing stages are reported as "not run";
    a directory that is neither a run nor a sweep raises CogmapError."""
    out = Path(path)
    kind, runs = open_dir(out)
    endpoints = [nav_endpoints(r) for r in runs]
    analyses = [analyse_run(r, e) for r, e in zip(runs, endpoints)]
    groups = seed_groups(runs, analyses)
    claim_rows, target_rows = claims(groups), targets(groups)

    shown = shown_runs(runs)
    shown_analyses = {ab: analyses[runs.index(r)] for ab, r in shown.items()}
    shown_endpoints = {ab: endpoints[runs.index(r)] for ab, r in shown.items()}
    figures = all_figures(shown, shown_analyses, shown_endpoints)
    # The report's files share the directory with whatever the user keeps there: each is listed
    # as cogmap's, and a rewrite replaces or removes only listed files (no figure or event file
    # of an earlier report, of a run that had fewer stages then, is left behind).
    owned = OwnedFiles(out)
    captions = {n: (f"{FIGURE_DIR}/{n}.png" if fig is not None else None, caption)
                for n, (fig, caption) in figures.items()}
    paths = {p: owned.claim(p) for p in ["analysis.json", "report.md",
                                         *(png for png, _ in captions.values() if png)]}
    for name, (fig, _) in figures.items():  # every path claimed first: nothing half-written
        if fig is not None:
            fig.savefig(paths[captions[name][0]], dpi=110)

    write_json(paths["analysis.json"], {
        "kind": kind, "claims": claim_rows, "targets": target_rows,
        "figures": {n: {"png": p, "caption": c} for n, (p, c) in captions.items()},
        "runs": analyses})
    report = paths["report.md"]
    text = render(out, kind, runs, analyses, claim_rows, target_rows, captions)
    write_text(report, text)

    main = shown[lead(shown)]
    drawn = {n: f for n, (f, _) in figures.items() if f is not None}
    scratch = Path(tempfile.mkdtemp(prefix=".cogmap-tb-", dir=out))
    try:
        if kind == "run":
            log_report(scratch, drawn, analyses[0], runs[0], text)
        else:  # one TensorBoard run per job: seeds and ablations side by side in the scalars
            for run, a in zip(runs, analyses):
                job = f"{run.name.split('_', 1)[0]}_{run.ablation}_seed{run.seed}"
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
    args = parser.parse_args(argv)
    try:
        report = write_report(args.dir)
    except CogmapError as err:
        print(f"cogmap-report: error: {err}", file=sys.stderr)
        sys.exit(2)
    except PermissionError as err:
        print(f"cogmap-report: error: cannot write the report into {args.dir} "
              f"({err.strerror}: {err.filename}); copy the run somewhere writable and report "
              f"that", file=sys.stderr)
        sys.exit(2)
    print(report)
    summary = json.loads((report.parent / "analysis.json").read_text())
    for row in summary["claims"]:
        print(f"  {row['status']:>15}  {row['name']}")


if __name__ == "__main__":
    main()
