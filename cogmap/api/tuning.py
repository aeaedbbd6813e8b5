"""The spatial tuning of the LSTM's units (cogmap.measures.place_fields) along fresh walks:
rate maps, place-field statistics against a shuffled control, and a figure of the most
spatially informative units' maps. Any modality the run learnt, or "map" for the map's states.

The walks are random-destination walks from uniform starts, drawn from default_rng(seed): a
stream apart from every split the stages trained and tested on (cogmap.data.generate.rng_for),
so the maps are of held-out walks. Uniform starts cover the room evenly whatever the modality
(touch's training walks start on the bumps)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from cogmap.analysis.figures import figure_rate_maps
from cogmap.errors import CogmapError
from cogmap.measures import place_fields as fields

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


def tuning_states(run: LoadedRun, modality: str = "vision", n: int = 100,
                  steps: int | None = None, seed: int = 0, mask=None) -> dict[str, np.ndarray]:
    """h (n, T, H) and the places they stand for, positions (n, T, 2), along n walks of `steps`
    steps (default the run's data.steps), masked as run.walk_states masks (None: at the rate
    the modality was trained with)."""
    positions, motions = run.draw_walks(n, steps, seed)
    return run.walk_states(modality, positions, motions, mask=mask, seed=seed)


def chosen_units(units, hidden: int) -> np.ndarray:
    """units: None (all) or indices into the LSTM's H units."""
    chosen = np.arange(hidden) if units is None else np.asarray(units, dtype=int).ravel()
    if chosen.size == 0 or chosen.min() < -hidden or chosen.max() >= hidden:
        raise CogmapError(f"units={units!r}: indices into the LSTM's {hidden} units")
    return chosen % hidden


def rate_maps(run: LoadedRun, modality: str = "vision", units=None, bins: int = 20, n: int = 100,
              steps: int | None = None, seed: int = 0, mask=None) -> dict[str, np.ndarray]:
    """Each unit's mean activity over a bins x bins grid of the room along n held-out walks.

    Returns maps (U, bins, bins), NaN where no walk went, rows growing with y (draw with
    imshow(origin="lower", extent=extent)); occupancy (bins, bins), samples per bin; units
    (U,), which units the maps are of; extent (4,), the room [-h, h]²."""
    states = tuning_states(run, modality, n, steps, seed, mask)
    chosen = chosen_units(units, states["h"].shape[-1])
    half = run.room.half_size
    maps, occupancy = fields.rate_maps(states["h"][..., chosen], states["positions"], bins, half)
    return {"maps": maps, "occupancy": occupancy, "units": chosen, "extent": fields.extent(half)}


def place_fields(run: LoadedRun, modality: str = "vision", bins: int = 20, n: int = 100,
                 steps: int | None = None, seed: int = 0, shuffles: int = 20, mask=None) -> dict:
    """cogmap.measures.place_fields.tuning_statistics of every unit along n held-out walks:
    per unit its spatial information (bits), fields and mean field size (room units²), whether
    it beats the 95th percentile of its own shuffles (each walk's states rolled in time); the
    shares of units with a field, tuned, and both, and the same for the shuffled control."""
    states = tuning_states(run, modality, n, steps, seed, mask)
    return {**fields.tuning_statistics(states["h"], states["positions"], bins,
                                       run.room.half_size, shuffles, seed),
            "extent": fields.extent(run.room.half_size)}


def rate_map_figure(run: LoadedRun, modality: str = "vision", units=16, bins: int = 20,
                    n: int = 100, steps: int | None = None, seed: int = 0, mask=None,
                    columns: int | None = None) -> Figure:
    """A grid of rate maps, the most spatially informative first, each titled with its unit
    and bits: of the `units` units with most information (an int), or of the units given
    (indices), sorted (cogmap.analysis.figures.figure_rate_maps)."""
    maps = rate_maps(run, modality, None, bins, n, steps, seed, mask)
    if isinstance(units, (int, np.integer)) and not isinstance(units, bool):
        if units < 1:
            raise CogmapError(f"units={units}: how many units to draw, >= 1")
        chosen = units
    else:
        chosen = chosen_units(units, maps["maps"].shape[0])
    return figure_rate_maps(run.room, maps["maps"], maps["occupancy"], maps["extent"], chosen,
                            f"{modality} rate maps ({n} walks, {bins}x{bins} bins), by spatial "
                            f"information", columns)
