"""cogmap-snapshot: carry a pipeline run to another machine.

    cogmap-snapshot save RUN_DIR SNAPSHOT      # a running or interrupted run's resumable state
    cogmap-snapshot restore SNAPSHOT RUN_DIR   # onto a fresh machine; prints the resume command

A snapshot is small enough to commit or copy to shared storage: the run's configs and summary,
each finished stage's model.pt, metrics.json and config.yaml, and the running stage's
checkpoints/last.ckpt. Left out: TensorBoard files, the data cache (regenerated, verified),
best.ckpt and each finished stage's states.npz (the largest files: the pipeline evaluates the
stage's model.pt again when it resumes, which gives them back). manifest.json lists every file
with its size and SHA-256, and the run's history: when it was saved and restored, and how far
it had got each time.

Snapshots are shared, so a snapshot (and a run) is data that may be hostile. restore writes only
regular files strictly inside its target, each reached in the snapshot without a symbolic link,
its size checked before it is read and its SHA-256 as it is copied; it fills a hidden folder
beside the target and renames it into place, so a refusal or a failure leaves nothing behind.
save packs only the run's own regular files (never what a link points to) and replaces only a
folder that holds a cogmap snapshot and nothing else. The resume command restore prints is
shell-quoted, and its overrides cannot reach Hydra's own settings (the run directory)."""
from __future__ import annotations

import argparse
import datetime as dt
import fcntl
import hashlib
import json
import os
import re
import shlex
import shutil
import socket
import stat
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import torch
import yaml
from omegaconf import ListConfig

from cogmap.errors import CogmapError
from cogmap.runs.io import is_disk_full, size_text, write_json
from cogmap.runs.lock import _open_lock
from cogmap.runs.safe_paths import (copy_regular, file_size, files_under, plain_name, plain_relative,
                               read_regular, walk)
from cogmap.runs.trusted import MAX_CONFIG_BYTES, read_config

MANIFEST = "manifest.json"
HISTORY = ".cogmap-snapshot.json"   # a restored run's history, carried into its next snapshot
RUN_FILES = ("run_config.yaml", "summary.json", ".hydra/config.yaml", ".hydra/overrides.yaml")
FORMAT = "cogmap-snapshot 1"   # marks a manifest as cogmap's (older ones lack it)
# A manifest lists a few dozen files and a short history; no snapshot's comes near this.
MAX_MANIFEST_BYTES = 16 << 20
SHA256 = re.compile(r"[0-9a-f]{64}")


def now() -> str:
    return dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


# ---- the run: only its own regular files --------------------------------------------------

def run_file(run_dir: Path, rel: str) -> bool:
    """Whether the run holds the regular file `rel`; a link (on the way or at the end) or
    anything but a file there is refused: a snapshot never packs what a link points to."""
    kind, where = walk(run_dir, rel)
    if kind == "link":
        raise CogmapError(f"{where} is a symbolic link: a snapshot holds only the run's own "
                          f"files, never what a link points to; replace it with the file")
    if kind == "other":
        raise CogmapError(f"{where} is not a regular file or folder as a run's would be: "
                          f"refused")
    return kind == "file"


def stage_keys(run_dir: Path) -> list[str]:
    config = read_config(run_dir / "run_config.yaml")   # bounded, no aliases
    steps = config.get("pipeline")
    if not isinstance(steps, ListConfig) or not all(isinstance(s, ListConfig) and len(s)
                                                    for s in steps):
        raise CogmapError(f"{run_dir}/run_config.yaml has no pipeline of stages: refused")
    keys = [str(step[0]) for step in steps]
    bad = [k for k in keys if not plain_name(k)]
    if bad:   # a key names the stage's folder: it may not climb out of the run
        raise CogmapError(f"{run_dir}/run_config.yaml: stage {bad[0]!r} is not a plain folder "
                          f"name: refused")
    return keys


