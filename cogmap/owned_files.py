"""Files cogmap writes into a folder it shares with the user (a run or sweep directory, which may
be a thesis folder): each is listed in a manifest beside them, so that a rewrite replaces and
removes only cogmap's own files and never a user's that happens to sit there."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from cogmap.errors import CogmapError
from cogmap.io import write_json

MANIFEST = ".cogmap-written.json"


class OwnedFiles:
    """owned = OwnedFiles(root); path = owned.claim("figures/x.png"); ...; owned.commit().

    claim() refuses a path that exists but is not listed as cogmap's; commit() removes the files
    listed last time and not claimed this time (and the folders this leaves empty), then writes
    the new list."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.manifest = self.root / MANIFEST
        self.previous = self._read()
        self.claimed: set[str] = set()

    def _read(self) -> set[str]:
        if not self.manifest.is_file():
            return set()
        try:
            files = json.loads(self.manifest.read_text())["files"]
            if not all(isinstance(f, str) for f in files):
                raise TypeError
        except (OSError, ValueError, KeyError, TypeError):
            raise CogmapError(f"{self.manifest} is corrupt; delete it, and the files cogmap wrote "
                              f"beside it (report.md, analysis.json, figures/, tb_report/), to "
                              f"write them again") from None
        return {f for f in files if _inside(f)}

    def claim(self, relative: str) -> Path:
        """The path to write `relative` (a path under root) to, once it is known to be ours."""
        if not _inside(relative):
            raise ValueError(f"{relative!r} is not a relative path inside {self.root}")
        path = self.root / relative
        if (path.exists() or path.is_symlink()) and relative not in self.previous:
            raise CogmapError(f"{path} exists and was not written by cogmap; move it away, or "
                              f"write the report elsewhere, so that it is not overwritten")
        self.claimed.add(relative)
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def move_in(self, source: Path, folder: str) -> None:
        """Claim every file under `source` (a private scratch folder) as `folder/<its path>`
        and move it there; `source` is removed."""
        files = sorted(p for p in source.rglob("*") if p.is_file())
        targets = [self.claim(f"{folder}/{f.relative_to(source).as_posix()}") for f in files]
        for file, target in zip(files, targets):  # all claimed first: none half-moved
            shutil.move(str(file), str(target))
        shutil.rmtree(source)

    def commit(self) -> None:
        for relative in sorted(self.previous - self.claimed):
            path = self.root / relative
            if path.is_file() and not path.is_symlink():
                path.unlink()
            for parent in path.parents:  # folders this leaves empty, up to the root
                if parent == self.root or not parent.is_dir() or any(parent.iterdir()):
                    break
                parent.rmdir()
        write_json(self.manifest, {"written_by": "cogmap", "files": sorted(self.claimed)})


def _inside(relative: str) -> bool:
    parts = Path(relative).parts
    return bool(parts) and not Path(relative).is_absolute() and ".." not in parts
