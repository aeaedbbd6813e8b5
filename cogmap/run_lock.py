"""One job at a time in a run or stage directory.

Two jobs started on the same directory would train into the same checkpoints and write each
other's metrics under one config: the second is refused while the first holds the directory.
The lock is the kernel's (flock), so a killed job leaves nothing held.
"""
from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path

from cogmap.errors import CogmapError

LOCK_FILE = ".cogmap.lock"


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
        handle = open(directory / LOCK_FILE, "a+")
    except OSError as err:
        raise CogmapError(f"cannot write to {directory} ({err.strerror}); choose another "
                          f"directory with hydra.run.dir=...") from None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CogmapError(f"another cogmap job is running in {directory}; wait for it to "
                              f"finish, or give this one another directory "
                              f"(hydra.run.dir=...)") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
