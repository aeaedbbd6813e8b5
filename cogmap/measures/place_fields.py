"""Spatial tuning of single units: rate maps over the room, Skaggs spatial information, place
fields, and a shuffled control, as place-cell studies (and RatInABox / pRNN users) report them.

Pure numpy (scipy.ndimage for the fields' connected regions): states and positions in, plain
arrays and floats out. Maps are indexed [unit, y bin, x bin], the row growing with y, so that
imshow(map, origin="lower", extent=extent) draws them the right way up, as room_grid does.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage


def extent(half_size: float = 10.0) -> np.ndarray:
    """The room [-half_size, half_size]² as imshow's extent (left, right, bottom, top)."""
    return np.array([-half_size, half_size, -half_size, half_size], dtype=float)


def bin_index(positions: np.ndarray, bins: int, half_size: float) -> np.ndarray:
    """Flat bin (y * bins + x) of each position (N, 2); a place on the room's edge (or past it,
    by float rounding) falls in the edge bin."""
    cell = np.floor((np.asarray(positions, dtype=float) + half_size) / (2 * half_size) * bins)
    cell = np.clip(cell, 0, bins - 1).astype(np.int64)
    return cell[:, 1] * bins + cell[:, 0]


def rate_maps(states: np.ndarray, positions: np.ndarray, bins: int = 20,
              half_size: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Each unit's mean activity in each bin of a bins x bins grid over [-half_size, half_size]².

    states (N, H) or (B, T, H) with their places, positions (N, 2) or (B, T, 2), room units.
    Returns maps (H, bins, bins), NaN in bins no sample visited, and occupancy (bins, bins),
    the number of samples in each bin (it sums to N, or B * T)."""
    states = np.asarray(states, dtype=float)
    states = states.reshape(-1, states.shape[-1])
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    if len(states) != len(positions):
        raise ValueError(f"states {len(states)} samples, positions {len(positions)}: one place "
                         f"per state")
    where, size = bin_index(positions, bins, half_size), bins * bins
    occupancy = np.bincount(where, minlength=size).astype(float)
    sums = np.stack([np.bincount(where, weights=unit, minlength=size) for unit in states.T])
    with np.errstate(invalid="ignore", divide="ignore"):
        maps = np.where(occupancy > 0, sums / occupancy, np.nan)
    return maps.reshape(-1, bins, bins), occupancy.reshape(bins, bins)


def spatial_information(rate_map: np.ndarray, occupancy: np.ndarray) -> np.ndarray:
    """Skaggs et al. (1993) information, bits per spike-equivalent:
    sum_i p_i (r_i / r) log2(r_i / r) over visited bins i, p_i the share of time in bin i and
    r = sum_i p_i r_i the mean rate.

    The formula needs rates >= 0 and an LSTM's h lies in (-1, 1), so each unit's map is first
    shifted to start at zero (its minimum over visited bins subtracted): the information of how
    far above its lowest level the unit is where. A constant unit has 0 bits.

    rate_map (bins, bins) or (H, bins, bins); returns a float or (H,)."""
    rate_map = np.asarray(rate_map, dtype=float)
    flat = rate_map.reshape(-1, rate_map.shape[-2] * rate_map.shape[-1])
    visited = np.asarray(occupancy).ravel() > 0
    p = np.asarray(occupancy, dtype=float).ravel()[visited]
    p = p / p.sum()
    rate = flat[:, visited]
    rate = rate - rate.min(axis=1, keepdims=True)
    mean = rate @ p
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = rate / mean[:, None]
        terms = np.where(rate > 0, p * ratio * np.log2(ratio), 0.0)
    info = np.where(mean > 0, terms.sum(axis=1), 0.0)
    return info.reshape(rate_map.shape[:-2]) if rate_map.ndim > 2 else float(info[0])


def place_fields(rate_map: np.ndarray, threshold: float = 0.5, floor: float = 50.0,
                 min_bins: int = 4, max_share: float = 0.5,
                 half_size: float = 10.0) -> dict[str, list]:
    """Each unit's place fields: connected regions (4-connectivity) of visited bins whose rate is
    above `threshold` of the way from the unit's floor to its peak, at least `min_bins` bins and
    at most `max_share` of the visited bins (a unit up over half the room has a broad tuning,
    not a field).

    The floor is the `floor`-th percentile of the unit's visited bins (default the median,
    its level over most of the room), not its minimum: measured from the minimum, a unit of pure
    noise has half its bins above the half-way line and many chance "fields"; measured from its
    median, the few chance bins above it rarely join into `min_bins` bins.

    rate_map (bins, bins) or (H, bins, bins), NaN where unvisited. Returns lists, one entry per
    unit: "count" (ints), "sizes" (arrays of field areas, room units²) and "centres" (arrays
    (k, 2) of each field's centre of mass above the floor, room units)."""
    maps = np.asarray(rate_map, dtype=float)
    maps = maps.reshape(-1, *maps.shape[-2:])
    bins = maps.shape[-1]
    side = 2 * half_size / bins
    centre = -half_size + side * (np.arange(bins) + 0.5)   # bin centres, x and y alike
    out = {"count": [], "sizes": [], "centres": []}
    for unit in maps:
        visited = ~np.isnan(unit)
        sizes, centres = [], []
        if visited.any():
            level = np.percentile(unit[visited], floor)
            height = np.nanmax(unit) - level
            above = visited & (unit - level > threshold * height) & (height > 0)
            labels, k = ndimage.label(above)   # the default structure: 4-connectivity
            for label in range(1, k + 1):
                field = labels == label
                if min_bins <= field.sum() <= max_share * visited.sum():
                    weight = np.where(field, unit - level, 0.0)
                    rows, cols = np.nonzero(field)
                    w = weight[rows, cols]
                    sizes.append(field.sum() * side * side)
                    centres.append([centre[cols] @ w / w.sum(), centre[rows] @ w / w.sum()])
        out["count"].append(len(sizes))
        out["sizes"].append(np.array(sizes, dtype=float))
        out["centres"].append(np.array(centres, dtype=float).reshape(-1, 2))
    return out


def shuffled(states: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """States cut loose from their places: walks (B, T, H) each rolled along time by its own
    random offset in [1, T) (each unit keeps its dynamics and its co-activity with the others,
    only where it happens is lost); samples (N, H) permuted."""
    states = np.asarray(states)
    if states.ndim == 3 and states.shape[1] > 1:
        B, T = states.shape[:2]
        offset = rng.integers(1, T, size=B)
        steps = (np.arange(T)[None, :] - offset[:, None]) % T
        return states[np.arange(B)[:, None], steps]
    flat = states.reshape(-1, states.shape[-1])
    return flat[rng.permutation(len(flat))]


def field_summary(maps: np.ndarray, half_size: float) -> dict[str, np.ndarray]:
    """Fields per unit and their mean size (NaN for a unit with none)."""
    fields = place_fields(maps, half_size=half_size)
    return {"fields": np.array(fields["count"]),
            "field_size": np.array([s.mean() if len(s) else np.nan for s in fields["sizes"]])}


def tuning_statistics(states: np.ndarray, positions: np.ndarray, bins: int = 20,
                      half_size: float = 10.0, shuffles: int = 20, seed: int = 0) -> dict:
    """The spatial tuning of every unit against a shuffled control of the same states.

    states (N, H) or walks (B, T, H), positions (..., 2). Per unit (H,): "info" (bits),
    "fields" and "field_size" (room units², NaN without a field), "shuffle_info_95" (the 95th
    percentile of its info over `shuffles` shuffles, see `shuffled`, taken as the shuffle at or
    above it) and "tuned" (its info above that: a unit of noise is tuned with probability
    <= 5 %). Summary floats: "share_with_field", "mean_info", "share_tuned" and "share_place_units"
    (tuned and with a field); the control's "shuffle_share_with_field" and "shuffle_mean_info"
    (averaged over shuffles). Also the units' "maps" and the "occupancy"."""
    states = np.asarray(states, dtype=float)
    maps, occupancy = rate_maps(states, positions, bins, half_size)
    info = spatial_information(maps, occupancy)
    own = field_summary(maps, half_size)
    rng = np.random.default_rng(seed)
    null_info, null_share = [], []
    for _ in range(shuffles):
        null_maps, _ = rate_maps(shuffled(states, rng), positions, bins, half_size)
        null_info.append(spatial_information(null_maps, occupancy))
        null_share.append(np.mean(field_summary(null_maps, half_size)["fields"] > 0))
    null_info = np.array(null_info).reshape(shuffles, len(info))
    # the shuffle at or above the 95 % point, not between two: interpolated, a unit of noise
    # would beat 20 shuffles' "95th percentile" 2 times in 21 (beating their top one, 1 in 21)
    info_95 = (np.percentile(null_info, 95, axis=0, method="higher") if shuffles
               else np.full(len(info), np.nan))
    tuned = info > info_95
    return {"info": info, **own, "shuffle_info_95": info_95, "tuned": tuned,
            "share_with_field": float(np.mean(own["fields"] > 0)),
            "mean_info": float(np.mean(info)),
            "share_tuned": float(np.mean(tuned)),
            "share_place_units": float(np.mean(tuned & (own["fields"] > 0))),
            "shuffle_share_with_field": float(np.mean(null_share)) if shuffles else float("nan"),
            "shuffle_mean_info": float(null_info.mean()) if shuffles else float("nan"),
            "maps": maps, "occupancy": occupancy}
