"""A position probe fitted on vision states, to read place out of any states: the report's
cross-modal read-out ("map read with the vision probe"), for states of the user's choosing."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from sklearn.linear_model import LinearRegression

from cogmap.analysis.measures import reference_vision
from cogmap.errors import CogmapError
from cogmap.measures.probe import fit_probe, flat, halves, score_probe

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


class PositionProbe:
    """A linear read-out of place (x, y) from internal states, as every probe of the report."""

    def __init__(self, regression: LinearRegression):
        self.regression = regression

    def read(self, states: np.ndarray) -> np.ndarray:
        """States (..., H) -> the positions they read as (..., 2)."""
        states = np.asarray(states)
        return self.regression.predict(flat(states)).reshape(*states.shape[:-1], 2)

    def score(self, states: np.ndarray, positions: np.ndarray) -> dict[str, float]:
        """States (..., H) against their true positions (..., 2): R² of the read-out and its
        mean Euclidean error in room units ({"r2", "error"})."""
        return score_probe(self.regression, states, positions)


def position_probe(run: LoadedRun, states: np.ndarray | None = None,
                   positions: np.ndarray | None = None) -> PositionProbe:
    """A probe fitted on vision states (..., H) and their positions (..., 2), e.g. walk_states'
    h and positions; by default on the first half of the vision walks the run saved (the map
    stage's, else pretraining's): the half the report's cross-modal probe is fitted on, so
    that the second half and every other modality's saved states stay held out."""
    if states is None:
        ref = reference_vision(run.saved, "map")
        if ref is None:
            raise CogmapError(f"{run.path} saved no vision states: pass states= and positions= "
                              f"(e.g. of run.walk_states('vision'))")
        fit, _ = halves(len(ref["h"]))
        states, positions = ref["h"][fit], ref["positions"][fit]
    return PositionProbe(fit_probe(states, positions))
