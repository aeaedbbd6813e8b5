"""One job at a time in a run or stage directory, and one report at a time in a run or sweep.

Two jobs started on the same directory would train into the same checkpoints and write each
other's metrics under one config: the second is refused while the first holds the directory.
The lock is the kernel's (flock), so a killed job leaves nothing held.
"""
from __future__ import annotations

import fcntl
import logging
import os
from contextlib import contextmanager
from pathlib import Path

from cogmap.errors import CogmapError

log = logging.getLogger("cogmap")

LOCK_FILE = ".cogmap.lock"
# A report's lock is its own: a pipeline writes its run's report while it holds the run's lock.
REPORT_LOCK = ".cogmap-report.lock"


def _open_lock(path: Path) -> int:
    """The lock file's descriptor, never through a link: a link there would make the lock
    create or open a file wherever it points."""
    return os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)


def _launched_by_ddp() -> bool:
    """DDP's further processes re-run the command under the first one's hold."""
    return any(int(os.environ.get(k, "0") or 0) for k in ("LOCAL_RANK", "NODE_RANK"))


@contextmanager
def holding(directory: Path):
    """Hold `directory` (made if missing) for the with-block, or refuse at once in one line."""
    if _launched_by_ddp():
        yield
        return
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd = _open_lock(directory / LOCK_FILE)
    except OSError as err:
        raise CogmapError(f"cannot write to {directory} ({err.strerror}); choose another "
                          f"directory with hydra.run.dir=...") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CogmapError(f"another cogmap job is running in {directory}; wait for it to "
                              f"finish, or give this one another directory "
                              f"(hydra.run.dir=...)") from None
        yield
    finally:
        os.close(fd)  # (and with it the lock)


@contextmanager
def serialised(directory: Path, name: str = REPORT_LOCK):
    """Hold `directory`'s lock `name` for the with-block, waiting while another process holds
    it: two reports on one directory write one after the other, and neither loses a file."""
    try:
        fd = _open_lock(directory / name)
    except OSError as err:
        raise CogmapError(f"cannot write to {directory} ({err.strerror}): copy the run "
                          f"somewhere writable") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            log.warning("another report is being written in %s; waiting for it", directory)
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)
