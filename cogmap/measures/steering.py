"""Is the goal where L_nav is lowest? A reference Gen^nav that steers by a probe of place.

Gen^nav is one linear layer on h_goal - h_t (with tanh), and so is a linear probe of place: with
weights gain x the probe's coefficients and no bias, m_t = tanh(gain (read(h_goal) - read(h_t))),
a motion straight towards the goal as the probe reads it. Run through the same internal
simulation and the same test in the room as the trained Gen^nav, it tells two cases apart:
- it ends nearer the goal than the trained one, at a higher L_nav: the loss's minimum is not at
  the goal, and training harder would make navigation worse;
- both reach about the same L_nav: the trained Gen^nav found what the loss asks for, and its
  error in the room is what this LSTM and these goal states allow.
"""
from __future__ import annotations

import numpy as np
import torch

from cogmap.models.navigation import NavigationModule


def probe_steering(coef: np.ndarray, gain: float) -> NavigationModule:
    """A Gen^nav with weights gain * coef (coef: the probe's (motion_size, hidden_size)
    coefficients, from states to place) and no bias."""
    coef = np.asarray(coef, dtype=np.float32)
    navigator = NavigationModule(hidden_size=coef.shape[1], motion_size=coef.shape[0])
    with torch.no_grad():
        navigator.to_motion.weight.copy_(torch.as_tensor(gain * coef))
        navigator.to_motion.bias.zero_()
    return navigator.requires_grad_(False)
