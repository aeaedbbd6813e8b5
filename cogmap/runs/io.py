"""Small atomic writers: a crash mid-write, or a full disk, never leaves a half file where a
finished one belongs. Each file is written whole beside its place and renamed into it; a write
that runs out of space leaves the file as it was and says, in one line, what it needed."""
from __future__ import annotations

import errno
import io
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import torch

from cogmap.errors import CogmapError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def size_text(n: float) -> str:
    for unit in ("bytes", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    raise AssertionError


def disk_full(path: Path, needed: int | None) -> CogmapError:
    """The one line of a write that found no space left on its device."""
    try:
        free = f", {size_text(shutil.disk_usage(path.parent).free)} free there"
    except OSError:
        free = ""
    need = f"it needs {size_text(needed)}{free}" if needed is not None else free.lstrip(", ")
    return CogmapError(f"no space left on the device for {path} ({need}); free some space and "
                       f"run the same command again: it goes on from where it stopped")


def is_disk_full(err: BaseException) -> bool:
    return isinstance(err, OSError) and err.errno in (errno.ENOSPC, errno.EDQUOT)


def _write_all(path: Path, handle, data: bytes) -> None:
    """Write `data` for `path` to `handle` (its temporary file)."""
    handle.write(data)


def write_bytes(path: str | Path, data: bytes) -> None:
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's file is private; give it the usual mode
        with os.fdopen(fd, "wb") as handle:
            _write_all(path, handle, data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        if is_disk_full(err):
            raise disk_full(path, len(data)) from None
        raise


def write_json(path: str | Path, obj) -> None:
    write_bytes(path, json.dumps(obj, indent=2).encode())


def write_text(path: str | Path, text: str) -> None:
    write_bytes(path, text.encode())


def save_torch(path: str | Path, obj) -> None:
    buffer = io.BytesIO()  # serialised first: what the file needs is known before it is written
    torch.save(obj, buffer)
    write_bytes(path, buffer.getvalue())


def save_npz(path: str | Path, **arrays: np.ndarray) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_bytes(path, buffer.getvalue())


def save_figure(path: str | Path, fig, **kwargs) -> None:
    buffer = io.BytesIO()
    fig.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
    write_bytes(path, buffer.getvalue())
