"""A cache of generated arrays under data/: keyed by what determines them, written atomically,
verified on load.

Each entry is a directory ``<name>-<key>/`` of ``.npy`` files and a ``manifest.json`` with every
array's shape, dtype and CRC-32. A process builds an entry in a private temporary directory and
renames it into place, so a reader never sees half an entry; a lock file serialises processes that
ask for the same entry at once (a Hydra multirun), so it is generated once. An entry that fails
verification (truncated, corrupted, edited) is reported, deleted and generated again.
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import logging
import os
import shutil
import tempfile
import warnings
import zlib
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

import numpy as np

from cogmap.errors import CogmapError
from cogmap.runs.io import disk_full, is_disk_full

log = logging.getLogger(__name__)

MANIFEST = "manifest.json"


class CorruptCacheWarning(UserWarning):
    """A cache entry failed verification and is being regenerated."""


def cache_key(spec: dict) -> str:
    """A short stable hash of everything that determines an entry."""
    text = json.dumps(spec, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _crc(array: np.ndarray) -> int:
    return zlib.crc32(memoryview(np.ascontiguousarray(array)).cast("B"))


def discard(path: Path) -> None:
    """Remove whatever is at `path` (a file, a folder, a link: never what a link points to)."""
    if path.is_symlink() or not path.is_dir():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path)


@contextmanager
def locked(path: Path):
    """An exclusive lock on `path` (created if missing) across processes, for the with-block."""
    if path.is_symlink() or path.is_dir():  # not a lock file cogmap made: it would not open
        discard(path)
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # (and with it the lock)


def _write(entry: Path, arrays: dict[str, np.ndarray], spec: dict) -> None:
    tmp = Path(tempfile.mkdtemp(prefix=f".{entry.name}.", dir=entry.parent))
    tmp.chmod(0o755)  # mkdtemp makes it private; the cache is shared
    try:
        manifest = {"spec": spec, "arrays": {}}
        for name, array in arrays.items():
            array = np.ascontiguousarray(array)
            with open(tmp / f"{name}.npy", "wb") as handle:
                np.save(handle, array)
                handle.flush()
                os.fsync(handle.fileno())
            manifest["arrays"][name] = {
                "shape": list(array.shape), "dtype": str(array.dtype), "crc32": _crc(array)}
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1, default=str))
        os.rename(tmp, entry)  # atomic: the entry appears whole or not at all
    except BaseException as err:
        shutil.rmtree(tmp, ignore_errors=True)
        if is_disk_full(err):
            raise disk_full(entry, sum(a.nbytes for a in arrays.values())) from None
        raise


def _read(entry: Path) -> dict[str, np.ndarray]:
    """Load and verify an entry; raise ValueError saying what is wrong."""
    try:
        manifest = json.loads((entry / MANIFEST).read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"unreadable manifest ({err})") from err
    described = manifest.get("arrays") if isinstance(manifest, dict) else None
    on_disk = sorted(p.stem for p in entry.glob("*.npy"))
    if not isinstance(described, dict) or not described or sorted(described) != on_disk or not all(
            isinstance(m, dict) and {"shape", "dtype", "crc32"} <= set(m) for m in described.values()):
        raise ValueError(f"the manifest does not describe the arrays there ({', '.join(on_disk)})")
    arrays = {}
    for name, meta in described.items():
        try:
            array = np.load(entry / f"{name}.npy", allow_pickle=False)
        except (OSError, ValueError, EOFError) as err:
            raise ValueError(f"{name}.npy unreadable ({err})") from err
        if list(array.shape) != meta["shape"] or str(array.dtype) != meta["dtype"]:
            raise ValueError(f"{name}.npy has shape {array.shape} {array.dtype}, "
                             f"manifest says {meta['shape']} {meta['dtype']}")
        if _crc(array) != meta["crc32"]:
            raise ValueError(f"{name}.npy fails its checksum")
        arrays[name] = array
    return arrays


def cached(cache_dir: str | Path, name: str, spec: dict,
           generate: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The arrays of entry ``name`` for ``spec``: loaded if cached and intact, else generated."""
    cache_dir = Path(cache_dir)
    entry = cache_dir / f"{name}-{cache_key(spec)}"
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CogmapError(f"paths.data_dir={cache_dir}: cannot make the data cache there "
                          f"({err.strerror}); choose another with paths.data_dir=...") from None
    with locked(cache_dir / f".{entry.name}.lock"):
        # A writer builds the entry in .<entry>.<random>/ while it holds this lock, so any such
        # directory seen here was left by a writer that was killed.
        for stale in cache_dir.glob(f".{entry.name}.*"):
            if stale.is_dir() and not stale.is_symlink():
                log.info("removing %s, left by a writer that was stopped", stale)
                shutil.rmtree(stale, ignore_errors=True)
        if entry.is_symlink() or entry.exists():
            try:
                if entry.is_symlink() or not entry.is_dir():
                    raise ValueError("not a folder the cache wrote (a file or a link)")
                return _read(entry)
            except ValueError as err:
                warnings.warn(f"dataset cache {entry} is corrupt: {err}; regenerating it",
                              CorruptCacheWarning, stacklevel=2)
                discard(entry)
        log.info("generating %s", entry)
        arrays = generate()
        _write(entry, arrays, spec)
        return arrays
