"""What a trusted tool must never do: run code from a file it loads, delete or overwrite a file it
did not write, report one run's numbers under another run's config, start work on a config it
will refuse later, or keep a checkpoint that is not a number throughout."""
from __future__ import annotations

import errno
import json
import os
import shutil
import stat
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch

from cogmap.analysis.rundir import Run
from cogmap.commands.pipeline import main as pipeline_main
from cogmap.commands.report import OWNED, main as report_main, write_report
from cogmap.commands.train import main as train_main, run_stage
from cogmap.data.cache import CorruptCacheWarning, cache_key, cached
from cogmap.errors import CogmapError
from cogmap.runs.io import write_json
from cogmap.runs.lock import holding, serialised
from cogmap.runs.owned_files import MANIFEST, OwnedFiles
from tests.conftest import run_command, run_smoke_pipeline

ROOT = Path(__file__).resolve().parent.parent


class Payload:
    """Unpickling this runs a shell command that leaves a marker file."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def crafted_checkpoint(path: Path, marker: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"epoch": 0, "state_dict": {}, "loops": Payload(marker)}, path)
    return path


def one_line(stderr: str) -> str:
    """The one error line (Lightning may log its own lines before it), and no traceback."""
    assert "Traceback" not in stderr, stderr
    lines = [line for line in stderr.splitlines() if line.startswith("cogmap")]
    assert len(lines) == 1 and "error: " in lines[0], stderr
    return lines[0]


COMMANDS = {"cogmap.commands.train": train_main, "cogmap.commands.pipeline": pipeline_main,
            "cogmap.commands.report": report_main}


def cli(*args: str, cwd: Path, module: str = "cogmap.commands.train",
        fresh: bool = False) -> subprocess.CompletedProcess:
    """The command `python -m module args` as a user runs it: in this process, or in a fresh
    interpreter (`fresh`: what a shell shows, any library's warnings on stderr included)."""
    if not fresh:
        return run_command(COMMANDS[module], *args, cwd=cwd)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", module, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


# --- no file is ever unpickled -------------------------------------------------------------------

def test_crafted_ckpt_path_is_refused_without_running_it(tmp_path, data_dir):
    marker = tmp_path / "payload-ran"
    ckpt = crafted_checkpoint(tmp_path / "evil.ckpt", marker)
    result = cli("experiment=smoke", "threads=1", f"paths.data_dir={data_dir}",
                 f"hydra.run.dir={tmp_path / 'run'}", f"ckpt_path={ckpt}", cwd=tmp_path)
    assert result.returncode == 2
    assert "holds more than plain data" in one_line(result.stderr)
    assert not marker.exists()


def test_crafted_last_ckpt_in_the_run_directory_is_refused(make_cfg, tmp_path):
    marker = tmp_path / "payload-ran"
    stage_dir = tmp_path / "run"
    crafted_checkpoint(stage_dir / "checkpoints" / "last.ckpt", marker)
    with pytest.raises(CogmapError, match="last.ckpt holds more than plain data"):
        run_stage(make_cfg(stage_dir=stage_dir))
    assert not marker.exists()


def test_crafted_init_from_is_refused(make_cfg, tmp_path):
    marker = tmp_path / "payload-ran"
    model = crafted_checkpoint(tmp_path / "model.pt", marker)
    with pytest.raises(CogmapError, match="not a readable checkpoint"):
        run_stage(make_cfg("stage=extend", f"init_from={model}", stage_dir=tmp_path / "e"))
    assert not marker.exists()


def test_no_loader_in_the_package_may_unpickle():
    for path in (ROOT / "cogmap").rglob("*.py"):
        text = path.read_text()
        assert "weights_only=False" not in text, path
        assert "allow_pickle=True" not in text, path
        for line in text.splitlines():
            if "torch.load(" in line:
                assert "weights_only=True" in line, (path, line)


# --- cogmap deletes and replaces only what it wrote ------------------------------------------------

@pytest.fixture
def run_copy(smoke_pipeline, tmp_path) -> Path:
    run = tmp_path / "run"
    shutil.copytree(smoke_pipeline, run)
    return run


def users_files(root: Path) -> dict[Path, bytes]:
    files = {root / "figures" / "my_plot.png": b"mine", root / "tb_report" / "notes.txt": b"n",
             root / "figures" / "sub" / "deep.txt": b"deep", root / "thesis.tex": b"tex"}
    for path, data in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    return files


def test_report_keeps_the_users_files_in_its_folders(run_copy):
    files = users_files(run_copy)
    write_report(run_copy)  # over the pipeline's own report: a rewrite replaces its files only
    assert {p: p.read_bytes() for p in files} == files
    assert (run_copy / "figures" / "fig4_ica_modalities.png").is_file()
    assert any((run_copy / "tb_report").glob("events.out.tfevents.*"))


def test_report_removes_its_own_stale_files(run_copy):
    stale = run_copy / "figures" / "fig11_navigation.png"  # the pipeline's report drew it
    assert stale.is_file()
    shutil.rmtree(run_copy / "navigate")
    write_report(run_copy)
    assert not stale.exists()  # navigation not run: its old figure goes


def test_report_refuses_to_overwrite_a_file_it_did_not_write(smoke_pipeline, tmp_path):
    thesis = tmp_path / "thesis"
    shutil.copytree(smoke_pipeline, thesis / "seed0")
    users = users_files(thesis)
    (thesis / "report.md").write_text("my own report")
    with pytest.raises(CogmapError, match="report.md exists and was not written by cogmap"):
        write_report(thesis)  # the thesis folder holds a run below it: reported as a sweep
    assert (thesis / "report.md").read_text() == "my own report"
    assert {p: p.read_bytes() for p in users} == users
    assert not (thesis / "figures" / "fig4_ica_modalities.png").exists()  # nothing half-written


def test_report_through_a_hand_edited_list_keeps_a_linked_folders_files(run_copy, tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("notes")
    (run_copy / "figures" / "link").symlink_to(mine)
    listed = json.loads((run_copy / MANIFEST).read_text())
    listed["files"] += ["figures/link/notes.txt", "pretrain/model.pt"]
    (run_copy / MANIFEST).write_text(json.dumps(listed))
    for _ in range(2):   # and the list it leaves takes the next report too
        result = cli(str(run_copy), cwd=tmp_path, module="cogmap.commands.report")
        assert result.returncode == 0, result.stderr
    assert (mine / "notes.txt").read_text() == "notes" and (run_copy / "figures" / "link").is_symlink()
    assert (run_copy / "pretrain" / "model.pt").is_file()


def without_report(run: Path) -> Path:
    """The run as the pipeline leaves it with report=false."""
    for name in ("figures", "tb_report"):
        shutil.rmtree(run / name)
    for name in ("report.md", "analysis.json", MANIFEST):
        (run / name).unlink()
    return run


@pytest.mark.parametrize("where", ["figures", "tensorboard"])
def test_an_interrupted_report_is_finished_by_the_next_run(run_copy, data_dir, monkeypatch,
                                                           where):
    import cogmap.commands.report as report
    without_report(run_copy)
    real_save, real_log = report.save_figure, report.log_report
    saved = []

    def save_then_stop(path, fig, **kwargs):
        if len(saved) == 2:
            raise KeyboardInterrupt  # Ctrl-C, SIGTERM or a full disk, mid-report
        saved.append(path)
        real_save(path, fig, **kwargs)

    def log_then_stop(scratch, *args):
        real_log(scratch, *args)
        raise KeyboardInterrupt

    if where == "figures":
        monkeypatch.setattr(report, "save_figure", save_then_stop)
    else:
        monkeypatch.setattr(report, "log_report", log_then_stop)
    with pytest.raises(KeyboardInterrupt):
        write_report(run_copy)
    monkeypatch.undo()
    if where == "figures":
        assert len(saved) == 2 and all(p.is_file() for p in saved)
        write_report(run_copy)
    else:
        killed = run_copy / ".cogmap-tb-k1ll3d"   # what a report killed mid-way leaves
        killed.mkdir()
        (killed / "events.out.tfevents.1").write_bytes(b"half")
        run_smoke_pipeline(run_copy, data_dir)   # the pipeline again: its stages done, the report
        assert not list(run_copy.glob(".cogmap-tb-*"))
    assert (run_copy / "figures" / "fig4_ica_modalities.png").is_file()
    assert any((run_copy / "tb_report").glob("events.out.tfevents.*"))


def test_two_reports_at_once_are_written_one_after_the_other(run_copy, monkeypatch):
    import threading

    import cogmap.commands.report as report
    before = (run_copy / "report.md").stat().st_mtime_ns
    outcome, reading = {}, threading.Event()
    real_open = report.open_dir
    monkeypatch.setattr(report, "open_dir", lambda path: (reading.set(), real_open(path))[1])

    def second():
        try:
            outcome["report"] = write_report(run_copy)
        except BaseException as err:  # (a thread's exception would be lost)
            outcome["error"] = err

    with serialised(run_copy):   # as a report being written in another process holds it
        thread = threading.Thread(target=second)
        thread.start()
        assert not reading.wait(1.5)   # the second waits before it reads anything
    thread.join(300)
    assert "error" not in outcome and outcome["report"] == run_copy / "report.md"
    assert (run_copy / "report.md").stat().st_mtime_ns > before


@pytest.mark.slow
def test_pipeline_on_an_existing_directory_keeps_the_users_files(run_copy, data_dir):
    files = users_files(run_copy)
    (run_copy / "pretrain" / "my_notes.txt").write_text("notes")
    run_smoke_pipeline(run_copy, data_dir)
    assert {p: p.read_bytes() for p in files} == files
    assert (run_copy / "pretrain" / "my_notes.txt").read_text() == "notes"


def owned_root(tmp_path: Path, listed: list[str]) -> Path:
    """A folder whose ownership list, as a user or a damaged disk might leave it, names
    `listed`."""
    root = tmp_path / "root"
    root.mkdir()
    (root / MANIFEST).write_text(json.dumps({"written_by": "cogmap", "files": listed}))
    return root


def test_a_listed_path_through_a_link_is_never_deleted(tmp_path):
    mine = tmp_path / "mine"          # the user's folder, outside the run
    mine.mkdir()
    (mine / "notes.txt").write_text("notes")
    (mine / "plot.png").write_text("plot")
    root = owned_root(tmp_path, ["figures/linked/notes.txt", "figures/plot.png",
                                 "tb_report/notes.txt", "figures/real/gone.png"])
    (root / "figures" / "real").mkdir(parents=True)
    (root / "figures" / "real" / "gone.png").write_text("cogmap's")
    (root / "figures" / "linked").symlink_to(mine)
    (root / "figures" / "plot.png").symlink_to(mine / "plot.png")
    (root / "tb_report").symlink_to(mine)
    OwnedFiles(root, OWNED).commit()   # a report that writes none of them now
    assert (mine / "notes.txt").read_text() == "notes" and (mine / "plot.png").read_text() == "plot"
    assert (root / "figures" / "linked").is_symlink() and (root / "tb_report").is_symlink()
    assert (root / "figures" / "plot.png").is_symlink()
    assert not (root / "figures" / "real").exists()   # cogmap's own file and its empty folder go
    assert json.loads((root / MANIFEST).read_text())["files"] == []
    OwnedFiles(root, OWNED).commit()   # and the next report reads the list it left


def test_a_link_whose_target_empties_is_not_removed_as_a_folder(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "x.png").write_text("mine")   # its only file: deleting it would empty the folder
    root = owned_root(tmp_path, ["figures/link/x.png"])
    (root / "figures").mkdir()
    (root / "figures" / "link").symlink_to(mine)
    OwnedFiles(root, OWNED).commit()   # no NotADirectoryError from removing the link as a folder
    assert (root / "figures" / "link").is_symlink() and (mine / "x.png").read_text() == "mine"
    assert json.loads((root / MANIFEST).read_text())["files"] == []


@pytest.mark.parametrize("listed", ["thesis.tex", "pretrain/model.pt", "../outside.txt",
                                    "/etc/hostname", "figures/../thesis.tex", ".", ""])
def test_a_hand_edited_list_cannot_widen_what_is_deleted(tmp_path, listed):
    (tmp_path / "outside.txt").write_text("mine")
    root = owned_root(tmp_path, [listed])
    (root / "thesis.tex").write_text("tex")
    (root / "pretrain").mkdir()
    (root / "pretrain" / "model.pt").write_text("weights")
    OwnedFiles(root, OWNED).commit()
    assert (root / "thesis.tex").read_text() == "tex"
    assert (root / "pretrain" / "model.pt").read_text() == "weights"
    assert (tmp_path / "outside.txt").read_text() == "mine"


def test_nothing_is_written_through_a_link(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "fig4.png").write_text("mine")
    root = owned_root(tmp_path, ["figures/fig4.png", "tb_report/fig4.png"])
    (root / "figures").symlink_to(mine)
    (root / "tb_report").mkdir()
    (root / "tb_report" / "fig4.png").symlink_to(mine / "fig4.png")
    owned = OwnedFiles(root, OWNED)
    with pytest.raises(CogmapError, match=r"root/figures is a symbolic link; cogmap writes only"):
        owned.claim("figures/fig4.png")
    with pytest.raises(CogmapError, match=r"fig4.png is not a file cogmap wrote \(a link"):
        owned.claim("tb_report/fig4.png")
    assert (mine / "fig4.png").read_text() == "mine"


def test_an_interrupted_write_leaves_only_listed_files(tmp_path):
    root = owned_root(tmp_path, [])
    first = OwnedFiles(root, OWNED)
    paths = [first.claim(p) for p in ("report.md", "figures/a.png", "figures/b.png")]
    first.record()
    paths[1].write_text("half")   # ... and the process is killed here, before commit
    again = OwnedFiles(root, OWNED)   # the next report: cogmap's half file is its own
    again.claim("report.md").write_text("done")
    again.claim("figures/a.png").write_text("whole")
    again.record()
    again.commit()
    assert json.loads((root / MANIFEST).read_text())["files"] == ["figures/a.png", "report.md"]
    assert (root / "figures" / "a.png").read_text() == "whole"


# --- a run directory belongs to one config ---------------------------------------------------------

@pytest.mark.slow
def test_pipeline_refuses_a_directory_of_another_config(run_copy, data_dir):
    before = (run_copy / "summary.json").read_text()
    with pytest.raises(CogmapError, match=r"holds a run of another config: seed is 0 there and 5"):
        run_smoke_pipeline(run_copy, data_dir, "seed=5")
    assert (run_copy / "summary.json").read_text() == before
    assert Run(run_copy).seed == 0
    # what does not change results may (nor does report=false)
    run_smoke_pipeline(run_copy, data_dir, "threads=1", "report=false")


def test_stage_refuses_a_directory_of_another_config(make_cfg, tmp_path):
    run_stage(make_cfg(stage_dir=tmp_path / "s"))
    with pytest.raises(CogmapError, match="stage.module.prob_mask is 0.99 there and 0.5 now"):
        run_stage(make_cfg("stage.module.prob_mask=0.5", stage_dir=tmp_path / "s"))
    # a part that only a later stage uses is not the pretrained stage's result: it is reused
    other = "model/motion_generator=state_displacement"
    assert run_stage(make_cfg(other, stage_dir=tmp_path / "s")) == run_stage(
        make_cfg(stage_dir=tmp_path / "s"))


def test_a_second_job_in_a_busy_stage_directory_is_refused(make_cfg, tmp_path):
    stage_dir = tmp_path / "s"
    with holding(stage_dir):  # as a job that is still running would
        with pytest.raises(CogmapError, match=r"another cogmap job is running in .*/s;"):
            run_stage(make_cfg(stage_dir=stage_dir))
    assert not (stage_dir / "config.yaml").exists() and not (stage_dir / "metrics.json").exists()
    run_stage(make_cfg(stage_dir=stage_dir))  # once it has finished, the directory is free
    assert (stage_dir / "metrics.json").exists()


# A pipeline refuses these as it plans its stages, as it would with every modality: vision and
# the map alone, so that it plans three stages, not five.
PLANNED = ("modalities=[vision,map]",)


def test_a_second_pipeline_in_a_busy_run_directory_is_refused(tmp_path, data_dir):
    run = tmp_path / "run"
    with holding(run):
        with pytest.raises(CogmapError, match="another cogmap job is running"):
            run_smoke_pipeline(run, data_dir, *PLANNED)
    assert not (run / "run_config.yaml").exists() and not (run / "pretrain").exists()


# --- every user mistake is refused before any work, in one line -----------------------------------


@pytest.mark.parametrize("override, key", [
    ("schedule.navigate.epochs=-1", "schedule.navigate.epochs"),   # the last stage's
    ("schedule.map.lr=nan", "schedule.map.lr"),
    ("schedule.pretrain.lr=inf", "schedule.pretrain.lr"),
    ("schedule.pretrain.lr=10", "schedule.pretrain.lr"),
    ("trainer.log_every_n_steps=0", "trainer.log_every_n_steps"),
    ("trainer.precision=12", "trainer.precision"),
    ("trainer.limit_val_batches=1.5", "trainer.limit_val_batches"),
    ("report=maybe", "report"),
], ids=lambda v: v if "=" in v else "")
def test_pipeline_refuses_a_bad_value_before_the_first_stage(tmp_path, data_dir, override, key):
    run = tmp_path / "run"
    with pytest.raises(CogmapError, match=key.replace(".", r"\.")):
        run_smoke_pipeline(run, data_dir, override, *PLANNED)
    assert not (run / "pretrain").exists()


def test_nan_and_infinity_are_refused_through_the_entry_point(tmp_path, data_dir):
    for bad in ("stage.module.prob_mask=nan", "schedule.pretrain.lr=inf"):
        result = cli("experiment=smoke", f"paths.data_dir={data_dir}",
                     f"hydra.run.dir={tmp_path / 'run'}", bad, cwd=tmp_path)
        assert result.returncode == 2
        assert "must be a number" in one_line(result.stderr)
    assert not (tmp_path / "run" / "checkpoints").exists()


def test_an_override_one_stage_cannot_take_is_refused_before_any_work(tmp_path, data_dir):
    run = tmp_path / "run"
    with pytest.raises(CogmapError, match="stage=navigate: Could not override"):
        run_smoke_pipeline(run, data_dir, "stage.module.prob_mask=0.5", *PLANNED)
    assert not (run / "pretrain").exists()


@pytest.mark.slow
def test_unwritable_output_directory_is_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    result = cli("experiment=smoke", f"hydra.run.dir={blocker / 'run'}", cwd=tmp_path,
                 module="cogmap.commands.pipeline", fresh=True)
    assert result.returncode == 2
    assert "is not a writable directory" in one_line(result.stderr)


@pytest.mark.parametrize("module", ["cogmap.commands.train", "cogmap.commands.pipeline"])
@pytest.mark.parametrize("out, said", [("/proc/cogmap-run", "a run does not write into /proc"),
                                       ("a-file/run", "cannot make it")])
def test_an_output_directory_that_cannot_be_made_is_one_line(tmp_path, module, out, said):
    (tmp_path / "a-file").write_text("")
    target = out if out.startswith("/") else tmp_path / out
    result = cli("experiment=smoke", "threads=1", f"hydra.run.dir={target}", cwd=tmp_path,
                 module=module)
    assert result.returncode == 2
    assert f"hydra.run.dir={target}: {said}" in one_line(result.stderr)


def test_a_report_folder_that_is_a_file_is_one_line(tmp_path):
    root = owned_root(tmp_path, [])
    (root / "figures").write_text("my notes")
    with pytest.raises(CogmapError, match=r"root/figures is not a folder, so cogmap cannot "
                                          r"write figures/a.png there"):
        OwnedFiles(root, OWNED).claim("figures/a.png")


@pytest.mark.parametrize("damage", ["metrics", "states"])
def test_report_on_a_corrupt_run_file_is_one_line(run_copy, tmp_path, damage):
    target = run_copy / "map" / ("metrics.json" if damage == "metrics" else "states.npz")
    target.write_bytes(target.read_bytes()[: len(target.read_bytes()) // 2])
    result = cli(str(run_copy), cwd=tmp_path, module="cogmap.commands.report")
    assert result.returncode == 2
    line = one_line(result.stderr)
    assert str(target) in line and "is corrupt" in line


# --- divergence is caught, and what is kept is good -------------------------------------------------

def poison_after(monkeypatch, calls: int):
    """The vision encoder's first batch-norm buffer turns to infinity after `calls` training
    steps (after their optimizer steps), while the losses those steps report stay finite."""
    from cogmap.stages.base import Stage
    real = Stage.on_train_batch_end
    seen = {"n": 0}

    def hook(self, outputs, batch, batch_idx):
        seen["n"] += 1
        if seen["n"] > calls:
            buffer = next(b for n, b in self.net.named_buffers() if "running_var" in n)
            buffer.fill_(float("inf"))
        return real(self, outputs, batch, batch_idx)

    monkeypatch.setattr(Stage, "on_train_batch_end", hook)


def test_non_finite_buffer_stops_the_run_and_the_kept_checkpoint_is_finite(
        make_cfg, tmp_path, monkeypatch):
    poison_after(monkeypatch, 5)
    stage_dir = tmp_path / "diverged"
    with pytest.raises(FloatingPointError,
                       match=r"non-finite values in encoders\.vision\.\S*running_var after step "
                             r"\d+ .*is finite and kept"):
        run_stage(make_cfg("schedule.pretrain.epochs=5", stage_dir=stage_dir))
    last = torch.load(stage_dir / "checkpoints" / "last.ckpt", weights_only=True)
    assert all(torch.isfinite(t).all() for t in last["state_dict"].values()
               if t.is_floating_point())
    assert not (stage_dir / "metrics.json").exists()


def test_divergence_before_any_checkpoint_says_so(make_cfg, tmp_path, monkeypatch):
    poison_after(monkeypatch, 0)
    stage_dir = tmp_path / "diverged"
    with pytest.raises(FloatingPointError, match="no checkpoint had been saved yet"):
        run_stage(make_cfg(stage_dir=stage_dir))
    assert not (stage_dir / "checkpoints" / "last.ckpt").exists()


# --- the cache cleans up after itself ---------------------------------------------------------------

def test_cache_removes_what_a_killed_writer_left(tmp_path):
    entry = f"x-{cache_key({'k': 1})}"
    stale = tmp_path / f".{entry}.k1ll3d"
    stale.mkdir()
    (stale / "a.npy").write_bytes(b"half")
    cached(tmp_path, "x", {"k": 1}, lambda: {"a": np.arange(3)})
    assert not stale.exists()
    assert (tmp_path / entry).is_dir()


@pytest.mark.parametrize("manifest", [{}, {"arrays": {}}, {"arrays": []},
                                      {"spec": {}, "arrays": {"b": {"shape": [3]}}}])
def test_cache_manifest_that_parses_but_is_wrong_is_regenerated(tmp_path, manifest):
    gen = lambda: {"a": np.arange(3)}  # noqa: E731
    cached(tmp_path, "x", {"k": 1}, gen)
    (tmp_path / f"x-{cache_key({'k': 1})}" / "manifest.json").write_text(json.dumps(manifest))
    with pytest.warns(CorruptCacheWarning, match="does not describe"):
        again = cached(tmp_path, "x", {"k": 1}, gen)
    np.testing.assert_array_equal(again["a"], np.arange(3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cached(tmp_path, "x", {"k": 1}, gen)  # and it is whole again


@pytest.mark.parametrize("damage", ["a file", "a link to a folder", "a dangling link",
                                    "a folder of other files", "its array a folder",
                                    "its array a link", "its lock a folder", "its lock a link"])
def test_a_cache_entry_damaged_in_any_way_is_regenerated(tmp_path, damage):
    cache, mine = tmp_path / "cache", tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("notes")
    gen = lambda: {"a": np.arange(3)}  # noqa: E731
    cached(cache, "x", {"k": 1}, gen)
    entry = cache / f"x-{cache_key({'k': 1})}"
    lock = cache / f".{entry.name}.lock"
    if damage.startswith("its lock"):
        lock.unlink()
        lock.mkdir() if damage.endswith("folder") else lock.symlink_to(mine / "notes.txt")
    elif damage.startswith("its array"):
        (entry / "a.npy").unlink()
        (entry / "a.npy").mkdir() if damage.endswith("folder") else \
            (entry / "a.npy").symlink_to(mine / "notes.txt")
    else:
        shutil.rmtree(entry)
        if damage == "a file":
            entry.write_text("not an entry")
        elif damage == "a link to a folder":
            entry.symlink_to(mine)
        elif damage == "a dangling link":
            entry.symlink_to(tmp_path / "nowhere")
        else:
            entry.mkdir()
            (entry / "other.txt").write_text("x")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CorruptCacheWarning)
        again = cached(cache, "x", {"k": 1}, gen)
    np.testing.assert_array_equal(again["a"], np.arange(3))
    assert entry.is_dir() and not entry.is_symlink()
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    assert (mine / "notes.txt").read_text() == "notes"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cached(cache, "x", {"k": 1}, gen)  # and it is whole again


def test_a_data_cache_that_cannot_be_made_is_one_line(tmp_path):
    (tmp_path / "a-file").write_text("")
    with pytest.raises(CogmapError, match=r"paths.data_dir=.*a-file/data: cannot make the data "
                                          r"cache there \(Not a directory\)"):
        cached(tmp_path / "a-file" / "data", "x", {"k": 1}, lambda: {"a": np.arange(3)})


def test_atomic_writes_get_the_usual_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        write_json(tmp_path / "a.json", {"a": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644


def test_a_full_disk_leaves_the_previous_file_whole_and_says_what_it_needed(tmp_path,
                                                                            monkeypatch):
    import cogmap.runs.io
    path = tmp_path / "model.pt"
    cogmap.runs.io.save_torch(path, {"w": torch.zeros(10)})
    before = path.read_bytes()

    def full(_path, handle, data):
        handle.write(data[:100])
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(cogmap.runs.io, "_write_all", full)
    with pytest.raises(CogmapError, match=rf"no space left on the device for {path} \(it needs "
                                          rf"[\d.]+ MB, [\d.]+ \w+ free there\); free some space"):
        cogmap.runs.io.save_torch(path, {"w": torch.zeros(1_000_000)})
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["model.pt"]


def test_an_option_added_since_a_run_was_saved_keeps_the_run_while_it_is_off(tmp_path):
    from omegaconf import OmegaConf
    from cogmap.runs.identity import check_same_run
    saved = tmp_path / "config.yaml"
    saved.write_text(OmegaConf.to_yaml(OmegaConf.create({"seed": 0, "room": {"half_size": 10}})))
    for off in (None, [], {}, False):   # the new option off: the same run, it resumes
        check_same_run(saved, OmegaConf.create({"seed": 0, "room": {"half_size": 10, "walls": off}}),
                       "run")
    for on in ([[0, 1]], True, 0.0 + 1):   # the new option on: another run
        with pytest.raises(CogmapError, match="room.walls is '<unset>' there"):
            check_same_run(saved, OmegaConf.create(
                {"seed": 0, "room": {"half_size": 10, "walls": on}}), "run")


def test_an_option_added_at_its_class_default_keeps_the_run_and_any_other_value_does_not(tmp_path):
    from omegaconf import OmegaConf
    from cogmap.runs.identity import check_same_run
    saved = tmp_path / "config.yaml"
    target = "cogmap.stages.map.MapStage"
    saved.write_text(OmegaConf.to_yaml(OmegaConf.create(
        {"stage": {"module": {"_target_": target, "lr": 0.001}}})))
    # reference_prob_mask defaults to 0.99 in MapStage: a config that names 0.99 is the old run
    check_same_run(saved, OmegaConf.create({"stage": {"module": {
        "_target_": target, "lr": 0.001, "reference_prob_mask": 0.99}}}), "stage")
    with pytest.raises(CogmapError, match="reference_prob_mask is '<unset>' there and 0.5 now"):
        check_same_run(saved, OmegaConf.create({"stage": {"module": {
            "_target_": target, "lr": 0.001, "reference_prob_mask": 0.5}}}), "stage")