def stage_state(run_dir: Path, key: str, epochs: bool = True) -> tuple[str, list[str]]:
    """('finished' | 'running, after epoch N' | 'not started', the files that carry it); without
    `epochs`, a running stage's checkpoint is not read (it may be being written)."""
    if run_file(run_dir, f"{key}/metrics.json"):
        return "finished", [f for f in ("config.yaml", "metrics.json", "model.pt")
                            if run_file(run_dir, f"{key}/{f}")]
    if run_file(run_dir, f"{key}/checkpoints/last.ckpt"):
        run_file(run_dir, f"{key}/config.yaml")   # (a link there refused too)
        epoch = checkpoint_epoch(run_dir / key / "checkpoints" / "last.ckpt") if epochs else "?"
        return f"running, after epoch {epoch}", ["config.yaml", "checkpoints/last.ckpt"]
    return "not started", []


def checkpoint_epoch(path: Path) -> int:
    """The epochs a Lightning checkpoint has finished; one being written is refused."""
    try:
        return int(torch.load(path, map_location="cpu", weights_only=True)["epoch"]) + 1
    except Exception as err:
        raise CogmapError(f"{path} is not a readable checkpoint ({type(err).__name__}); if the "
                          f"run is writing it, save again in a moment") from None


def plan(run_dir: Path, epochs: bool = True) -> tuple[dict[str, str], list[str]]:
    """Each stage's state and every file (relative to the run directory) the snapshot holds."""
    if not run_file(run_dir, "run_config.yaml"):
        raise CogmapError(f"{run_dir} is not a cogmap-pipeline run directory (no run_config.yaml)")
    states, files = {}, [f for f in RUN_FILES if run_file(run_dir, f)]
    for key in stage_keys(run_dir):
        states[key], own = stage_state(run_dir, key, epochs)
        files += [f"{key}/{f}" for f in own]
    return states, files


def check_overrides(found, where: str) -> list[str]:
    """A resume command's overrides: strings that set the run's config and nothing of Hydra's
    own (hydra.run.dir would send the resumed run elsewhere), each one shell word of one line."""
    if not isinstance(found, list) or not all(isinstance(o, str) for o in found):
        raise CogmapError(f"{where}: its overrides are not a list of strings: refused")
    for o in found:
        if o.lstrip("+~").startswith(("hydra.", "hydra/")) or any(c in o for c in "\x00\n\r"):
            raise CogmapError(f"{where}: override {o!r} sets Hydra's own settings or holds a "
                              f"line break or NUL, which no run's resume needs: refused")
    return found


def overrides(run_dir: Path) -> list[str]:
    """The command-line overrides the run was started with (Hydra's record), less its directory."""
    rel = ".hydra/overrides.yaml"
    if not run_file(run_dir, rel):
        return []
    try:
        found = yaml.safe_load(read_regular(run_dir, rel, MAX_CONFIG_BYTES)) or []
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise CogmapError(f"{run_dir / rel} is not valid YAML ({type(err).__name__})") from None
    if isinstance(found, list):
        found = [o for o in found if not (isinstance(o, str) and o.startswith("hydra.run.dir="))]
    return check_overrides(found, str(run_dir / rel))


def read_json(root: Path, rel: str, what: str):
    try:
        return json.loads(read_regular(root, rel, MAX_MANIFEST_BYTES))
    except (ValueError, RecursionError):   # (UnicodeDecodeError is a ValueError)
        raise CogmapError(f"{root / rel} is not JSON: {what}") from None


def previous_history(run_dir: Path, earlier: dict | None) -> list[dict]:
    """The run's history: a restored run's own record, else the snapshot it replaces."""
    if run_file(run_dir, HISTORY):
        record = read_json(run_dir, HISTORY, "delete it to save the run without its history")
        history = record.get("history") if isinstance(record, dict) else None
        if not isinstance(history, list) or not all(isinstance(h, dict) for h in history):
            raise CogmapError(f"{run_dir / HISTORY} is not a cogmap history: delete it to save "
                              f"the run without its history")
        return history
    return list(earlier["history"]) if earlier else []


# ---- the manifest: a claim, checked before anything is read --------------------------------

