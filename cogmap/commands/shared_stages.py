"""Stages that several runs of a sweep would train identically, trained once.

The paper's ablations change only the map and navigation stages, so the full model, `no_corr` and
`random_lstm` of one seed would each train the same pretrain and extend stages. With
`share_stages_dir` set (experiment=ablations sets it to the sweep's directory), a finished stage is
published there under a key of everything that determines it — its resolved stage, modality, room,
model, data, trainer and schedule config, the seed, the thread count, and the bytes of the weights
it starts from — and a run that needs the same stage copies it instead of training it again.
Training is deterministic for a seed (tests/test_faults.py), so the copy is what the run would have
computed. A lock per key makes a second job wait for the first instead of training the stage
twice."""
from __future__ import annotations

import hashlib
import logging
import shutil
from pathlib import Path
from typing import Callable

from omegaconf import DictConfig, OmegaConf

from cogmap.data.cache import cache_key, locked
from cogmap.runs.identity import STAGE_RESULT_KEYS, navigation_only

log = logging.getLogger("cogmap")

# What a stage's result depends on, to the bit: the thread count changes how floats are summed.
KEYED = (*STAGE_RESULT_KEYS, "threads")


def stage_key(cfg: DictConfig) -> str:
    spec = {k: OmegaConf.to_container(cfg[k], resolve=True) if isinstance(cfg[k], DictConfig)
            else cfg[k] for k in KEYED}
    spec["schedule"] = OmegaConf.to_container(cfg.schedule[cfg.stage.schedule_key], resolve=True)
    method = spec["stage"].get("module", {}).get("method")
    for key in navigation_only(cfg) if isinstance(method, dict) else ():
        method.pop(key.rsplit(".", 1)[-1], None)
    if cfg.init_from:
        spec["init_from_sha256"] = hashlib.sha256(Path(cfg.init_from).read_bytes()).hexdigest()
    return f"{cfg.stage.name}-{cache_key(spec)}"


def run_shared(cfg: DictConfig, run: Callable[[DictConfig], dict]) -> dict:
    """run(cfg) into cfg.paths.stage_dir, or a copy of the same stage another run finished."""
    stage_dir = Path(cfg.paths.stage_dir)
    several = str(cfg.trainer.get("devices", 1)) != "1" or "ddp" in str(cfg.trainer.get("strategy"))
    if not cfg.get("share_stages_dir") or several or (stage_dir / "metrics.json").exists():
        # (Under DDP every process would take the lock in turn and wait for the others forever.)
        return run(cfg)
    store = Path(cfg.share_stages_dir)
    store.mkdir(parents=True, exist_ok=True)   # the first stage of a sweep finds none
    key = stage_key(cfg)
    published = store / key
    with locked(store / f".{key}.lock"):
        if (published / "metrics.json").exists():
            log.info("stage %s: the same stage was trained by another run; copying %s",
                     cfg.stage.name, published)
            shutil.copytree(published, stage_dir, dirs_exist_ok=True)
            (stage_dir / "shared_from.txt").write_text(f"{published.resolve()}\n")
            return run(cfg)  # finds metrics.json and returns them
        metrics = run(cfg)
        if metrics:  # DDP's other processes return {} and publish nothing
            partial = store / f".{key}.partial"
            shutil.rmtree(partial, ignore_errors=True)
            shutil.copytree(stage_dir, partial)
            partial.rename(published)  # atomic: a half-copied stage is never seen as finished
        return metrics
