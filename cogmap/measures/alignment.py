"""Where one modality's states sit relative to vision's, beyond the cross-modal probe's one number.

A vision-fitted probe can fail on map states for two different reasons: the map states hold
place on the vision states' own sheet but distorted (shrunk, shifted, turned), or they hold it
somewhere the vision probe does not look. Two measures tell them apart:

- the vision probe's 2-D read-out of the states, refitted affinely to the true positions (fit on
  one half of the sequences, scored on the other): R² near 1 means the read-out is an affine
  copy of place (a distortion that the 4 correspondence pairs could, in principle, undo); near 0
  means the vision probe sees no place in these states at all;
- off-sheet distance: the median distance from each state to its nearest vision state, over the
  vision states' median distance to their own nearest neighbour (1: on vision's sheet, as
  densely as vision itself; much more: beside it). Each median is over at most QUERIES states
  spread evenly through the walks, each against every vision state: the medians of all 40,000
  held-out states took seconds more and differ by about a percent.
"""
from __future__ import annotations

import numpy as np
from sklearn.linear_model import LinearRegression
from sklearn.neighbors import NearestNeighbors

from cogmap.measures.probe import fit_probe, flat, halves, score_probe

QUERIES = 5000   # states whose nearest vision state is sought, per median


def sheet_alignment(ref_states: np.ndarray, ref_positions: np.ndarray, states: np.ndarray,
                    positions: np.ndarray) -> dict[str, float]:
    """ref_* (vision) and states/positions (another modality) as (sequences, steps, ...)."""
    fit, test = halves(len(states))
    ref_fit, _ = halves(len(ref_states))
    probe = fit_probe(ref_states[ref_fit], ref_positions[ref_fit])
    readout = probe.predict(flat(states)).reshape(*states.shape[:2], 2)
    affine = LinearRegression().fit(flat(readout[fit]), flat(positions[fit]))
    scored = score_probe(affine, readout[test], positions[test])
    ref = flat(ref_states)
    neighbours = NearestNeighbors(n_neighbors=2).fit(ref)
    ref_spacing = np.median(neighbours.kneighbors(spread(ref))[0][:, 1])   # [:, 0]: itself
    distance = np.median(neighbours.kneighbors(spread(flat(states)), n_neighbors=1)[0][:, 0])
    return {"vision_readout_affine_r2": scored["r2"],
            "vision_readout_affine_error": scored["error"],
            "off_sheet_ratio": float(distance / max(ref_spacing, 1e-12))}


def spread(rows: np.ndarray, n: int = QUERIES) -> np.ndarray:
    """At most n of the rows, evenly spaced (all of them if there are no more)."""
    return rows if len(rows) <= n else rows[np.linspace(0, len(rows) - 1, n).round().astype(int)]