def read_manifest(snapshot: Path) -> dict:
    """The snapshot's manifest, every field checked; anything else is refused in one line."""
    if walk(snapshot, MANIFEST)[0] != "file":
        raise CogmapError(f"{snapshot} is not a cogmap snapshot (no {MANIFEST} as a regular "
                          f"file)")
    manifest = read_json(snapshot, MANIFEST, "not a cogmap snapshot's manifest")
    bad = manifest_problem(manifest)
    if bad:
        raise CogmapError(f"{snapshot / MANIFEST} is not a cogmap snapshot's manifest ({bad}): "
                          f"refused")
    check_overrides(manifest["resume_overrides"], str(snapshot / MANIFEST))
    return manifest


def manifest_problem(manifest) -> str | None:
    """What is wrong with a parsed manifest, or None."""
    if not isinstance(manifest, dict):
        return "not a mapping"
    need = {"files": dict, "history": list, "resume_overrides": list, "stages": dict}
    for key, kind in need.items():
        if not isinstance(manifest.get(key), kind):
            return f"no {key!r} {kind.__name__}"
    if manifest.get("format", FORMAT) != FORMAT:
        return f"format {manifest['format']!r}, not {FORMAT!r}"
    if not isinstance(manifest.get("run", ""), str):
        return "'run' is not a string"
    if not all(isinstance(h, dict) for h in manifest["history"]):
        return "a history entry is not a mapping"
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in manifest["stages"].items()):
        return "a stage's state is not a string"
    for rel, meta in manifest["files"].items():
        # a file's path may not leave the snapshot (nor the run it is restored into)
        if not plain_relative(rel):
            return f"file {rel!r} is not a plain relative path"
        if (not isinstance(meta, dict) or type(meta.get("bytes")) is not int
                or meta["bytes"] < 0 or not isinstance(meta.get("sha256"), str)
                or not SHA256.fullmatch(meta["sha256"])):
            return f"file {rel!r} has no whole size and SHA-256"
    return None


# ---- one writer at a time, and a folder swapped in whole -----------------------------------

@contextmanager
def holding_target(target: Path):
    """Hold `target` (a snapshot or a run being written) for the with-block, or refuse at once:
    two restores into one folder would mix their files. run_lock's mechanism (flock, opened
    without following a link), on a file beside the target, which must stay empty until its
    contents are renamed in. The holder removes the file; one who opened it before that finds
    it gone once it has the lock, and is refused as well."""
    lock = target.with_name(f".{target.name}.cogmap-snapshot.lock")
    busy = CogmapError(f"another cogmap-snapshot is writing {target}; wait for it to finish, or "
                       f"give this one another folder")
    try:
        fd = _open_lock(lock)
    except OSError as err:
        raise CogmapError(f"cannot write beside {target} ({err.strerror}); choose another "
                          f"folder") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            held, now_there = os.fstat(fd), os.lstat(lock)
        except (BlockingIOError, FileNotFoundError):
            raise busy from None
        if (held.st_dev, held.st_ino) != (now_there.st_dev, now_there.st_ino):
            raise busy
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)
    finally:
        os.close(fd)


def new_folder_beside(target: Path, purpose: str) -> Path:
    """A new hidden folder in the target's parent (the same file system: a rename moves it into
    place whole), with the mode a plain mkdir would give it."""
    folder = Path(tempfile.mkdtemp(prefix=f".{target.name}.{purpose}-", dir=target.parent))
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(folder, 0o777 & ~mask)
    return folder


def os_error(err: OSError, target: Path, done: str) -> CogmapError:
    """The one line of a write that the system refused."""
    if is_disk_full(err):
        return CogmapError(f"no space left on the device for {target}; {done}: free some space "
                           f"and run the same command again")
    return CogmapError(f"cannot write {target} ({err.strerror}: {err.filename}); {done}")


# ---- save -----------------------------------------------------------------------------------

