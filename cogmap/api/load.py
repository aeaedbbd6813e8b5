"""cogmap.load_run(path): a finished run, to explore from Python.

The path is a cogmap-pipeline run directory, one of its stage directories (the run as it stood
when that stage finished), or the directory of a lone stage (cogmap-train). Its files are only
read, never unpickled: configs as YAML, states.npz without pickles, weights with
torch.load(weights_only=True). What a loaded run can do is written once, in the modules beside
this one, each a function that takes the run first: they are LoadedRun's methods."""
from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf
from torch import nn

from cogmap.analysis.network import stage_network
from cogmap.analysis.rundir import Run, is_run, is_sweep, sweep_runs
from cogmap.api import (figures, generalisation, imagination, navigation, places, probe,
                        tuning, walks)
from cogmap.errors import CogmapError
from cogmap.runs.trusted import build, read_config, trust_config_dirs

STAGE_FILES = ("config.yaml", "model.pt", "metrics.json", "states.npz")   # a finished stage's
MODULES = ("map", "navigate")   # the stages whose forward passes the API runs


class LoadedRun:
    """A finished run: `config` (its DictConfig), `room` (cogmap.sim.Room), `net` (the CogMap
    of its last stage, in eval mode, no gradients), `metrics` ({stage: its metrics.json}),
    `files` ({path relative to the run: absolute Path}), `stages` and `modalities` (in order),
    and `saved`: the cogmap.analysis Run that the report reads, for the analysis functions."""

    def __init__(self, saved: Run, files: dict[str, Path]):
        self.saved, self.path, self.files = saved, saved.path, files
        self.config, self.room = saved.config, saved.room
        self.stages, self.modalities = saved.stages, saved.modalities
        self.metrics = {stage: saved.metrics(stage) for stage in self.stages}
        self.net = stage_network(saved, self.stages[-1])
        # The map and navigate stages' own modules, around the loaded network: their forward
        # passes are what the API runs. (A map stage that re-initialises the LSTM as it starts
        # training, the random_lstm ablation, must not do so to the loaded weights.)
        self.modules = {}
        for stage in (s for s in MODULES if s in self.stages):
            spec = OmegaConf.create(OmegaConf.to_container(saved.stage_config(stage).stage.module))
            if "ablation" in spec and spec.ablation.get("reset_lstm"):
                spec.ablation.reset_lstm = False
            self.modules[stage] = build(spec, f"{saved.stage_dir(stage)}/config.yaml: stage.module",
                                        net=self.net, seed=saved.seed)
        # the correspondence places that the map's walks and the goals may be read from
        if "map" in self.modules:
            self.modules["map"].read_anchors(self.room)
        if "navigate" in self.modules:
            self.modules["navigate"].read_pairs(self.room)
        for module in (*self.modules.values(), self.net):   # (a stage starts in training mode)
            module.eval().requires_grad_(False)

    def __repr__(self) -> str:
        return (f"<cogmap run {self.path}: method {self.saved.method}, seed {self.saved.seed}, "
                f"stages {', '.join(self.stages)}>")

    @property
    def correspondence_places(self):
        """Where the map stage was told that map and vision agree (K, 2), as it recorded them
        (none under ablation=no_corr; None before a map stage ran)."""
        return self.saved.correspondence_places()

    def module(self, stage: str) -> nn.Module:
        """The stage's LightningModule (map or navigate) around `net`, refused where the run
        has no such stage."""
        if stage not in self.modules:
            raise CogmapError(f"this needs the {stage} stage, which {self.path} does not hold "
                              f"(stages: {', '.join(self.stages)})")
        return self.modules[stage]

    draw_walks = walks.draw_walks
    walk_states = walks.walk_states
    place_states = places.place_states
    position_probe = probe.position_probe
    navigate = navigation.navigate
    sample_pairs = navigation.sample_pairs
    error_by_distance = navigation.error_by_distance
    imagine = imagination.imagine
    plan = imagination.plan
    walk_generalisation = generalisation.walk_generalisation
    rate_maps = tuning.rate_maps
    place_fields = tuning.place_fields
    rate_map_figure = tuning.rate_map_figure
    figure4 = figures.figure4
    figure8 = figures.figure8
    figure11 = figures.figure11
    prediction_figure = figures.prediction_figure


def load_run(path: str | Path, config_dirs=()) -> LoadedRun:
    """The finished run at `path` (see the module docstring); a directory that is not one is
    refused with a CogmapError of one line that names what is missing. config_dirs: your own
    config directories (a modality or room of your own), whose classes the run may name; it
    builds no other class than cogmap's (cogmap.runs.trusted)."""
    trust_config_dirs(config_dirs)
    saved, whole = finished(Path(path))
    return LoadedRun(saved, run_files(saved, whole))


def finished(path: Path) -> tuple[Run, bool]:
    """The run at `path` and whether it is a whole pipeline run (not one stage of it), once every
    stage of it is seen to have finished."""
    if not path.is_dir():
        raise CogmapError(f"{path} does not exist or is not a directory")
    if (path / "config.yaml").is_file():   # a stage directory
        key = OmegaConf.select(read_config(path / "config.yaml"), "stage.schedule_key")
        if key is None:
            raise CogmapError(f"{path}/config.yaml is not a cogmap stage's config (no stage)")
        saved, whole = Run(path, stage_dirs={key: path}), False
        # a stage of a pipeline run, read with the stages before it; not a stage trained on its
        # own (cogmap-train init_from=...) into a directory that happens to bear its name
        if path.name == key and is_run(path.parent) and key in Run(path.parent).stages:
            stages = Run(path.parent).stages
            earlier = stages[:stages.index(key) + 1]
            if all((path.parent / s / "config.yaml").is_file() for s in earlier):
                saved = Run(path.parent, stage_dirs={s: path.parent / s for s in earlier})
    elif is_run(path):
        saved, whole = Run(path), True
    elif is_sweep(path):
        jobs = sweep_runs(path)
        raise CogmapError(f"{path} is a sweep: load one of its runs"
                          + (f", e.g. {jobs[0].path}" if jobs else " (it has none yet)"))
    else:
        raise CogmapError(f"{path} is not a cogmap run: it has no run_config.yaml (a "
                          f"cogmap-pipeline run) and no config.yaml (a stage directory)")
    for stage in saved.stages:
        for name in STAGE_FILES:
            if not (saved.stage_dir(stage) / name).is_file():
                missing = (saved.stage_dir(stage) / name).relative_to(saved.path)
                raise CogmapError(f"{path} is not a finished run: {missing} is missing (stage "
                                  f"{stage} has not finished)")
    return saved, whole


def run_files(saved: Run, whole: bool) -> dict[str, Path]:
    """The files the run wrote (the report's and each stage's, checkpoints included, not the
    TensorBoard events), by their path relative to the run directory."""
    dirs = [saved.path, saved.path / "figures"] if whole else []
    for stage in saved.stages:
        dirs += [saved.stage_dir(stage), saved.stage_dir(stage) / "checkpoints"]
    return {str(f.relative_to(saved.path)): f for d in dirs if d.is_dir()
            for f in sorted(d.iterdir()) if f.is_file() and not f.name.startswith(".")}
