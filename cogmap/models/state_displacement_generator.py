"""A Gen^m whose motions are a linear read-out of how the one-step state moved (ours).

    m_t = g A (h_p(f_{t+1}) - h_p(f_t)),   h_p(f) = LSTM(f, 0) (the one-step state of Eq. 5).

The correspondence loss pulls the one-step map states onto the one-step vision states, and
those lie on a sheet that a linear probe reads as place. A difference of them is then about
linear in the displacement, so the motions are displacements once A, two rows of 128 weights,
is found; DisplacementMotionGenerator's MLP read-out must first unfold a place code of its own,
which it does on some seeds only. The motions of a walk still sum to a function of its first and
last frames, whatever A is.

The gain g is set once, from the first walks the generator sees, so that its first motions are
about one unit long, as the robot's steps were when the LSTM learnt to integrate them: one-step
states move by about a tenth per unit, and with A at its usual initial size the motions would
start twenty times too short and take Adam most of the stage to grow. g is a buffer, saved with
the weights (a data-dependent initialisation, as in weight normalisation).
CogMap.generate_motions hands over the states (`reads`).
"""
import torch
from torch import nn


class StateDisplacementMotionGenerator(nn.Module):
    reads = "one_step_state"   # what CogMap.generate_motions passes in place of the features

    def __init__(self, feature_size: int = 64, hidden_size: int = 128, motion_size: int = 2):
        super().__init__()
        self.read_out = nn.Linear(int(hidden_size), int(motion_size), bias=False)
        self.register_buffer("gain", torch.zeros(()))   # 0: not set yet

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        """One-step states (B, T + 1, H) of the unmasked frames -> motions (B, T, M)."""
        if states.shape[1] < 2:
            raise ValueError("need at least two states to generate one motion")
        place = self.read_out(states)
        motions = place[:, 1:] - place[:, :-1]
        if not self.gain:
            with torch.no_grad():
                self.gain.fill_(1.0 / motions.pow(2).sum(-1).mean().sqrt().clamp_min(1e-8))
        return self.gain * motions
