"""Where a run was computed: its thread count, device and processor, recorded each time a
pipeline starts or resumes it (machine.json, a list, the last entry the latest). A figure moves
with the thread count (another order of sums) and the processor: a run says what gave it."""
from __future__ import annotations

import datetime
import json
import os
import platform
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from cogmap.runs.io import write_json

MACHINE = "machine.json"


def processor() -> str:
    """The CPU's model name (Linux: /proc/cpuinfo), else what platform says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def this_machine(cfg: DictConfig) -> dict:
    """The threads a stage of `cfg` computes with (its `threads`, else torch's default), its
    accelerator and devices, the processor, the cores and torch's version."""
    trainer = OmegaConf.to_container(cfg.trainer, resolve=True) if "trainer" in cfg else {}
    return {"started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "threads": int(cfg.get("threads") or torch.get_num_threads()),
            "accelerator": str(trainer.get("accelerator", "cpu")),
            "devices": str(trainer.get("devices", 1)), "processor": processor(),
            "cores": os.cpu_count(), "torch": torch.__version__}


def record_machine(run_dir: Path, cfg: DictConfig) -> None:
    """Add this start of the run to its machine.json."""
    path = Path(run_dir) / MACHINE
    try:
        history = json.loads(path.read_text()) if path.is_file() else []
    except (OSError, ValueError):
        history = []
    write_json(path, [*(history if isinstance(history, list) else []), this_machine(cfg)])


def machines(run_dir: Path) -> list[dict]:
    """Every start of the run (oldest first), [] for a run that recorded none."""
    try:
        history = json.loads((Path(run_dir) / MACHINE).read_text())
    except (OSError, ValueError):
        return []
    return [h for h in history if isinstance(h, dict)] if isinstance(history, list) else []


def machine_label(run_dir: Path) -> str:
    """'1 thread, AMD EPYC 7B13 (cpu)' for the run's latest start; '?' where it recorded none."""
    history = machines(run_dir)
    if not history:
        return "?"
    last = history[-1]
    threads = last.get("threads", "?")
    where = last.get("accelerator", "cpu")
    return f"{threads} thread{'s' if threads != 1 else ''}, {last.get('processor', '?')} ({where})"