def check_save_dest(run_dir: Path, dest: Path) -> tuple[dict | None, set[str]]:
    """Refuse a destination that is not ours to replace; else the snapshot it holds (None for a
    new or empty folder) and the files it holds, which the save may remove."""
    run, there = run_dir.resolve(), dest.resolve()
    if there == run or there.is_relative_to(run) or run.is_relative_to(there):
        raise CogmapError(f"{dest} is the run {run_dir}, inside it or around it: give a folder "
                          f"outside the run")
    try:
        mode = os.lstat(dest).st_mode
    except FileNotFoundError:
        return None, set()
    if not stat.S_ISDIR(mode):
        raise CogmapError(f"{dest} exists and is not a folder (a file or a link): give an empty "
                          f"or new folder")
    held = files_under(dest)
    if held == set():
        return None, held
    earlier = None
    if held is not None and MANIFEST in held:
        try:
            earlier = read_manifest(dest)
        except CogmapError:
            pass
    if earlier is None or held != {*earlier["files"], MANIFEST}:
        raise CogmapError(f"{dest} exists and is not a cogmap snapshot (or holds files its "
                          f"{MANIFEST} does not list): give an empty or new folder")
    return earlier, held


def copy_run(run_dir: Path, tmp: Path) -> tuple[dict[str, str], list[str]]:
    """Copy the run's resumable state into `tmp`: each stage's state, the files copied."""
    for attempt in range(3):   # a running pipeline may finish an epoch or a stage meanwhile
        for entry in list(tmp.iterdir()):   # (the folder is ours: new_folder_beside)
            if entry.is_dir():
                shutil.rmtree(entry)
            else:
                entry.unlink()
        try:
            states, files = plan(run_dir)
            for rel in files:
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                copy_regular(run_dir, rel, tmp / rel)
            for rel in files:
                if rel.endswith(".ckpt"):
                    checkpoint_epoch(tmp / rel)   # the copy is whole
            if plan(run_dir) == (states, files):
                return states, files
        except (CogmapError, OSError) as err:
            if attempt == 2:
                raise
            if isinstance(err, OSError) and is_disk_full(err):
                raise
        time.sleep(2)
    raise CogmapError(f"{run_dir} kept changing while it was copied; save again")


def save(run_dir: str | Path, dest: str | Path) -> dict:
    """Copy the run's resumable state into `dest` (made, or an earlier snapshot replaced)."""
    run_dir, dest = Path(run_dir), Path(os.path.abspath(dest))
    earlier, held = check_save_dest(run_dir, dest)
    plan(run_dir, epochs=False)   # a link, or a folder that is no run, refused at once
    resume = overrides(run_dir)
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        with holding_target(dest):
            earlier, held = check_save_dest(run_dir, dest)   # again, now that it is held
            tmp = new_folder_beside(dest, "saving")
            try:
                states, files = copy_run(run_dir, tmp)
                history = previous_history(run_dir, earlier)
                history.append({"saved": now(), "host": socket.gethostname(), "stages": states})
                manifest = {"format": FORMAT, "run": run_dir.name, "stages": states,
                            "history": history, "resume_overrides": resume,
                            "files": {rel: {"bytes": (tmp / rel).stat().st_size,
                                            "sha256": sha256(tmp / rel)} for rel in files}}
                write_json(tmp / MANIFEST, manifest)
                swap_in(tmp, dest, held)
            except BaseException:
                shutil.rmtree(tmp, ignore_errors=True)
                raise
    except OSError as err:
        raise os_error(err, dest, "the snapshot was not saved") from None
    return manifest


def swap_in(new: Path, dest: Path, held: set[str]) -> None:
    """Put the folder `new` at `dest`. A folder there (empty, or the earlier snapshot, which
    holds the files `held`) is first moved aside, checked to hold still only those files (a
    file added meanwhile would be lost), and removed only once `new` is in its place."""
    if not os.path.lexists(dest):
        os.rename(new, dest)
        return
    old = new_folder_beside(dest, "replaced")
    try:
        os.rename(dest, old)   # (onto the new empty folder: rename replaces an empty folder)
    except BaseException:
        old.rmdir()
        raise
    try:
        if files_under(old) != held:
            raise CogmapError(f"{dest} changed while the snapshot was saved; it is left as it "
                              f"was: save again")
        os.rename(new, dest)
    except BaseException:
        os.rename(old, dest)   # the earlier snapshot back in its place, as it was
        raise
    shutil.rmtree(old)


# ---- restore --------------------------------------------------------------------------------

