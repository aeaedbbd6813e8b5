"""How two-dimensional the internal states are (Section 3.3.1: "two independent components
found by ICA correspond to x and y coordinates of the robot").

Two measures: the participation ratio of h_t (the number of dimensions its variance effectively
spreads over; 2 for a flat 2-D sheet, up to 128 for isotropic noise) and the correlation of
chosen components with x and y."""
from __future__ import annotations

from itertools import permutations

import numpy as np

from cogmap.measures.probe import flat


def participation_ratio(states: np.ndarray) -> float:
    """(Σ λ)² / Σ λ² over the eigenvalues λ of the states' covariance."""
    eig = np.clip(np.linalg.eigvalsh(np.cov(flat(states), rowvar=False)), 0.0, None)
    return float(eig.sum() ** 2 / (eig ** 2).sum()) if eig.any() else 0.0


def correlations(components: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Pearson r of each component with x and with y: (n_components, 2). A constant column
    (no variance) correlates 0."""
    c, p = flat(components), flat(positions)
    c = c - c.mean(0)
    p = p - p.mean(0)
    norm = np.linalg.norm(c, axis=0)[:, None] * np.linalg.norm(p, axis=0)[None, :]
    return np.divide(c.T @ p, norm, out=np.zeros((c.shape[1], 2)), where=norm > 0)


def best_axes(components: np.ndarray, positions: np.ndarray) -> dict:
    """Which two components stand for x and y, and with which sign: the pair (i for x, j for y,
    i != j) that maximises |r(i, x)| + |r(j, y)|. ICA returns components in no order and with
    no sign, so this choice is needed before comparing them with the room.

    Returns x_component, y_component, signs (+1/-1 each, making both r positive), corr_x,
    corr_y (|r| after the choice) and the full correlation matrix."""
    r = correlations(components, positions)
    i, j = max(permutations(range(r.shape[0]), 2), key=lambda ij: abs(r[ij[0], 0]) + abs(r[ij[1], 1]))
    return {"x_component": int(i), "y_component": int(j),
            "signs": [1 if r[i, 0] >= 0 else -1, 1 if r[j, 1] >= 0 else -1],
            "corr_x": float(abs(r[i, 0])), "corr_y": float(abs(r[j, 1])),
            "correlations": r.tolist()}
