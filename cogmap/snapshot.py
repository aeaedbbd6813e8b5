"""cogmap-snapshot: carry a pipeline run to another machine.

    cogmap-snapshot save RUN_DIR SNAPSHOT      # a running or interrupted run's resumable state
    cogmap-snapshot restore SNAPSHOT RUN_DIR   # onto a fresh machine; prints the resume command

A snapshot is small enough to commit or copy to shared storage: the run's configs and summary,
each finished stage's model.pt, metrics.json and config.yaml, and the running stage's
checkpoints/last.ckpt. Left out: TensorBoard files, the data cache (regenerated, verified),
best.ckpt and each finished stage's states.npz (the largest files: the pipeline evaluates the
stage's model.pt again when it resumes, which gives them back). manifest.json lists every file
with its size and SHA-256, and the run's history: when it was saved and restored, and how far
it had got each time."""
from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import shutil
import socket
import sys
import time
from pathlib import Path

import torch
from omegaconf import OmegaConf

from cogmap.errors import CogmapError
from cogmap.io import write_json

MANIFEST = "manifest.json"
HISTORY = ".cogmap-snapshot.json"   # a restored run's history, carried into its next snapshot
RUN_FILES = ("run_config.yaml", "summary.json", ".hydra/config.yaml", ".hydra/overrides.yaml")


def now() -> str:
    return dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def stage_keys(run_dir: Path) -> list[str]:
    config = OmegaConf.load(run_dir / "run_config.yaml")
    return [str(step[0]) for step in config.pipeline]


def stage_state(stage_dir: Path) -> tuple[str, list[str]]:
    """('finished' | 'running, after epoch N' | 'not started', the files that carry it)."""
    if (stage_dir / "metrics.json").is_file():
        return "finished", [f for f in ("config.yaml", "metrics.json", "model.pt")
                            if (stage_dir / f).is_file()]
    last = stage_dir / "checkpoints" / "last.ckpt"
    if last.is_file():
        return f"running, after epoch {checkpoint_epoch(last)}", ["config.yaml",
                                                                   "checkpoints/last.ckpt"]
    return "not started", []


def checkpoint_epoch(path: Path) -> int:
    """The epochs a Lightning checkpoint has finished; one being written is refused."""
    try:
        return int(torch.load(path, map_location="cpu", weights_only=True)["epoch"]) + 1
    except Exception as err:
        raise CogmapError(f"{path} is not a readable checkpoint ({type(err).__name__}); if the "
                          f"run is writing it, save again in a moment") from None


def plan(run_dir: Path) -> tuple[dict[str, str], list[str]]:
    """Each stage's state and every file (relative to the run directory) the snapshot holds."""
    if not (run_dir / "run_config.yaml").is_file():
        raise CogmapError(f"{run_dir} is not a cogmap-pipeline run directory (no run_config.yaml)")
    states, files = {}, [f for f in RUN_FILES if (run_dir / f).is_file()]
    for key in stage_keys(run_dir):
        states[key], own = stage_state(run_dir / key)
        files += [f"{key}/{f}" for f in own]
    return states, files


def save(run_dir: str | Path, dest: str | Path) -> dict:
    """Copy the run's resumable state into `dest` (made, or an earlier snapshot replaced)."""
    run_dir, dest = Path(run_dir), Path(dest)
    if dest.exists() and not (dest / MANIFEST).is_file() and any(dest.iterdir()):
        raise CogmapError(f"{dest} exists and is not a cogmap snapshot: give an empty or new folder")
    tmp = dest.with_name(f".{dest.name}.saving")
    for attempt in range(3):   # a running pipeline may finish an epoch or a stage meanwhile
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            states, files = plan(run_dir)
            for rel in files:
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(run_dir / rel, tmp / rel)
            for rel in files:
                if rel.endswith(".ckpt"):
                    checkpoint_epoch(tmp / rel)   # the copy is whole
            if plan(run_dir) == (states, files):
                break
        except (CogmapError, OSError):
            if attempt == 2:
                raise
        time.sleep(2)
    else:
        raise CogmapError(f"{run_dir} kept changing while it was copied; save again")
    history = previous_history(run_dir, dest)
    history.append({"saved": now(), "host": socket.gethostname(), "stages": states})
    manifest = {"run": run_dir.name, "stages": states, "history": history,
                "resume_overrides": overrides(run_dir),
                "files": {rel: {"bytes": (tmp / rel).stat().st_size, "sha256": sha256(tmp / rel)}
                          for rel in files}}
    write_json(tmp / MANIFEST, manifest)
    if dest.exists():
        shutil.rmtree(dest)
    tmp.rename(dest)
    return manifest


def previous_history(run_dir: Path, dest: Path) -> list[dict]:
    for path in (run_dir / HISTORY, dest / MANIFEST):
        if path.is_file():
            return list(json.loads(path.read_text()).get("history", []))
    return []


def overrides(run_dir: Path) -> list[str]:
    """The command-line overrides the run was started with (Hydra's record), less its directory."""
    path = run_dir / ".hydra" / "overrides.yaml"
    if not path.is_file():
        return []
    return [str(o) for o in OmegaConf.load(path) if not str(o).startswith("hydra.run.dir=")]


def restore(snapshot: str | Path, run_dir: str | Path) -> dict:
    """Lay a snapshot out as a run directory that the pipeline resumes; every file verified."""
    snapshot, run_dir = Path(snapshot), Path(run_dir)
    if not (snapshot / MANIFEST).is_file():
        raise CogmapError(f"{snapshot} is not a cogmap snapshot (no {MANIFEST})")
    if run_dir.exists() and any(run_dir.iterdir()):
        raise CogmapError(f"{run_dir} is not empty: restore into a new directory")
    manifest = json.loads((snapshot / MANIFEST).read_text())
    for rel, meta in manifest["files"].items():
        source = snapshot / rel
        if not source.is_file() or sha256(source) != meta["sha256"]:
            raise CogmapError(f"{source} is missing or damaged (its SHA-256 differs from "
                              f"{MANIFEST}'s); fetch the snapshot again")
    for rel in manifest["files"]:
        (run_dir / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(snapshot / rel, run_dir / rel)
    history = [*manifest["history"], {"restored": now(), "host": socket.gethostname()}]
    write_json(run_dir / HISTORY, {"history": history})
    return manifest


def resume_command(manifest: dict, run_dir: Path) -> str:
    return " ".join(["cogmap-pipeline", *manifest["resume_overrides"], f"hydra.run.dir={run_dir}"])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="cogmap-snapshot", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save", help="save a run's resumable state into a folder")
    s.add_argument("run_dir")
    s.add_argument("snapshot")
    r = sub.add_parser("restore", help="lay a snapshot out as a run directory to resume")
    r.add_argument("snapshot")
    r.add_argument("run_dir")
    args = parser.parse_args(argv)
    try:
        if args.command == "save":
            manifest = save(args.run_dir, args.snapshot)
            size = sum(f["bytes"] for f in manifest["files"].values())
            print(f"saved {args.snapshot}: {len(manifest['files'])} files, {size / 2**20:.1f} MiB; "
                  + "; ".join(f"{k} {v}" for k, v in manifest["stages"].items()))
        else:
            manifest = restore(args.snapshot, args.run_dir)
            print(f"restored into {args.run_dir}; resume it with:\n  "
                  f"{resume_command(manifest, Path(args.run_dir))}")
    except CogmapError as err:
        print(f"cogmap: error: {err}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
