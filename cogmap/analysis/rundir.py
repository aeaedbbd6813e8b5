"""Reading what a cogmap-pipeline run directory (or a multirun sweep of them) left behind.

A run holds one directory per stage; a stage counts as done when its metrics.json and
states.npz are there (metrics.json is written last, so a half-trained stage has none). Anything
missing reads as None, so a partial run can still be reported."""
from __future__ import annotations

import json
from functools import cached_property
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from cogmap.analysis.labels import method_label, room_label
from cogmap.config import CONF_DIR
from cogmap.data.modules import correspondence_places
from cogmap.errors import CogmapError
from cogmap.runs.saved_layout import in_todays_layout
from cogmap.runs.trusted import build, read_config, read_config_data
from cogmap.sim import Room

def saved_config(path: Path) -> DictConfig:
    """A config a run saved, in today's layout (cogmap/runs/saved_layout.py)."""
    return OmegaConf.create(in_todays_layout(read_config_data(path)))


# The paper's stage directories (summary keys) and modalities, in order: what a run reads as
# when its config does not list its own (runs made before modalities were configurable).
STAGES = ("pretrain", "extend_hearing", "extend_touch", "map", "navigate")
MODALITIES = ("vision", "hearing", "touch", "map")


class Run:
    def __init__(self, path: str | Path, name: str | None = None,
                 stage_dirs: dict[str, Path] | None = None):
        """stage_dirs: the run's stages (summary keys) and their directories, where they are not
        all of its config's pipeline under `path` (one stage directory read as a run of its own,
        or a run read as it stood after one of its stages)."""
        self.path = Path(path)
        self.name = name or self.path.name  # a sweep names its jobs by their sub-path
        self._stage_dirs = None if stage_dirs is None else {k: Path(d) for k, d in stage_dirs.items()}
        self._states: dict[str, dict] = {}  # states.npz contents, loaded on first use
        self._stage_configs: dict[str, DictConfig | None] = {}  # a YAML parse each is slow

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r})"

    # --- the run's config --------------------------------------------------------------------
    @cached_property
    def config(self) -> DictConfig:
        """The config the run was made with, in today's layout: the pipeline's record of it
        (run_config.yaml, which a start with another config is refused before it can change),
        else Hydra's copy, else the first stage's resolved one."""
        candidates = [self.path / "run_config.yaml",
                      *(d / "config.yaml" for d in (self._stage_dirs or {}).values()),
                      self.path / ".hydra" / "config.yaml",
                      *(self.path / s / "config.yaml" for s in STAGES),
                      *sorted(self.path.glob("*/config.yaml"))]
        for path in candidates:
            if path.is_file():
                return saved_config(path)
        return OmegaConf.create({})

    @cached_property
    def modalities(self) -> list[str]:
        """The run's modalities, in its config's order."""
        node = OmegaConf.select(self.config, "modalities")
        return [str(m) for m in node] if isinstance(node, DictConfig) else list(MODALITIES)

    @cached_property
    def stages(self) -> list[str]:
        """The run's stage directories (summary keys), in pipeline order: its config's pipeline,
        else what summary.json lists, else the paper's."""
        if self._stage_dirs is not None:
            return list(self._stage_dirs)
        steps = OmegaConf.select(self.config, "pipeline")
        if steps:
            return [str(step[0]) for step in steps]
        summary = self.path / "summary.json"
        try:
            return list(json.loads(summary.read_text()))
        except (OSError, ValueError, TypeError):
            return list(STAGES)

    @property
    def ablation(self) -> str:
        """The paper's ablation of the run's method: none (the full model), no_corr, random_lstm."""
        return str(OmegaConf.select(self.config, "ablation.name", default="none"))

    @property
    def method(self) -> str:
        """The run's method, with any key changed by hand and any research probe on it
        ("cogmap", "paper", "cogmap+corr_grid=4", "paper+walk_motion"): runs are compared with
        the paper, and checked against its claims, method by method."""
        return method_label(self.config)

    @property
    def schedule(self) -> str:
        return str(OmegaConf.select(self.config, "schedule_name", default="?"))

    @property
    def seed(self) -> int:
        return int(OmegaConf.select(self.config, "seed", default=0))

    def stage_dir(self, stage: str) -> Path | None:
        """Where a stage (a summary key) writes: <run>/<stage>, unless stage_dirs says otherwise
        (None: a stage it does not list, not part of this run)."""
        if self._stage_dirs is None:
            return self.path / stage
        return self._stage_dirs.get(stage)

    def stage_config(self, stage: str) -> DictConfig | None:
        """The stage's resolved config, in today's layout (cogmap/runs/saved_layout.py; read once;
        callers only read it)."""
        if stage not in self._stage_configs:
            d = self.stage_dir(stage)
            path = d / "config.yaml" if d is not None else None
            self._stage_configs[stage] = saved_config(path) if path and path.is_file() else None
        return self._stage_configs[stage]

    @cached_property
    def room(self) -> Room:
        node = OmegaConf.select(self.config, "room")
        return build(node, f"{self.path}: room") if node is not None else Room()

    @cached_property
    def room_name(self) -> str:
        """The room as reports name it: a room of the user's own (a room file in their config
        directory, `room=onewall`) by its own name, as Hydra recorded the choice; a shipped room,
        or one changed by overrides, as cogmap.analysis.labels.room_label names it."""
        choice = None
        hydra_file = self.path / ".hydra" / "hydra.yaml"
        if hydra_file.is_file():
            choice = OmegaConf.select(read_config(hydra_file), "hydra.runtime.choices.room")
        if choice and not (CONF_DIR / "room" / f"{choice}.yaml").is_file():
            return str(choice)
        return room_label(self.room)

    def correspondence_places(self) -> np.ndarray | None:
        """Where the map stage's L_corr was told that map and vision agree (K, 2): what its
        states.npz recorded, else what its config implies; None before the map stage ran."""
        states = self.states("map")
        if states is not None and "corr_positions" in states:
            return states["corr_positions"]
        cfg = self.stage_config("map")
        if cfg is None:
            return None
        return correspondence_places(self.room, OmegaConf.select(cfg, "stage.module.method.corr_grid"))

    # --- what each stage left ----------------------------------------------------------------
    def done(self, stage: str) -> bool:
        d = self.stage_dir(stage)
        return d is not None and (d / "metrics.json").is_file() and (d / "states.npz").is_file()

    def metrics(self, stage: str) -> dict | None:
        if not self.done(stage):
            return None
        path = self.stage_dir(stage) / "metrics.json"
        try:
            metrics = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
            raise self._corrupt(path, err) from None
        if not isinstance(metrics, dict):
            raise self._corrupt(path, "not a JSON object")
        return metrics

    def states(self, stage: str) -> dict[str, np.ndarray] | None:
        if not self.done(stage):
            return None
        if stage not in self._states:
            path = self.stage_dir(stage) / "states.npz"
            try:
                with np.load(path, allow_pickle=False) as data:
                    self._states[stage] = {k: data[k] for k in data.files}
            except Exception as err:  # numpy raises many kinds for a damaged archive
                raise self._corrupt(path, type(err).__name__) from None
        return self._states[stage]

    def _corrupt(self, path: Path, why) -> CogmapError:
        return CogmapError(f"{path} is corrupt ({why}); delete {path.parent} and run the "
                           f"pipeline on {self.path} again to retrain that stage")

    def modality(self, modality: str) -> dict[str, np.ndarray] | None:
        """h, positions, keep, actual, predicted (and motions for map) of one modality, without
        the prefix; None if its stage has not run."""
        prefix = f"{modality}_"
        # the first stage that learnt it: pretrain for vision (and for hearing and touch when
        # they were learnt jointly), else its own (the map stage also keeps vision's, as a
        # reference)
        states = next((s for stage in self.stages if (s := self.states(stage)) is not None
                       and f"{prefix}h" in s), None)
        if states is None:
            return None
        return {k[len(prefix):]: v for k, v in states.items() if k.startswith(prefix)}


