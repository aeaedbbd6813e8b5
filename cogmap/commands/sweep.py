"""A Hydra callback that ends every multirun of cogmap-pipeline with the sweep's report
(seeds aggregated, ablations side by side): `cogmap-report` run on the sweep directory."""
from __future__ import annotations

import logging
from pathlib import Path

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

log = logging.getLogger("cogmap")


class SweepReport(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        if config.hydra.job.name != "pipeline":
            return  # a sweep of single stages has no pipeline runs to report on
        from cogmap.commands.report import write_report  # heavy imports only when a sweep ends
        try:
            log.info("sweep report: %s", write_report(Path(config.hydra.sweep.dir)))
        except Exception as err:  # the runs are done and kept; a report can be made later
            log.error("no sweep report (%s); run cogmap-report %s", err, config.hydra.sweep.dir)
