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


# --- how the read-out degrades without sensation ---------------------------------------------

# Bins of steps since the last unmasked input: 0, 1, 2-3, 4-7, ... (doubling, since with
# prob_mask 0.99 most steps are far from any input and the first few steps matter most).
GAP_EDGES = (0, 1, 2, 4, 8, 16, 32, 64, 128, 256)


def steps_since_input(keep: np.ndarray) -> np.ndarray:
    """(sequences, steps) bool, True where the step's input reached the LSTM -> for each step,
    how many steps ago the last input was (0 = this step's own input). Steps before any input
    are -1 (the first step is never masked, so with the project's masks there are none)."""
    keep = np.asarray(keep, dtype=bool)
    t = np.arange(keep.shape[1])
    last = np.maximum.accumulate(np.where(keep, t, -1), axis=1)
    return np.where(last >= 0, t - last, -1)


def probe_errors(probe: LinearRegression, states: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Euclidean read-out error of every (sequence, step), shaped (sequences, steps)."""
    pred = probe.predict(flat(states))
    return np.linalg.norm(pred - flat(positions), axis=1).reshape(np.shape(positions)[:-1])


def error_by_steps_since_input(states: np.ndarray, positions: np.ndarray, keep: np.ndarray,
                               edges=GAP_EDGES) -> dict:
    """Probe fitted on the first half of the sequences; its error on the second half, grouped
    by steps since the last unmasked input. Bins [edges[i], edges[i+1]) with no step are left
    out. Returns lists: from_step, to_step (exclusive), error (mean), count."""
    fit, test = halves(len(states))
    errors = probe_errors(fit_probe(states[fit], positions[fit]), states[test], positions[test])
    gaps = steps_since_input(keep[test])
    out = {"from_step": [], "to_step": [], "error": [], "count": []}
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (gaps >= lo) & (gaps < hi)
        if inside.any():
            out["from_step"].append(int(lo))
            out["to_step"].append(int(hi))
            out["error"].append(float(errors[inside].mean()))
            out["count"].append(int(inside.sum()))
    return out


# --- controls: what a probe scores when there is no map to read ------------------------------


def shuffled_probe(states: np.ndarray, positions: np.ndarray, seed: int = 0) -> dict:
    """split_probe after pairing every state with a random other step's position: the score of
    a probe that can only memorise (R² near 0, or below on held-out halves)."""
    p = flat(positions)
    shuffled = p[np.random.default_rng(seed).permutation(len(p))].reshape(np.shape(positions))
    return split_probe(states, shuffled)
