"""A snapshot is shared, so it may be hostile: restore writes only verified regular files strictly
inside its target, all at once or not at all; save packs only the run's own files and replaces
only a snapshot of its own; the resume command restore prints is quoted for the shell. Each test
builds a tiny run or snapshot by hand (no training)."""
from __future__ import annotations

import errno
import hashlib
import json
import os
import shlex
import subprocess
import time
from pathlib import Path

import pytest

from cogmap.errors import CogmapError
from cogmap.runs import safe_paths, snapshot
from tests.conftest import run_command

MODEL = b"weights"


def make_snapshot(snap: Path, files: dict[str, bytes] | None = None, **fields) -> dict:
    """A snapshot folder holding `files` (default: one model.pt) and a manifest listing each
    with its true size and SHA-256 (`fields` replace the manifest's own)."""
    files = {"pretrain/model.pt": MODEL} if files is None else files
    for rel, data in files.items():
        (snap / rel).parent.mkdir(parents=True, exist_ok=True)
        (snap / rel).write_bytes(data)
    manifest = {"format": snapshot.FORMAT, "run": "run", "stages": {"pretrain": "finished"},
                "history": [], "resume_overrides": ["seed=0"],
                "files": {rel: {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
                          for rel, data in files.items()}, **fields}
    snap.mkdir(parents=True, exist_ok=True)
    (snap / snapshot.MANIFEST).write_text(json.dumps(manifest))
    return manifest


def make_run(run: Path) -> Path:
    """A run as cogmap-pipeline leaves it after its first stage (the second not started)."""
    (run / ".hydra").mkdir(parents=True)
    (run / "run_config.yaml").write_text("pipeline:\n- [pretrain, pretrain, vision]\n"
                                         "- [map, map, vision]\n")
    (run / ".hydra" / "overrides.yaml").write_text("- seed=0\n- threads=1\n")
    (run / "summary.json").write_text('{"pretrain": {}}')
    (run / "pretrain").mkdir()
    for name in ("config.yaml", "metrics.json", "model.pt"):
        (run / "pretrain" / name).write_text(f"the run's {name}")
    return run


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return run_command(snapshot.main, *args, cwd=cwd)


def assert_one_line_error(result: subprocess.CompletedProcess, match: str = "") -> None:
    """What a user sees of a refusal: exit status 2 and one line, never a traceback."""
    assert result.returncode == 2, result
    assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith("cogmap: error: ")
    assert match in result.stderr, result.stderr


def contents(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*")
            if p.is_file()}


# ---- restore: only regular files strictly inside the target -------------------------------

@pytest.mark.parametrize("entry", ["../../victim", "pretrain/../../../victim", "./victim",
                                   "pretrain//victim", "pretrain/", "/ABS"])
def test_restore_refuses_an_entry_that_is_not_a_plain_path_inside_the_target(tmp_path, entry):
    # the snapshot two folders deep, the target three: `../../victim` read from beside the
    # snapshot would be written beside the target, outside it
    snap, target = tmp_path / "s" / "snap", tmp_path / "t" / "u" / "run"
    payload = tmp_path / "victim"
    payload.write_bytes(MODEL)
    entry = str(payload) if entry == "/ABS" else entry
    make_snapshot(snap, {})
    manifest = json.loads((snap / snapshot.MANIFEST).read_text())
    manifest["files"] = {entry: {"bytes": len(MODEL), "sha256": hashlib.sha256(MODEL).hexdigest()}}
    (snap / snapshot.MANIFEST).write_text(json.dumps(manifest))
    (snap / "pretrain").mkdir()
    (snap / "pretrain" / "victim").write_bytes(MODEL)   # where `./victim`-like entries lead
    with pytest.raises(CogmapError, match="not a plain relative path"):
        snapshot.restore(snap, target)
    assert not (tmp_path / "t" / "victim").exists() and payload.read_bytes() == MODEL
    assert not (tmp_path / "t").exists()   # refused before anything was made


@pytest.mark.parametrize("link", ["file", "folder"])
def test_restore_never_reads_through_a_link_in_the_snapshot(tmp_path, link):
    secret = tmp_path / "home" / "secret"
    secret.parent.mkdir()
    secret.write_bytes(b"private key")   # the manifest lists it with its true size and digest
    snap, target = tmp_path / "snap", tmp_path / "run"
    make_snapshot(snap, {"pretrain/secret": b"private key"})
    if link == "file":
        (snap / "pretrain" / "secret").unlink()
        (snap / "pretrain" / "secret").symlink_to(secret)
    else:
        (snap / "pretrain" / "secret").unlink()
        (snap / "pretrain").rmdir()
        (snap / "pretrain").symlink_to(secret.parent)
    with pytest.raises(CogmapError, match="symbolic link"):
        snapshot.restore(snap, target)
    assert not target.exists() and sorted(os.listdir(tmp_path)) == ["home", "snap"]


def test_a_file_of_another_size_is_refused_before_a_byte_is_hashed(tmp_path, monkeypatch):
    snap = tmp_path / "snap"
    make_snapshot(snap)
    with open(snap / "pretrain" / "model.pt", "r+b") as handle:
        handle.truncate(10 << 40)   # 10 TB, sparse: hashing it would take days
    monkeypatch.setattr(safe_paths.hashlib, "sha256", lambda: pytest.fail("hashed"))
    monkeypatch.setattr(snapshot, "sha256", lambda path: pytest.fail("hashed"))
    start = time.monotonic()
    with pytest.raises(CogmapError, match=r"damaged \(10995116277760 bytes, not the 7"):
        snapshot.restore(snap, tmp_path / "run")
    assert time.monotonic() - start < 1
    assert not (tmp_path / "run").exists()


def test_a_snapshot_larger_than_the_free_space_is_refused_before_it_is_copied(tmp_path,
                                                                             monkeypatch):
    snap = tmp_path / "snap"
    make_snapshot(snap)
    huge = 10 << 40   # 10 TB, sparse, and so the manifest says: only the free space refuses it
    with open(snap / "pretrain" / "model.pt", "r+b") as handle:
        handle.truncate(huge)
    manifest = json.loads((snap / snapshot.MANIFEST).read_text())
    manifest["files"]["pretrain/model.pt"]["bytes"] = huge
    (snap / snapshot.MANIFEST).write_text(json.dumps(manifest))
    monkeypatch.setattr(snapshot, "copy_regular", lambda *args, **kwargs: pytest.fail("copied"))
    start = time.monotonic()
    with pytest.raises(CogmapError, match="free some space or restore elsewhere"):
        snapshot.restore(snap, tmp_path / "run")
    assert time.monotonic() - start < 1
    assert os.listdir(tmp_path) == ["snap"]


BAD_MANIFESTS = {
    "not JSON": b"{'files': ",
    "not UTF-8": b"\xff\xfe{}",
    "nested past the parser": b"[" * 100_000,
    "not a mapping": b"[1, 2]",
    "no files": json.dumps({"history": [], "resume_overrides": [], "stages": {}}).encode(),
    "files a list": json.dumps({"history": [], "resume_overrides": [], "stages": {},
                                "files": ["pretrain/model.pt"]}).encode(),
    "size a string": json.dumps({"history": [], "resume_overrides": [], "stages": {}, "files": {
        "pretrain/model.pt": {"bytes": "7", "sha256": "0" * 64}}}).encode(),
    "size a bool": json.dumps({"history": [], "resume_overrides": [], "stages": {}, "files": {
        "pretrain/model.pt": {"bytes": True, "sha256": "0" * 64}}}).encode(),
    "no digest": json.dumps({"history": [], "resume_overrides": [], "stages": {}, "files": {
        "pretrain/model.pt": {"bytes": 7}}}).encode(),
    "overrides a string": json.dumps({"history": [], "resume_overrides": "seed=0", "stages": {},
                                      "files": {}}).encode(),
    "history of strings": json.dumps({"history": ["x"], "resume_overrides": [], "stages": {},
                                      "files": {}}).encode(),
    "another format": json.dumps({"format": "npm 9", "history": [], "resume_overrides": [],
                                  "stages": {}, "files": {}}).encode(),
}


@pytest.mark.parametrize("text", BAD_MANIFESTS.values(), ids=BAD_MANIFESTS.keys())
def test_a_manifest_that_is_not_cogmaps_is_refused_in_one_line(tmp_path, text):
    snap = tmp_path / "snap"
    make_snapshot(snap)
    (snap / snapshot.MANIFEST).write_bytes(text)
    assert_one_line_error(cli("restore", "snap", "run", cwd=tmp_path), "snap/manifest.json")
    assert not (tmp_path / "run").exists()


# ---- restore: all at once or nothing, into a new folder, one at a time --------------------

def test_a_failed_restore_leaves_nothing_behind_and_a_retry_works(tmp_path, monkeypatch):
    snap, target = tmp_path / "snap", tmp_path / "runs" / "run"
    files = {"a/model.pt": MODEL, "b/model.pt": b"weights too"}
    make_snapshot(snap, files)
    (snap / "b" / "model.pt").write_bytes(b"weights 2!!")   # same size, another digest
    with pytest.raises(CogmapError, match="damaged"):
        snapshot.restore(snap, target)
    assert os.listdir(target.parent) == []   # no target, no half-filled folder beside it

    (snap / "b" / "model.pt").write_bytes(b"weights too")
    copy = safe_paths.copy_regular

    def disk_full(root, rel, dest, size=None):
        if rel == "b/model.pt":
            raise OSError(errno.ENOSPC, "No space left on device", str(dest))
        assert dest.parent.parent.parent == target.parent and dest.parent.parent.name.startswith(
            ".run.restoring-")   # filled beside the target, under a hidden name
        return copy(root, rel, dest, size)

    monkeypatch.setattr(snapshot, "copy_regular", disk_full)
    result = cli("restore", str(snap), str(target), cwd=tmp_path)
    assert_one_line_error(result, "no space left on the device")
    assert os.listdir(target.parent) == []

    monkeypatch.setattr(snapshot, "copy_regular", copy)
    snapshot.restore(snap, target)
    assert contents(target) == {**files, snapshot.HISTORY: (target / snapshot.HISTORY).read_bytes()}
    assert os.listdir(target.parent) == ["run"]   # (the lock beside it removed too)


@pytest.mark.parametrize("kind", ["file", "dangling link", "link to an empty folder", "used"])
def test_restore_refuses_a_target_that_is_not_a_new_or_empty_folder(tmp_path, kind):
    snap, target, elsewhere = tmp_path / "snap", tmp_path / "run", tmp_path / "elsewhere"
    make_snapshot(snap)
    if kind == "file":
        target.write_text("a user's notes")
    elif kind == "dangling link":
        target.symlink_to(elsewhere)
    elif kind == "link to an empty folder":
        elsewhere.mkdir()
        target.symlink_to(elsewhere)
    else:
        target.mkdir()
        (target / "notes.txt").write_text("a user's notes")
    before = contents(tmp_path)
    result = cli("restore", "snap", "run", cwd=tmp_path)
    expect = {"file": "is a file", "used": "is not empty"}.get(kind, "is a symbolic link")
    assert_one_line_error(result, expect)
    assert contents(tmp_path) == before
    assert target.is_symlink() == ("link" in kind)
    assert not elsewhere.exists() or os.listdir(elsewhere) == []


def test_a_second_restore_into_the_same_target_is_refused(tmp_path):
    snap, target = tmp_path / "snap", tmp_path / "run"
    make_snapshot(snap)
    with snapshot.holding_target(target):   # a restore into it under way
        with pytest.raises(CogmapError, match="another cogmap-snapshot is writing"):
            snapshot.restore(snap, target)
        assert not target.exists()
    snapshot.restore(snap, target)
    assert (target / "pretrain" / "model.pt").read_bytes() == MODEL


def test_a_restore_that_opened_the_lock_as_another_finished_is_refused(tmp_path, monkeypatch):
    """The holder removes the lock file when it is done: one that opened the old file just
    before gets its lock, but the name now belongs to another's file, so it holds nothing."""
    make_snapshot(tmp_path / "snap")
    open_lock = snapshot._open_lock

    def opened_as_another_finished(path):
        fd = open_lock(path)
        path.unlink()    # the holder, done
        path.touch()     # a third restore's lock, under the same name
        return fd

    monkeypatch.setattr(snapshot, "_open_lock", opened_as_another_finished)
    with pytest.raises(CogmapError, match="another cogmap-snapshot is writing"):
        snapshot.restore(tmp_path / "snap", tmp_path / "run")
    assert not (tmp_path / "run").exists()


# ---- the resume command -------------------------------------------------------------------

def test_the_resume_command_is_quoted_for_the_shell(tmp_path):
    snap = tmp_path / "snap"
    make_snapshot(snap, resume_overrides=["seed=0", "tag=a;touch overridden"])
    result = cli("restore", "snap", "$(touch x)", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "$(touch x)" / "pretrain" / "model.pt").read_bytes() == MODEL
    command = result.stdout.splitlines()[-1].strip()
    # the shell reads the words restore meant, and runs nothing of theirs
    printed = command.removeprefix("cogmap-pipeline")
    words = subprocess.run(["sh", "-c", f"printf '%s\\n' {printed}"], cwd=tmp_path,
                           capture_output=True, text=True, check=True).stdout
    assert words.splitlines() == ["seed=0", "tag=a;touch overridden", "hydra.run.dir=$(touch x)"]
    assert not (tmp_path / "x").exists() and not (tmp_path / "overridden").exists()
    assert shlex.split(command)[0] == "cogmap-pipeline"


@pytest.mark.parametrize("override", ["hydra.run.dir=/home/someone/thesis", "++hydra.run.dir=/x",
                                      "hydra/launcher=joblib", "seed=0\nrm -rf ~", "seed=0\x00"])
def test_a_manifest_override_that_reaches_hydra_or_breaks_the_line_is_refused(tmp_path,
                                                                              override):
    make_snapshot(tmp_path / "snap", resume_overrides=["seed=0", override])
    assert_one_line_error(cli("restore", "snap", "run", cwd=tmp_path), "refused")
    assert not (tmp_path / "run").exists()


def test_a_refusal_naming_a_path_with_a_line_break_is_still_one_line(tmp_path):
    make_snapshot(tmp_path / "snap")
    (tmp_path / "two\nlines").mkdir()
    (tmp_path / "two\nlines" / "notes.txt").write_text("a user's notes")
    assert_one_line_error(cli("restore", "snap", "two\nlines", cwd=tmp_path), "is not empty")


# ---- save: only the run's own files, replacing only a snapshot ----------------------------

def test_a_run_saves_and_restores_without_training(tmp_path):
    run = make_run(tmp_path / "run")
    result = cli("save", "run", "snap", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    manifest = json.loads((tmp_path / "snap" / snapshot.MANIFEST).read_text())
    assert manifest["format"] == snapshot.FORMAT and manifest["resume_overrides"] == ["seed=0",
                                                                                      "threads=1"]
    assert manifest["stages"] == {"pretrain": "finished", "map": "not started"}
    snapshot.restore(tmp_path / "snap", tmp_path / "again")
    assert contents(tmp_path / "again") == {**contents(run), snapshot.HISTORY: (
        tmp_path / "again" / snapshot.HISTORY).read_bytes()}


@pytest.mark.parametrize("link", ["summary.json", "pretrain/model.pt", "pretrain"])
def test_save_never_packs_what_a_link_in_the_run_points_to(tmp_path, link):
    run = make_run(tmp_path / "run")
    secret = tmp_path / "home" / "secret"
    secret.parent.mkdir()
    secret.write_text("private key")
    if link == "pretrain":
        for f in (run / "pretrain").iterdir():
            (secret.parent / f.name).write_text("private key")
            f.unlink()
        (run / "pretrain").rmdir()
        (run / "pretrain").symlink_to(secret.parent)
    else:
        (run / link).unlink()
        (run / link).symlink_to(secret)
    start = time.monotonic()
    assert_one_line_error(cli("save", "run", "snap", cwd=tmp_path), "symbolic link")
    assert time.monotonic() - start < 1   # refused at once, not retried as a run that changes
    assert sorted(os.listdir(tmp_path)) == ["home", "run"]


@pytest.mark.parametrize("where", ["the run", "inside", "around"])
def test_save_refuses_a_destination_inside_or_around_the_run(tmp_path, where):
    run = make_run(tmp_path / "runs" / "run")
    dest = {"the run": run, "inside": run / "snap", "around": tmp_path / "runs"}[where]
    before = contents(tmp_path)
    with pytest.raises(CogmapError, match="inside it or around it"):
        snapshot.save(run, dest)
    assert contents(tmp_path) == before and not (run / "snap").exists()


def test_save_replaces_only_a_folder_that_holds_a_snapshot_and_nothing_else(tmp_path):
    run = make_run(tmp_path / "run")
    snap = tmp_path / "snap"
    snapshot.save(run, snap)
    first = contents(snap)
    (snap / "notes.txt").write_text("a user's notes")   # now more than a snapshot
    with pytest.raises(CogmapError, match="not a cogmap snapshot"):
        snapshot.save(run, snap)
    assert contents(snap) == {**first, "notes.txt": b"a user's notes"}

    (snap / "notes.txt").unlink()
    (snap / "pretrain" / "model.pt").unlink()   # less than it lists
    with pytest.raises(CogmapError, match="not a cogmap snapshot"):
        snapshot.save(run, snap)

    other = tmp_path / "package"   # a manifest.json of some other tool's, with its files
    other.mkdir()
    (other / "manifest.json").write_text('{"name": "thesis", "files": {"a.txt": {}}}')
    (other / "a.txt").write_text("chapter one")
    with pytest.raises(CogmapError, match="not a cogmap snapshot"):
        snapshot.save(run, other)
    assert (other / "a.txt").read_text() == "chapter one"


def test_a_snapshot_is_replaced_whole_or_not_at_all(tmp_path, monkeypatch):
    run = make_run(tmp_path / "run")
    snap = tmp_path / "snap"
    snapshot.save(run, snap)
    first = contents(snap)
    (run / "pretrain" / "model.pt").write_text("better weights")
    rename = os.rename

    def fails_into_place(src, dst):
        if Path(dst) == snap and Path(src).name.startswith(".snap.saving-"):
            raise OSError(errno.EIO, "Input/output error", str(dst))
        rename(src, dst)

    monkeypatch.setattr(snapshot.os, "rename", fails_into_place)
    assert_one_line_error(cli("save", "run", "snap", cwd=tmp_path), "not saved")
    assert contents(snap) == first and sorted(os.listdir(tmp_path)) == ["run", "snap"]
    monkeypatch.setattr(snapshot.os, "rename", rename)

    copy_run = snapshot.copy_run

    def user_writes_meanwhile(run_dir, tmp):
        (snap / "notes.txt").write_text("a user's notes")
        return copy_run(run_dir, tmp)

    monkeypatch.setattr(snapshot, "copy_run", user_writes_meanwhile)
    with pytest.raises(CogmapError, match="changed while the snapshot was saved"):
        snapshot.save(run, snap)
    assert contents(snap) == {**first, "notes.txt": b"a user's notes"}
    assert sorted(os.listdir(tmp_path)) == ["run", "snap"]
    monkeypatch.setattr(snapshot, "copy_run", copy_run)
    (snap / "notes.txt").unlink()

    snapshot.save(run, snap)
    assert (snap / "pretrain" / "model.pt").read_text() == "better weights"
    assert sorted(os.listdir(tmp_path)) == ["run", "snap"]


def test_save_refuses_a_run_whose_overrides_reach_hydra(tmp_path):
    run = make_run(tmp_path / "run")
    (run / ".hydra" / "overrides.yaml").write_text("- seed=0\n- hydra.job.chdir=true\n")
    assert_one_line_error(cli("save", "run", "snap", cwd=tmp_path), "refused")
    assert not (tmp_path / "snap").exists()


def test_save_refuses_a_stage_folder_outside_the_run(tmp_path):
    run = make_run(tmp_path / "run")
    (tmp_path / "secret").mkdir()
    for name in ("config.yaml", "metrics.json", "model.pt"):
        (tmp_path / "secret" / name).write_text("private")
    (run / "run_config.yaml").write_text("pipeline:\n- [../secret, pretrain, vision]\n")
    assert_one_line_error(cli("save", "run", "snap", cwd=tmp_path), "not a plain folder name")
    assert not (tmp_path / "snap").exists()
