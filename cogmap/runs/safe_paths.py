"""Files named by data (a snapshot's manifest, a run's config), reached without leaving their
folder. A shared snapshot or run may be hostile: its paths may climb out with `..` or start at
`/`, and its files may be symbolic links to anything on the machine. So a path taken from data
counts only if it is plain (relative, no `..`, `.` or empty part), and a file is read only if
every step to it is a real folder and it is a regular file: each step is opened from the one
before it without following a link (openat with O_NOFOLLOW), so a folder swapped for a link
after it was looked at is refused too, not followed."""
from __future__ import annotations

import errno
import hashlib
import os
import stat
from pathlib import Path, PurePosixPath

from cogmap.errors import CogmapError

# A regular file, opened for reading: never through a link at its end; a FIFO put in its place
# does not block the open.
READ_FLAGS = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
# A folder on the way to it, likewise never a link.
FOLDER_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC


def plain_relative(rel) -> bool:
    """Whether `rel` is a relative POSIX path of plain names: no root, no `..`, `.` or empty
    part, no NUL or line break (nothing that a path library would normalise into another path,
    nor a name that breaks a one-line message)."""
    if not isinstance(rel, str) or not rel or any(c in rel for c in "\x00\n\r"):
        return False
    return (not PurePosixPath(rel).is_absolute()
            and all(part not in ("", ".", "..") for part in rel.split("/")))


def plain_name(name) -> bool:
    """Whether `name` is one plain entry of a folder (a stage directory's name, say)."""
    return plain_relative(name) and "/" not in name


def walk(root: Path, rel: str) -> tuple[str, Path]:
    """What root/rel is, looked at step by step with lstat, and where that was decided:
    'file' (a regular file reached through real folders), 'link' (a symbolic link on the way or
    at the end), 'missing', or 'other' (a folder, a FIFO, a device; a file on the way)."""
    path, parts = root, rel.split("/")
    for i, part in enumerate(parts):
        path = path / part
        try:
            mode = os.lstat(path).st_mode
        except (FileNotFoundError, NotADirectoryError):
            return "missing", path
        if stat.S_ISLNK(mode):
            return "link", path
        if not (stat.S_ISREG(mode) if i == len(parts) - 1 else stat.S_ISDIR(mode)):
            return "other", path
    return "file", path


def open_regular(root: Path, rel: str) -> int:
    """A descriptor of the regular file root/rel (rel plain), opened step by step beneath root
    without following a link; refused in one line if a link, a missing name or anything but a
    real folder or a regular file is on the way. The caller closes it."""
    if not plain_relative(rel):
        raise CogmapError(f"{rel!r} is not a plain relative path inside {root}: refused")
    *folders, name = rel.split("/")
    fd = os.open(root, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    try:
        for folder in folders:
            step = os.open(folder, FOLDER_FLAGS, dir_fd=fd)
            os.close(fd)
            fd = step
        file_fd = os.open(name, READ_FLAGS, dir_fd=fd)
    except OSError as err:
        raise CogmapError(f"{root / rel} {_why(err)}: refused") from None
    finally:
        os.close(fd)
    if not stat.S_ISREG(os.fstat(file_fd).st_mode):
        os.close(file_fd)
        raise CogmapError(f"{root / rel} is not a regular file: refused")
    return file_fd


def _why(err: OSError) -> str:
    if err.errno in (errno.ELOOP, errno.EMLINK):   # O_NOFOLLOW met a link
        return "is a symbolic link or is reached through one"
    if err.errno == errno.ENOTDIR:
        return "is reached through a symbolic link or a file, not a real folder"
    if err.errno == errno.ENOENT:
        return "is missing"
    return f"cannot be opened ({err.strerror})"


def file_size(root: Path, rel: str) -> int:
    """The size of the regular file root/rel, found as open_regular reaches it (nothing read)."""
    fd = open_regular(root, rel)
    try:
        return os.fstat(fd).st_size
    finally:
        os.close(fd)


def read_regular(root: Path, rel: str, limit: int) -> bytes:
    """The bytes of the regular file root/rel, refused past `limit` bytes without reading them:
    a file that size is not what its name says."""
    fd = open_regular(root, rel)
    with os.fdopen(fd, "rb") as handle:
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise CogmapError(f"{root / rel} is larger than {limit >> 20} MiB, larger than any "
                          f"cogmap writes there: not read")
    return data


def copy_regular(root: Path, rel: str, dest: Path, size: int | None = None) -> tuple[int, str]:
    """Copy the regular file root/rel (reached as open_regular reaches it) into the new file
    `dest` (never onto an existing file or link); the bytes copied and their SHA-256. `size`, if
    given, is checked before a byte is read: a file of another size is refused at once, however
    large it is."""
    fd = open_regular(root, rel)
    with os.fdopen(fd, "rb") as handle:
        info = os.fstat(fd)
        if size is not None and info.st_size != size:
            raise CogmapError(f"{root / rel} is {info.st_size} bytes, not the {size} its "
                              f"manifest says: refused unread")
        digest, copied = hashlib.sha256(), 0
        with open(dest, "xb") as out:
            # never more than `size` bytes: a file that grows while it is read is not trusted
            limit = size + 1 if size is not None else None
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
                out.write(block)
                copied += len(block)
                if limit is not None and copied >= limit:
                    break
    os.utime(dest, ns=(info.st_atime_ns, info.st_mtime_ns))   # as shutil.copy2 keeps them
    return copied, digest.hexdigest()


def files_under(folder: Path) -> set[str] | None:
    """Every file under `folder` (relative POSIX paths, however deep), or None where it holds
    anything but regular files and real folders (a link, a FIFO). An unreadable folder raises
    OSError: what it holds cannot be known."""
    found = set()

    def fail(err: OSError):
        raise err

    for top, folders, names in os.walk(folder, onerror=fail):
        for name in folders + names:
            path = Path(top, name)
            mode = os.lstat(path).st_mode
            if stat.S_ISDIR(mode):
                continue
            if not stat.S_ISREG(mode):
                return None
            found.add(path.relative_to(folder).as_posix())
    return found
