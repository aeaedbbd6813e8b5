"""Small atomic writers: a crash mid-write never leaves a half file where a finished one belongs."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import torch


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _replace(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's file is private; give it the usual mode
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, obj) -> None:
    _replace(Path(path), lambda h: h.write(json.dumps(obj, indent=2).encode()))


def save_torch(path: str | Path, obj) -> None:
    _replace(Path(path), lambda h: torch.save(obj, h))


def write_text(path: str | Path, text: str) -> None:
    _replace(Path(path), lambda h: h.write(text.encode()))
