"""The internal states of places: what the LSTM holds after it has seen a place's frame once,
from the zero state with no motion (the one-step state of Eq. 5, which L_corr compares across
modalities and navigation starts from), or seen and settled as navigation's goal state is."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch

from cogmap.api import inputs
from cogmap.method.pairs import state_from_pair

if TYPE_CHECKING:
    from cogmap.api.load import LoadedRun


@torch.no_grad()
def place_states(run: LoadedRun, modality: str, positions, settled: bool = False) -> np.ndarray:
    """States h (N, H) of the places positions (N, 2) as `modality` (the map included) senses
    them: one-step, or with settled=True formed as the navigate stage forms its goal state (the
    frame seen goal_feed_steps steps, then goal_settle_steps steps without input; or a map frame
    read from the nearest correspondence place where the stage's goal_route says so)."""
    where = inputs.places("positions", positions, run.room)
    frames = inputs.sensed(run, modality, where)
    if not settled:
        return run.net.settled_state(modality, frames).numpy()
    navigate = run.module("navigate")
    if modality == "map" and navigate.method.goal_route == "from_pair":
        state = state_from_pair(run.net, "map", frames, navigate.pair_vision, navigate.pair_map,
                                navigate.gain)
        return navigate.settle(state).numpy()
    return run.net.settled_state(modality, frames, navigate.method.goal_feed_steps,
                                 navigate.method.goal_settle_steps).numpy()
