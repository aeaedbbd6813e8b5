"""cogmap-pipeline: pretrain -> extend hearing -> extend touch -> map -> navigate, into one run
directory, each stage starting from the previous stage's weights.

Each stage's config is composed exactly as `cogmap-train stage=... modality=...` would compose
it with the same overrides, so a pipeline stage and a lone stage are the same thing. Started again
on the same run directory, finished stages are skipped and an interrupted one resumes."""
from __future__ import annotations

import logging
from pathlib import Path

import hydra
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, open_dict
from rich.console import Console
from rich.table import Table

from cogmap.io import write_json
from cogmap.report import write_report
from cogmap.shared_stages import run_shared
from cogmap.train import CONFIG_PATH, checked_group_choices, report_errors, run_stage

log = logging.getLogger("cogmap")

# (summary key, stage, modality)
STEPS = [("pretrain", "pretrain", "vision"), ("extend_hearing", "extend", "hearing"),
         ("extend_touch", "extend", "touch"), ("map", "map", "map"),
         ("navigate", "navigate", "navigation")]
SHOWN = ["probe_r2", "probe_error", "pred_mse", "cross_modal_error", "error_mean", "error_std"]


def stage_config(overrides: list[str], stage: str, modality: str, stage_dir: Path,
                 init_from: Path | None, share_stages_dir: str | None = None) -> DictConfig:
    mine = [o for o in overrides if not o.split("=")[0].lstrip("+~") in ("stage", "modality",
                                                                         "init_from", "ckpt_path")]
    cfg = compose("config", overrides=[*mine, f"stage={stage}", f"modality={modality}"])
    with open_dict(cfg):
        cfg.paths.stage_dir = str(stage_dir)
        cfg.init_from = str(init_from) if init_from else None
        cfg.share_stages_dir = share_stages_dir
    return cfg


def summary_table(summary: dict) -> Table:
    table = Table(title="cogmap pipeline")
    table.add_column("stage")
    for key in SHOWN:
        table.add_column(key, justify="right")
    for stage, metrics in summary.items():
        table.add_row(stage, *(f"{metrics[k]:.3f}" if k in metrics else "" for k in SHOWN))
    return table


def run_pipeline(run_dir: Path, overrides: list[str], share_stages_dir: str | None = None) -> dict:
    summary, previous = {}, None
    for key, stage, modality in STEPS:
        log.info("== %s ==", key)
        cfg = stage_config(overrides, stage, modality, run_dir / key, previous, share_stages_dir)
        summary[key] = run_shared(cfg, run_stage)
        previous = run_dir / key / "model.pt"
        write_json(run_dir / "summary.json", summary)
    Console(width=140).print(summary_table(summary))
    log.info("report: %s", write_report(run_dir))
    return summary


@checked_group_choices
@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="config")
@report_errors
def main(cfg: DictConfig) -> dict:
    hc = HydraConfig.get()
    # Resolved here, in the job, so that every stage's config gets the same absolute path.
    share = cfg.get("share_stages_dir")
    return run_pipeline(Path(hc.runtime.output_dir), list(hc.overrides.task),
                        str(Path(share).resolve()) if share else None)


if __name__ == "__main__":
    main()
