"""Wall time of the whole pipeline and of each of its stages, as a user runs it.

    .venv/bin/python benchmarks/pipeline.py                          # experiment=quick
    .venv/bin/python benchmarks/pipeline.py --experiment smoke       # seconds: checks the script
    .venv/bin/python benchmarks/pipeline.py --threads 1 -- data.batch_size=20   # extra overrides

Runs `cogmap-pipeline experiment=<experiment>` in a subprocess into a fresh temporary run
directory (removed afterwards unless --keep), with the repository as working directory, so the
data cache under data/ is used as in a real run (--fresh-data: a temporary cache, so that data
generation is timed too). Rows:

- startup: interpreter start, imports and config composition, until Hydra writes the run's
  .hydra/config.yaml;
- one per stage: from the end of the row before to the moment the stage wrote its metrics.json,
  so everything the stage does (its config, loading or generating data, training, evaluating,
  writing its outputs);
- report: the reproduction report the pipeline ends with (report.md, figures, analysis.json);
- exit: the rest (interpreter exit);
- total: the subprocess's wall time, with the subprocess's peak resident memory and the
  machine's speed measured just before (`matmul_gflops`, `lstm_step_ms`: benchmarks/machine.py).

Output: one JSON object per stage on its own line, then one for the total, then a table.
Others' processes on the machine slow every figure: say so when reporting one.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "benchmarks"))

from machine import yardsticks  # noqa: E402

from cogmap.analysis.rundir import Run  # noqa: E402  (the run's stages, in pipeline order)


def pipeline_command(run_dir: Path, args) -> list[str]:
    exe = Path(sys.executable).with_name("cogmap-pipeline")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "cogmap.commands.pipeline"]
    cmd += [f"experiment={args.experiment}", f"hydra.run.dir={run_dir}"]
    if args.threads:
        cmd.append(f"threads={args.threads}")
    if args.data_dir:
        cmd.append(f"paths.data_dir={args.data_dir}")
    return cmd + list(args.overrides)


def stage_times(run_dir: Path, started: float) -> list[dict]:
    rows, previous, stages = [], started, Run(run_dir).stages
    hydra_cfg = run_dir / ".hydra" / "config.yaml"  # written when Hydra hands over to the job
    if hydra_cfg.exists():
        previous = hydra_cfg.stat().st_mtime
        rows.append({"stage": "startup", "wall_s": round(previous - started, 1)})
    for key in stages:
        done = run_dir / key / "metrics.json"
        if not done.exists():
            break
        end = done.stat().st_mtime
        rows.append({"stage": key, "wall_s": round(end - previous, 1)})
        previous = end
    # cogmap-pipeline ends with the reproduction report (cogmap.commands.report.write_report)
    written = [f.stat().st_mtime for f in run_dir.rglob("*") if f.is_file()
               and f.relative_to(run_dir).parts[0] not in (*stages, ".hydra")
               and f.name != "summary.json" and not f.name.endswith(".log")]
    if written and len(rows) > len(stages):
        rows.append({"stage": "report", "wall_s": round(max(written) - previous, 1)})
    return rows


def table(rows: list[dict]) -> str:
    width = max(len(r["stage"]) for r in rows)
    lines = [f"{'stage'.ljust(width)}  {'wall_s':>8}  {'share':>6}", "-" * (width + 18)]
    total = rows[-1]["wall_s"]
    for r in rows:
        share = f"{100 * r['wall_s'] / total:5.1f}%" if total else ""
        lines.append(f"{r['stage'].ljust(width)}  {r['wall_s']:8.1f}  {share:>6}")
    return "\n".join(lines)


def main(argv=None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--experiment", default="quick", choices=["quick", "smoke", "paper"])
    p.add_argument("--threads", type=int, default=None, help="threads=N for every stage")
    p.add_argument("--fresh-data", action="store_true",
                   help="generate the data sets into a temporary cache (timed with the stages)")
    p.add_argument("--keep", action="store_true", help="keep the run directory and print it")
    p.add_argument("--log", type=Path, default=None, help="write the pipeline's output here")
    p.add_argument("overrides", nargs="*", help="more Hydra overrides for cogmap-pipeline")
    args = p.parse_args(argv)

    tmp = Path(tempfile.mkdtemp(prefix="cogmap-bench-"))
    run_dir = tmp / "run"
    args.data_dir = str(tmp / "data") if args.fresh_data else None
    cmd = pipeline_command(run_dir, args)
    yardstick = yardsticks(args.threads, smoke=args.experiment == "smoke")
    print("# " + " ".join(cmd) + f"  (machine: {yardstick})", file=sys.stderr)
    log = open(args.log, "w") if args.log else subprocess.DEVNULL
    started = time.time()
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=REPO, stdout=log, stderr=subprocess.STDOUT,
                              env={**os.environ, "HYDRA_FULL_ERROR": "1"})
        total = time.perf_counter() - t0
        rows = stage_times(run_dir, started)
        done = sum(r["stage"] not in ("startup", "report") for r in rows)
        accounted = sum(r["wall_s"] for r in rows)
        rows.append({"stage": "exit", "wall_s": round(max(total - accounted, 0.0), 1)})
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        for row in rows:
            print(json.dumps({**row, "experiment": args.experiment}), flush=True)
        summary = {"stage": "total", "wall_s": round(total, 1), "experiment": args.experiment,
                   "peak_rss_mb": round(peak, 1), "returncode": proc.returncode,
                   "stages_done": done, **yardstick}
        print(json.dumps(summary), flush=True)
        print(table(rows + [summary]))
        if proc.returncode:
            print(f"cogmap-pipeline failed (exit {proc.returncode})"
                  + (f"; see {args.log}" if args.log else "; rerun with --log FILE"),
                  file=sys.stderr)
    finally:
        if args.log:
            log.close()
        if args.keep:
            print(f"# run directory kept: {run_dir}", file=sys.stderr)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    if proc.returncode:
        sys.exit(proc.returncode)
    return rows + [summary]


if __name__ == "__main__":
    main()
