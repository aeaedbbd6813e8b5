"""The ICA space of Figures 4, 8, 9 and 11: FastICA fitted on the vision states h_t^vision;
the states of every other modality (hearing, touch, map, navigation) are projected into that
same space, so a shared map shows as states of one place landing in one spot.

The components are then ordered and signed so that the first follows x and the second y
(chosen on the vision states, once, and applied to every modality). The paper inverts the
first component's axis for the same reason: to compare the picture with the room's color map.
A modality whose states use the space differently (e.g. a mirrored map) stays mirrored."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.decomposition import PCA, FastICA
from sklearn.exceptions import ConvergenceWarning

from cogmap.analysis.dimensionality import best_axes, correlations
from cogmap.measures.probe import flat


# E[log cosh(v)] for v ~ N(0, 1): FastICA's contrast function's value on a Gaussian.
GAUSSIAN_LOGCOSH = 0.3745672075


@dataclass
class ICASpace:
    whitening: PCA      # the states' principal components, scaled to unit variance
    ica: FastICA        # the rotation of those into independent components
    order: list[int]    # component indices, the x-like and y-like ones first
    signs: list[int]    # +1/-1 per reordered component
    axes: dict          # best_axes() of the fitted (vision) states
    converged: bool

    def project(self, states: np.ndarray) -> np.ndarray:
        """States (..., 128) -> oriented components (..., n_components)."""
        states = np.asarray(states)
        ics = self.ica.transform(self.whitening.transform(flat(states)))
        ics = ics[:, self.order] * np.asarray(self.signs)
        return ics.reshape(*states.shape[:-1], len(self.order))

    def axis_correlations(self, states: np.ndarray, positions: np.ndarray) -> dict:
        """Signed r of the first oriented component with x and the second with y: near +1 when
        these states sit where the vision states of the same place do, near -1 when mirrored."""
        r = correlations(self.project(states)[..., :2], positions)
        return {"corr_x": float(r[0, 0]), "corr_y": float(r[1, 1])}


def non_gaussianity(components: np.ndarray) -> float:
    """FastICA's own contrast (log cosh): how far the unit-variance components are from
    Gaussian, summed over components. Larger is more independent."""
    return float(((np.log(np.cosh(components)).mean(0) - GAUSSIAN_LOGCOSH) ** 2).sum())


def fit_ica(states: np.ndarray, positions: np.ndarray, n_components: int = 2,
            seed: int = 0, restarts: int = 4) -> ICASpace:
    """FastICA on (…, 128) states, oriented by their positions (see module docstring).

    From one random start FastICA can stop at a poor optimum, such as a sheet's two diagonals
    where other starts find its sides (docs/findings.md). So it starts `restarts` times on the
    same whitened states and keeps the most independent solution by its own contrast, never by
    the positions, which only orient it."""
    x = flat(states)
    whitening = PCA(n_components, whiten=True, random_state=seed).fit(x)
    z = whitening.transform(x)
    best = None
    for k in range(restarts):
        ica = FastICA(n_components, whiten=False, max_iter=2000, random_state=seed + k)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            ics = ica.fit_transform(z)
        converged = not any(issubclass(w.category, ConvergenceWarning) for w in caught)
        score = non_gaussianity(ics)
        if best is None or score > best[0]:
            best = (score, ica, ics, converged)
    _, ica, ics, converged = best
    axes = best_axes(ics, flat(positions))
    xy = [axes["x_component"], axes["y_component"]]
    order = xy + [k for k in range(n_components) if k not in xy]
    signs = axes["signs"] + [1] * (n_components - 2)
    return ICASpace(whitening, ica, order, signs, axes, converged)
