"""Files cogmap writes into a folder it shares with the user (a run or sweep directory, which may
be a thesis folder): each is listed in a manifest beside them, so that a rewrite replaces and
removes only cogmap's own files and never a user's that happens to sit there.

The list is a claim, not a proof: it may be hand-edited or damaged. So a listed path counts only
if it lies under one of the names the writer owns (the report's: report.md, figures/, ...), and
a file is replaced or removed only if it is a regular file reached through real folders of the
root, no symbolic link on the way, and so lies inside the root once resolved. The paths of a
write are listed before any file is written (an intent list): an interrupted or failed write
leaves only listed files, which the next write replaces or removes."""
from __future__ import annotations

import json
import os
import shutil
import stat
from pathlib import Path

from cogmap.errors import CogmapError
from cogmap.runs.io import write_json

MANIFEST = ".cogmap-written.json"


class OwnedFiles:
    """owned = OwnedFiles(root, names); path = owned.claim("figures/x.png"); ...;
    owned.record(); <write the claimed files>; owned.commit().

    names: the entries of root (files or folders) this writer may own. claim() refuses a path
    that exists but is not listed as cogmap's, or that is reached through a link; record()
    lists the claimed paths beside the earlier ones before they are written; commit() removes
    the files listed last time and not claimed this time (and the folders this leaves empty),
    then writes the new list."""

    def __init__(self, root: str | Path, names: tuple[str, ...]):
        self.root = Path(root)
        self.names = frozenset(names)
        self.manifest = self.root / MANIFEST
        self.previous = self._read()
        self.claimed: set[str] = set()

    def _read(self) -> set[str]:
        if not self.manifest.is_file():
            return set()
        try:
            files = json.loads(self.manifest.read_text())["files"]
            if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
                raise TypeError
        except (OSError, ValueError, KeyError, TypeError):
            raise CogmapError(f"{self.manifest} is corrupt; delete it, and the files cogmap wrote "
                              f"beside it (report.md, analysis.json, figures/, tb_report/), to "
                              f"write them again") from None
        return {f for f in files if self._ours(f)}

    def _ours(self, relative: str) -> bool:
        """A relative path under one of the owned names, with no way out of the root."""
        parts = Path(relative).parts
        return (bool(parts) and not Path(relative).is_absolute() and ".." not in parts
                and parts[0] in self.names and relative == Path(relative).as_posix())

    def claim(self, relative: str) -> Path:
        """The path to write `relative` (a path under root) to, once it is known to be ours."""
        if not self._ours(relative):
            raise ValueError(f"{relative!r} is not a path under {sorted(self.names)} in {self.root}")
        path = self.root / relative
        for folder in _folders(self.root, path):
            if folder.is_symlink():
                raise CogmapError(f"{folder} is a symbolic link; cogmap writes only into real "
                                  f"folders of {self.root}: replace the link by a folder, or "
                                  f"write the report elsewhere")
            if folder.exists() and not folder.is_dir():
                raise CogmapError(f"{folder} is not a folder, so cogmap cannot write {relative} "
                                  f"there; move it away, or write the report elsewhere")
        if path.is_symlink() or (path.exists() and not path.is_file()):
            raise CogmapError(f"{path} is not a file cogmap wrote (a link or a folder); move it "
                              f"away, or write the report elsewhere, so that it is not replaced")
        if path.exists() and relative not in self.previous:
            raise CogmapError(f"{path} exists and was not written by cogmap; move it away, or "
                              f"write the report elsewhere, so that it is not overwritten")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise CogmapError(f"cannot make the folder {path.parent} ({err.strerror}); write "
                              f"the report elsewhere") from None
        self.claimed.add(relative)
        return path

    def record(self) -> None:
        """List every claimed path as cogmap's before any of them is written, beside those
        listed before (still on disk until commit): whatever happens next, the files in the
        root that cogmap wrote are listed."""
        self._write(self.previous | self.claimed)

    def move_in(self, source: Path, folder: str) -> None:
        """Claim every file under `source` (a private scratch folder) as `folder/<its path>`
        and move it there; `source` is removed."""
        files = sorted(p for p in source.rglob("*") if p.is_file())
        targets = [self.claim(f"{folder}/{f.relative_to(source).as_posix()}") for f in files]
        self.record()  # all claimed and listed first: none half-moved, none unlisted
        for file, target in zip(files, targets):
            shutil.move(str(file), str(target))
        shutil.rmtree(source)

    def commit(self) -> None:
        for relative in sorted(self.previous - self.claimed):
            self._remove(relative)
        self._write(self.claimed)

    def _remove(self, relative: str) -> None:
        """Delete a listed file that is no longer written, if it is a regular file reached
        through real folders inside the root; then the folders this leaves empty. Anything
        else (a link, a folder, a path through a link) is left as it is."""
        path = self.root / relative
        folders = _folders(self.root, path)
        if any(f.is_symlink() or not f.is_dir() for f in folders):
            return
        try:
            if not stat.S_ISREG(os.lstat(path).st_mode):
                return
        except OSError:  # gone already
            return
        if not path.resolve().is_relative_to(self.root.resolve()):
            return
        path.unlink()
        for folder in reversed(folders):  # deepest first, never the root itself
            if folder.is_symlink() or not folder.is_dir() or any(folder.iterdir()):
                break
            folder.rmdir()

    def _write(self, files: set[str]) -> None:
        if self.manifest.is_symlink() or (self.manifest.exists() and not self.manifest.is_file()):
            raise CogmapError(f"{self.manifest} is not a file cogmap wrote; move it away to "
                              f"write the report")
        write_json(self.manifest, {"written_by": "cogmap", "files": sorted(files)})


def _folders(root: Path, path: Path) -> list[Path]:
    """The folders between root (excluded) and path (excluded), outermost first."""
    parts = path.relative_to(root).parts[:-1]
    return [root.joinpath(*parts[:i + 1]) for i in range(len(parts))]
