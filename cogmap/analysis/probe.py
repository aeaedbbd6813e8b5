"""Linear read-out of position from internal states: how much of a map the states hold.

States and positions come as (sequences, steps, ...). A probe is fitted on one half of the
held-out sequences and scored on the other, so it measures what generalises across walks, not
what it memorised of one."""
from __future__ import annotations

import numpy as np
from sklearn.linear_model import LinearRegression
from sklearn.metrics import r2_score


def flat(a: np.ndarray) -> np.ndarray:
    """(sequences, steps, d) -> (sequences * steps, d)."""
    return np.asarray(a).reshape(-1, np.asarray(a).shape[-1])


def fit_probe(states: np.ndarray, positions: np.ndarray) -> LinearRegression:
    return LinearRegression().fit(flat(states), flat(positions))


def score_probe(probe: LinearRegression, states: np.ndarray, positions: np.ndarray) -> dict:
    """R² of the position read-out and its mean Euclidean error in room units."""
    p, pred = flat(positions), probe.predict(flat(states))
    return {"r2": float(r2_score(p, pred)),
            "error": float(np.linalg.norm(pred - p, axis=1).mean())}


def halves(n: int) -> tuple[slice, slice]:
    return slice(0, n // 2), slice(n // 2, n)


def split_probe(states: np.ndarray, positions: np.ndarray) -> dict:
    """Fit on the first half of the sequences, score on the second half."""
    fit, test = halves(len(states))
    return score_probe(fit_probe(states[fit], positions[fit]), states[test], positions[test])


def cross_probe(ref_states: np.ndarray, ref_positions: np.ndarray,
                states: np.ndarray, positions: np.ndarray) -> dict:
    """A probe fitted on one modality's states (first half) read out on another's (second half):
    how well the two share one map."""
    fit, _ = halves(len(ref_states))
    _, test = halves(len(states))
    return score_probe(fit_probe(ref_states[fit], ref_positions[fit]), states[test],
                       positions[test])
