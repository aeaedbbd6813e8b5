"""cogmap-pipeline: pretrain -> extend (hearing, touch: each extend modality) -> map -> navigate,
into one run directory, each stage starting from the previous stage's weights.

Each stage's config is composed exactly as `cogmap-train stage=... modality=...` would compose
it with the same overrides, so a pipeline stage and a lone stage are the same thing. Started again
on the same run directory, finished stages are skipped and an interrupted one resumes."""
from __future__ import annotations

import functools
import logging
import os
from pathlib import Path

import hydra
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf, open_dict
from rich.console import Console
from rich.table import Table

from cogmap.commands.cli import CONFIG_PATH, checked_group_choices, report_errors, search_dirs
from cogmap.commands.report import write_report
from cogmap.commands.shared_stages import run_shared
from cogmap.commands.train import run_stage
from cogmap.commands.validate import validate
from cogmap.errors import CogmapError
from cogmap.runs.identity import check_same_run, result_config, unread_schedule
from cogmap.runs.io import write_json, write_text
from cogmap.runs.lock import holding
from cogmap.runs.machine import record_machine
from cogmap.runs.trusted import trust_config_dirs

log = logging.getLogger("cogmap")

# metrics.json keys, and their column headings
SHOWN = {"probe_r2": "probe_r2", "probe_error": "probe_error", "pred_mse": "pred_mse",
         "cross_modal_error": "map via vision", "error_mean": "nav error",
         "error_std": "nav std", "baseline_to_centre_error_mean": "walk to centre"}


RUN_CONFIG = "run_config.yaml"   # what the run's results depend on (config.result_config)


def own_overrides(overrides: list[str]) -> list[str]:
    """The overrides less those the pipeline sets itself for each stage."""
    return [o for o in overrides
            if o.split("=")[0].lstrip("+~") not in ("stage", "modality", "init_from", "ckpt_path")]


def stage_config(overrides: list[str], stage: str, modality: str, stage_dir: Path,
                 init_from: Path | None, share_stages_dir: str | None = None) -> DictConfig:
    try:
        cfg = compose("config", overrides=[*own_overrides(overrides), f"stage={stage}",
                                           f"modality={modality}"])
    except HydraException as err:  # e.g. an override of a key this stage does not have
        raise CogmapError(f"stage={stage}: {str(err).splitlines()[0]}") from None
    with open_dict(cfg):
        cfg.paths.stage_dir = str(stage_dir)
        cfg.init_from = str(init_from) if init_from else None
        cfg.share_stages_dir = share_stages_dir
    return cfg


def plan(run_dir: Path, run_cfg: DictConfig, overrides: list[str],
         share_stages_dir: str | None = None) -> list[tuple[str, DictConfig]]:
    """Every stage's config, each checked, before any stage trains: a bad value for the last
    stage is refused before the first has spent minutes."""
    configs, previous = [], None
    for key, stage, modality in run_cfg.pipeline:  # conf/pretraining/
        cfg = stage_config(overrides, stage, modality, run_dir / key, previous, share_stages_dir)
        validate(cfg)
        configs.append((key, cfg))
        previous = run_dir / key / "model.pt"
    return configs


def claim_run_dir(run_dir: Path, run_cfg: DictConfig) -> None:
    """The run directory is this config's: refuse one that holds a run of another config (its
    finished stages would be reported under this config's name), else record the config."""
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        probe = run_dir / f".cogmap-write-test-{os.getpid()}"
        probe.touch()
        probe.unlink()
    except OSError as err:
        raise CogmapError(f"cannot write to the run directory {run_dir} ({err.strerror}); "
                          f"choose another with hydra.run.dir=...") from None
    check_same_run(run_dir / RUN_CONFIG, run_cfg, "run", drop=unread_schedule(run_cfg))
    write_text(run_dir / RUN_CONFIG, OmegaConf.to_yaml(result_config(run_cfg)))


def summary_table(summary: dict, schedule: str = "") -> Table:
    title = "cogmap pipeline" + (" (the smoke schedule: for the tests, its figures mean nothing)"
                                 if schedule == "smoke" else "")
    table = Table(title=title)
    table.add_column("stage")
    for heading in SHOWN.values():
        table.add_column(heading, justify="right")
    for stage, metrics in summary.items():
        table.add_row(stage, *(f"{metrics[k]:.3f}" if k in metrics else "" for k in SHOWN))
    return table


def run_pipeline(run_dir: Path, overrides: list[str], share_stages_dir: str | None = None,
                 run_cfg: DictConfig | None = None) -> dict:
    """run_cfg: the run's config, composed from `overrides` less the stage's own keys (None:
    composed here)."""
    if run_cfg is None:
        run_cfg = compose("config", overrides=own_overrides(overrides))
    configs = plan(run_dir, run_cfg, overrides, share_stages_dir)
    # (each stage was checked above, before the first trained)
    train = functools.partial(run_stage, validated=True)
    with holding(run_dir):
        claim_run_dir(run_dir, run_cfg)
        record_machine(run_dir, run_cfg)
        summary = {}
        for key, cfg in configs:
            log.info("== %s ==", key)
            summary[key] = run_shared(cfg, train)
            write_json(run_dir / "summary.json", summary)
        Console(width=140).print(summary_table(summary, str(run_cfg.get("schedule_name", ""))))
        if run_cfg.report:
            trust_config_dirs(search_dirs(overrides))   # the configs this run was made from
            log.info("report: %s", write_report(run_dir))
        else:
            log.info("no report (report=false): cogmap-report %s writes it", run_dir)
    return summary


@checked_group_choices
@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="config")
@report_errors
def main(cfg: DictConfig) -> dict:
    hc = HydraConfig.get()
    # Resolved here, in the job, so that every stage's config gets the same absolute path.
    share = cfg.get("share_stages_dir")
    # More config directories (a modality of one's own) hold for every stage's config too.
    searchpath = [o for o in hc.overrides.hydra if o.startswith("hydra.searchpath=")]
    overrides = [*hc.overrides.task, *searchpath]
    # (the job's config is the run's unless it names a stage's own keys, which each stage sets)
    run_cfg = cfg if own_overrides(list(hc.overrides.task)) == list(hc.overrides.task) else None
    return run_pipeline(Path(hc.runtime.output_dir), overrides,
                        str(Path(share).resolve()) if share else None, run_cfg)


if __name__ == "__main__":
    main()
