"""The report's figures for one run, drawn by the report's own code (cogmap.analysis.run_figures),
as matplotlib Figures a notebook shows; Figure 11 and the predictions also for the trials and
walks of the user's choosing. A figure the run cannot draw is refused with the report's reason."""
from __future__ import annotations

from typing import TYPE_CHECKING

from matplotlib.figure import Figure

from cogmap.analysis import run_figures
from cogmap.analysis.measures import nav_endpoints
from cogmap.errors import CogmapError

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


def drawn(figure: tuple[Figure | None, str]) -> Figure:
    """The figure of a (figure, caption) the report's code drew; its caption's reason if none."""
    fig, caption = figure
    if fig is None:
        raise CogmapError(caption)
    return fig


def figure4(run: LoadedRun) -> Figure:
    """Figure 4: the held-out states of vision and of every modality learnt on its LSTM, in the
    2-IC space fitted on the vision states, colored by place."""
    return drawn(run_figures.figure4(run.saved))


def figure8(run: LoadedRun) -> Figure:
    """Figure 8: the map's held-out states in the same run's vision ICA space (panel (a) for a
    run with L_corr, (b) for ablation no_corr)."""
    return drawn(run_figures.figure8({run.saved.ablation: run.saved}))


def figure11(run: LoadedRun, trials: dict | None = None, shown: int = 5) -> Figure:
    """Figure 11 for the first `shown` trials: (a) the robot's paths in the room, (b) their
    states in the vision ICA space; trials: what run.navigate returned (default: the run's
    held-out trials, as the report draws them)."""
    if trials is None:
        return drawn(run_figures.figure11(run.saved, nav_endpoints(run.saved), shown))
    nav = {"nav_path": trials["path"], "nav_goal": trials["goal"], "nav_h": trials["h"]}
    return drawn(run_figures.figure11(run.saved, trials, shown, nav))


def prediction_figure(run: LoadedRun, modality: str, states: dict | None = None) -> Figure:
    """Actual and predicted inputs of `modality` along the first walk: of the run's held-out
    walks, or of `states` (what run.walk_states returned)."""
    if states is None:
        return drawn(run_figures.prediction_figure(modality, run.saved.modality(modality),
                                                   run.saved.name))
    return drawn(run_figures.prediction_figure(modality, states, run.saved.name, "given"))
