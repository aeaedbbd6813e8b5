"""The report's table of the map under other walks and mask rates (cogmap/api/generalisation.py),
for each modality a sensing stage learnt on the shared LSTM (vision, hearing, touch, one's own)."""
from __future__ import annotations

import logging

from cogmap.analysis.rundir import Run
from cogmap.config.modalities import learnt_by
from cogmap.errors import CogmapError

log = logging.getLogger("cogmap")


def walk_tables(run: Run) -> dict[str, dict] | None:
    """{modality: its table}, or None where the run cannot be loaded whole (a stage not
    finished, no saved vision states)."""
    from cogmap.api.generalisation import walk_generalisation   # (the API reads analysis too)
    from cogmap.api.load import load_run
    try:
        loaded = load_run(run.path)
        probe = loaded.position_probe()   # one probe reads them all
        return {m: walk_generalisation(loaded, m, probe=probe)
                for m in learnt_by(run.config.modalities, "pretrain", "extend")
                if m in loaded.modalities}
    except CogmapError as err:
        log.info("report: no table of other walks for %s (%s)", run.path, err)
        return None
