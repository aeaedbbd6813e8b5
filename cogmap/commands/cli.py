"""The command line of cogmap-train and cogmap-pipeline: what is refused before Hydra composes
anything (an unknown group option or key, an output directory that cannot be made), and a user's
mistake, an interrupt or a full disk said in one line instead of a traceback."""
from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

from hydra.errors import InstantiationException
from lightning.pytorch.utilities.exceptions import SIGTERMException

from cogmap.commands.output_dir import check_output_dir
from cogmap.commands.override_keys import check_override_keys
from cogmap.commands.resume import resume_command
from cogmap.config import CONF_DIR, GROUPS
from cogmap.config.room import check_room_file
from cogmap.config.schema import register_schemas
from cogmap.errors import CogmapError
from cogmap.runs.io import is_disk_full

CONFIG_PATH = str(CONF_DIR)


def search_dirs(argv: list[str]) -> list[Path] | None:
    """The config directories `hydra.searchpath=[file://...]` adds (None: a package's configs,
    which Hydra alone can read)."""
    dirs = []
    for arg in argv:
        key, _, value = arg.lstrip("+~").partition("=")
        if key == "hydra.searchpath":
            paths = [p.strip() for p in value.strip("[]").split(",") if p.strip()]
            if any(not p.startswith("file://") for p in paths):
                return None
            dirs += [Path(p.removeprefix("file://")) for p in paths]
    return dirs


def check_group_choices(argv: list[str], conf_dir: str | Path) -> None:
    """Refuse `stage=fly` or `modalities=[vision,smell]` without a smell.yaml in one line before
    Hydra composes anything (Hydra's own message for an unknown option is a paragraph)."""
    more = search_dirs(argv)
    if more is None:
        return
    dirs = [Path(conf_dir), *more]
    for arg in argv:
        key, sep, value = arg.lstrip("+~").partition("=")
        if not sep or key not in GROUPS or value in ("null", "", "[]"):
            continue
        if value.startswith("[") and value.endswith("]") and "],[" not in value:
            chosen = [v.strip() for v in value[1:-1].split(",")]   # a list of options
        elif "," in value:
            continue  # a sweep list that Hydra expands itself
        else:
            chosen = [value]
        options = sorted({p.stem for d in dirs for p in (d / key).glob("*.yaml")})
        unknown = [c for c in chosen if c not in options]
        if unknown and value.startswith("["):
            raise CogmapError(f"{key}={value}: unknown {key} {', '.join(unknown)}; choose from "
                              f"{', '.join(options)}")
        if unknown:
            raise CogmapError(f"{key}={value}: unknown {key}; choose one of {', '.join(options)}")


def report_errors(fn):
    """A user's mistake ends in one line, not a traceback."""
    @functools.wraps(fn)
    def wrapped(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (CogmapError, FloatingPointError) as err:
            print(f"cogmap: error: {err}", file=sys.stderr)
            sys.exit(2)
        except InstantiationException as err:
            # Hydra wraps what a stage's constructor raises; a CogmapError inside is the user's
            if not isinstance(err.__cause__, CogmapError):
                raise
            print(f"cogmap: error: {err.__cause__}", file=sys.stderr)
            sys.exit(2)
        except OSError as err:
            if not is_disk_full(err):
                raise
            # (cogmap's own writers say which file and how much: cogmap.runs.io)
            print(f"cogmap: error: no space left on the device writing {err.filename or 'a file'}"
                  f"; free some space and run the same command again: it goes on from where it "
                  f"stopped", file=sys.stderr)
            sys.exit(2)
        except KeyboardInterrupt:
            print(f"cogmap: interrupted; to resume, run {resume_command(fn.__module__)}",
                  file=sys.stderr)
            sys.exit(130)
        except SIGTERMException:
            print(f"cogmap: interrupted by SIGTERM; to resume, run "
                  f"{resume_command(fn.__module__)}", file=sys.stderr)
            sys.exit(143)
    return wrapped


def checked_group_choices(hydra_main):
    """Console entry point: unknown config-group options, unknown keys and an output directory
    that cannot be made are refused in one line first."""
    @functools.wraps(hydra_main)
    def entry():
        try:
            for conf_dir in search_dirs(sys.argv[1:]) or []:   # a user's own typed nodes
                register_schemas(conf_dir)
            check_group_choices(sys.argv[1:], CONFIG_PATH)
            check_room_file(sys.argv[1:], [CONFIG_PATH, *(search_dirs(sys.argv[1:]) or [])])
            check_override_keys(sys.argv[1:], CONFIG_PATH)
            check_output_dir(sys.argv[1:])
            return hydra_main()
        except CogmapError as err:
            print(f"cogmap: error: {err}", file=sys.stderr)
            sys.exit(2)
        except KeyboardInterrupt:  # before the job started: nothing to resume
            print("cogmap: interrupted before the job started", file=sys.stderr)
            sys.exit(130)
    return entry
