"""A refused job changes nothing: a second command on a running run's folder leaves every file
of it as it was (Hydra's own included), and a run folder that is the root, a system folder or
inside cogmap's package, or more parallel jobs than cores, is refused in one line before Hydra
composes anything."""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

import cogmap
from cogmap.commands.output_dir import check_output_dir
from cogmap.commands.pipeline import main as pipeline_main
from cogmap.commands.train import main as train_main
from cogmap.errors import CogmapError
from cogmap.runs.lock import holding
from tests.conftest import run_command


def contents(folder: Path) -> dict[str, tuple[str, int]]:
    """Every file under `folder`: its digest and modification time."""
    return {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest(),
                                         p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def one_error(result) -> str:
    lines = [line for line in result.stderr.splitlines() if line.startswith("cogmap")]
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    return lines[0]


@pytest.mark.parametrize("main", [pipeline_main, train_main], ids=["pipeline", "train"])
def test_a_second_job_on_a_running_run_leaves_every_file_of_it_untouched(tmp_path, data_dir,
                                                                         main):
    run = tmp_path / "run"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "config.yaml").write_text("seed: 0\n")
    (run / ".hydra" / "overrides.yaml").write_text("- seed=0\n")
    (run / "run_config.yaml").write_text("seed: 0\n")
    with holding(run):   # as the running job holds it
        before = contents(run)
        result = run_command(main, "experiment=smoke", "seed=5", "threads=1",
                             f"paths.data_dir={data_dir}", f"hydra.run.dir={run}", cwd=tmp_path)
        assert "another cogmap job is running in" in one_error(result)
        assert contents(run) == before


def test_a_finished_run_is_not_refused_by_its_lock_file(tmp_path):
    run = tmp_path / "run"
    with holding(run):
        pass
    assert (run / ".cogmap.lock").exists()
    check_output_dir([f"hydra.run.dir={run}"])   # the lock file stays; nobody holds it


@pytest.mark.parametrize("folder", ["/", "/etc", "/usr/local/runs", "/proc/self",
                                    "~", "PACKAGE", "PACKAGE/stages/run", "CONF/run"])
def test_the_root_a_system_folder_home_or_the_package_is_refused(folder, tmp_path):
    package = Path(cogmap.__file__).parent
    folder = (folder.replace("PACKAGE", str(package))
              .replace("CONF", str(package.parent / "conf"))
              .replace("~", str(Path.home())))
    with pytest.raises(CogmapError, match=r"a run does not write into .*; choose a folder"):
        check_output_dir([f"hydra.run.dir={folder}"])
    with pytest.raises(CogmapError, match="a run does not write into"):
        check_output_dir(["-m", f"hydra.sweep.dir={folder}"])


def test_a_folder_of_its_own_is_accepted(tmp_path):
    check_output_dir([f"hydra.run.dir={tmp_path / 'runs' / 'a'}"])
    assert not (tmp_path / "runs").exists()   # the try made it and removed it again


def test_a_system_folder_is_refused_in_one_line_from_the_command(tmp_path):
    result = run_command(pipeline_main, "experiment=smoke", "hydra.run.dir=/", cwd=tmp_path)
    assert one_error(result).startswith("cogmap: error: hydra.run.dir=/: a run does not write")


@pytest.mark.parametrize("jobs", ["100", "0", "-2", "many"])
def test_more_launcher_jobs_than_cores_is_refused_in_one_line(tmp_path, jobs):
    result = run_command(pipeline_main, "-m", "hydra/launcher=joblib",
                         f"hydra.launcher.n_jobs={jobs}", "experiment=smoke", "seed=0,1",
                         f"hydra.sweep.dir={tmp_path / 'sweep'}", cwd=tmp_path)
    assert f"hydra.launcher.n_jobs={jobs}: " in one_error(result)
    assert not (tmp_path / "sweep").exists()


def test_launcher_jobs_up_to_the_cores_are_accepted():
    for jobs in ("-1", "1", str(os.cpu_count())):
        check_output_dir([f"hydra.launcher.n_jobs={jobs}"])