# --- telling runs, sweeps and mistakes apart ---------------------------------------------------


def is_run(path: Path) -> bool:
    return (path / ".hydra" / "config.yaml").is_file() or (path / "summary.json").is_file() \
        or (path / "run_config.yaml").is_file() \
        or any((path / s / "config.yaml").is_file() for s in STAGES)


def is_sweep(path: Path) -> bool:
    return (path / "multirun.yaml").is_file() or (not is_run(path) and bool(sweep_runs(path)))


def sweep_runs(path: Path) -> list[Run]:
    """The job directories of a multirun sweep, in job order. Hydra names them
    <num>_<overrides>; an override value with a slash (paths.data_dir=/x/y) nests the job
    directory deeper, so jobs are found by their .hydra/config.yaml at any depth."""
    jobs = {p.parent.parent for p in path.glob("**/.hydra/config.yaml")} - {path}
    jobs |= {d for d in path.iterdir() if d.is_dir() and is_run(d)}
    jobs = {d for d in jobs if not any(parent in jobs for parent in d.parents)}  # no stage dirs
    return [Run(d, str(d.relative_to(path))) for d in sorted(jobs, key=lambda d: _job_key(d, path))]


def _job_key(d: Path, root: Path):
    head = d.relative_to(root).parts[0].split("_", 1)[0]
    return (int(head), str(d)) if head.isdigit() else (10 ** 9, str(d))


def open_dir(path: str | Path) -> tuple[str, list[Run]]:
    """("run", [run]) or ("sweep", runs); a CogmapError naming the problem otherwise."""
    path = Path(path)
    if not path.is_dir():
        raise CogmapError(f"{path} does not exist or is not a directory")
    if is_run(path):
        return "run", [Run(path)]
    if is_sweep(path):
        runs = sweep_runs(path)
        if not runs:
            raise CogmapError(f"{path} is a sweep directory with no job directories yet")
        return "sweep", runs
    raise CogmapError(f"{path} is not a cogmap-pipeline run (no .hydra/config.yaml, summary.json "
                      f"or stage directories) nor a multirun sweep (no multirun.yaml)")
