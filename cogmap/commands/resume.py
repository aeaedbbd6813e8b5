"""The command that resumes an interrupted job, as its own line says it: the same command with
the same overrides, on the same run directory (a job started again there skips its finished
stages and resumes the interrupted one from its last checkpoint)."""
from __future__ import annotations

import shlex

from hydra.core.hydra_config import HydraConfig


def resume_command(module: str) -> str:
    """`cogmap-train <overrides> hydra.run.dir=<the job's directory>` for the job running now
    in console command `module` (cogmap.commands.train, cogmap.commands.pipeline)."""
    prog = "cogmap-" + module.rsplit(".", 1)[-1]
    try:
        hc = HydraConfig.get()
    except ValueError:  # not under Hydra
        return f"{prog} with the same overrides on the same run directory (hydra.run.dir=...)"
    searchpath = [o for o in hc.overrides.hydra if o.startswith("hydra.searchpath=")]
    args = [*hc.overrides.task, *searchpath, f"hydra.run.dir={hc.runtime.output_dir}"]
    return " ".join([prog, *map(shlex.quote, args)])
