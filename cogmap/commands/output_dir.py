"""Where a job may write: refused in one line before Hydra composes anything or writes its own
files there (.hydra/config.yaml, overrides.yaml), so that a refused job changes nothing."""
from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from pathlib import Path

import cogmap
from cogmap.config import CONF_DIR
from cogmap.errors import CogmapError
from cogmap.runs.lock import LOCK_FILE

# The machine's own folders: a run there would scatter its files among the system's.
SYSTEM_DIRS = ("/bin", "/boot", "/dev", "/etc", "/lib", "/lib32", "/lib64", "/proc", "/run",
               "/sbin", "/sys", "/usr", "/var/lib", "/var/log")


def given_dir(argv: list[str]) -> tuple[str, Path | None, bool]:
    """(the key, the directory the command line gives it or None, whether it is a multirun)."""
    multirun = any(a in ("-m", "--multirun") or a == "hydra.mode=MULTIRUN" for a in argv)
    key = "hydra.sweep.dir" if multirun else "hydra.run.dir"
    given = [a.partition("=")[2] for a in argv if a.lstrip("+").startswith(key + "=")]
    return key, Path(given[-1]) if given else None, multirun


def check_output_dir(argv: list[str]) -> None:
    """Refuse an output directory that cannot be made, that is a system folder or inside
    cogmap's installed package, or (a single run) that a running job holds; and a launcher
    asked for more parallel jobs than the machine has cores."""
    check_launcher_jobs(argv)
    key, given, multirun = given_dir(argv)
    target = given or Path("outputs")
    if "${" in str(target):
        return
    check_not_system_dir(key, target)
    check_can_make(key, target)
    if given is not None and not multirun:
        check_not_running(target)


def check_not_system_dir(key: str, target: Path) -> None:
    where = Path(os.path.realpath(target.absolute()))
    home = Path(os.path.realpath(Path.home()))
    package = [Path(os.path.realpath(p)) for p in (Path(cogmap.__file__).parent, CONF_DIR)]
    inside = lambda folder: where == folder or folder in where.parents
    if (where == Path("/") or where == home or any(inside(Path(d)) for d in SYSTEM_DIRS)
            or any(inside(p) for p in package)):
        raise CogmapError(f"{key}={target}: a run does not write into {where} (the root, a "
                          f"system folder, your home folder itself or cogmap's own package); "
                          f"choose a folder of its own with {key}=...")


def check_can_make(key: str, target: Path) -> None:
    existing = target.absolute()
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        raise CogmapError(f"{key}={target}: cannot make it, {existing} is not a writable "
                          f"directory; choose another with {key}=...")
    # Tried, not judged from permissions (which root passes everywhere, /proc included); what
    # the try made is removed again, since Hydra makes it itself.
    made = [p for p in [target.absolute(), *target.absolute().parents] if not p.exists()]
    try:
        target.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=target).close()
    except OSError as err:
        raise CogmapError(f"{key}={target}: cannot make it ({err.strerror}); choose another "
                          f"with {key}=...") from None
    finally:
        for path in made:  # deepest first
            with contextlib.suppress(OSError):
                path.rmdir()


def check_not_running(target: Path) -> None:
    """A job running in `target` holds its lock (cogmap.runs.lock): refuse before Hydra
    rewrites the run's .hydra files. The lock is only tried here, not kept: the job takes it
    again once Hydra has started it."""
    try:
        fd = os.open(target / LOCK_FILE, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError:
        return   # no lock file (no job has run there) or none that can be read: nothing held
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise CogmapError(f"another cogmap job is running in {target}; wait for it to finish, "
                          f"or give this one another directory (hydra.run.dir=...)") from None
    finally:
        os.close(fd)


def check_launcher_jobs(argv: list[str]) -> None:
    """hydra.launcher.n_jobs above the machine's cores would start that many processes, each
    training at once."""
    cores = os.cpu_count() or 1
    for arg in argv:
        key, _, value = arg.lstrip("+").partition("=")
        if key != "hydra.launcher.n_jobs":
            continue
        try:
            jobs = int(value)
        except ValueError:
            raise CogmapError(f"{arg}: n_jobs is a whole number (-1: one job per core)") from None
        if jobs > cores or jobs == 0 or jobs < -1:
            raise CogmapError(f"{arg}: this machine has {cores} cores; give n_jobs from 1 to "
                              f"{cores}, or -1 for one job per core")