def check_restore_target(run_dir: Path) -> None:
    """Refuse a target that is not a new or empty folder: restore never writes into a run."""
    try:
        mode = os.lstat(run_dir).st_mode
    except FileNotFoundError:
        return
    if stat.S_ISLNK(mode):
        raise CogmapError(f"{run_dir} is a symbolic link: restore into a new directory")
    if not stat.S_ISDIR(mode):
        raise CogmapError(f"{run_dir} is a file: restore into a new directory")
    if any(run_dir.iterdir()):
        raise CogmapError(f"{run_dir} is not empty: restore into a new directory")


def check_snapshot_files(snapshot: Path, files: dict) -> None:
    """Every file the manifest lists is a regular file of its size in the snapshot, reached
    without a link: looked at before a byte is read (a 10 TB sparse file is refused by size)."""
    for rel, meta in files.items():
        size = file_size(snapshot, rel)
        if size != meta["bytes"]:
            raise CogmapError(f"{snapshot / rel} is damaged ({size} bytes, not the "
                              f"{meta['bytes']} {MANIFEST} says); fetch the snapshot again")


def fill(snapshot: Path, files: dict, tmp: Path) -> None:
    """Copy every listed file into `tmp`, each verified by its size and SHA-256 as it is read."""
    needed, free = sum(m["bytes"] for m in files.values()), shutil.disk_usage(tmp).free
    if needed > free:
        raise CogmapError(f"{snapshot} needs {size_text(needed)}, but {tmp.parent} has "
                          f"{size_text(free)} free; free some space or restore elsewhere")
    for rel, meta in files.items():
        (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
        copied, digest = copy_regular(snapshot, rel, tmp / rel, size=meta["bytes"])
        if (copied, digest) != (meta["bytes"], meta["sha256"]):
            raise CogmapError(f"{snapshot / rel} is missing or damaged (its SHA-256 differs from "
                              f"{MANIFEST}'s); fetch the snapshot again")


def restore(snapshot: str | Path, run_dir: str | Path) -> dict:
    """Lay a snapshot out as a run directory that the pipeline resumes; every file verified."""
    snapshot, run_dir = Path(snapshot), Path(os.path.abspath(run_dir))
    manifest = read_manifest(snapshot)
    check_restore_target(run_dir)
    check_snapshot_files(snapshot, manifest["files"])
    try:
        run_dir.parent.mkdir(parents=True, exist_ok=True)
        with holding_target(run_dir):
            check_restore_target(run_dir)   # again, now that it is held
            tmp = new_folder_beside(run_dir, "restoring")
            try:
                fill(snapshot, manifest["files"], tmp)
                history = [*manifest["history"], {"restored": now(), "host": socket.gethostname()}]
                write_json(tmp / HISTORY, {"history": history})
                move_in(tmp, run_dir)
            except BaseException:
                shutil.rmtree(tmp, ignore_errors=True)
                raise
    except OSError as err:
        raise os_error(err, run_dir, "nothing was restored") from None
    return manifest


def move_in(tmp: Path, run_dir: Path) -> None:
    """Rename the filled folder into place: the kernel refuses a target that is no longer a
    missing or empty folder (one filled, or made a link, meanwhile)."""
    try:
        os.rename(tmp, run_dir)
    except OSError:
        raise CogmapError(f"{run_dir} changed while the snapshot was restored (it is no longer a "
                          f"new or empty folder); nothing was restored") from None


def resume_command(manifest: dict, run_dir: Path) -> str:
    """The command that resumes the restored run, each word quoted for a POSIX shell."""
    words = [*manifest["resume_overrides"], f"hydra.run.dir={run_dir}"]
    return " ".join(["cogmap-pipeline", *map(shlex.quote, words)])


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
            print(f"restored into {shlex.quote(args.run_dir)}; resume it with:\n  "
                  f"{resume_command(manifest, Path(args.run_dir))}")
    except (CogmapError, OSError) as err:
        # one line, whatever a path or a manifest held
        text = err if isinstance(err, CogmapError) else f"{err.strerror or err}: {err.filename}"
        text = " ".join(str(text).splitlines())
        print(f"cogmap: error: {text}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
