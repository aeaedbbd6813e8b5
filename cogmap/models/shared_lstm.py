"""The LSTM shared by all modalities, and the masking of its feature inputs.

Paper, Eq. 2: (h_t, c_t) = LSTM(Mask(f_t; prob_mask), m_t, h_{t-1}, c_{t-1}).
Feature and motion enter one fused nn.LSTM as a concatenated vector, so the
same weights serve whole-sequence prediction, step-by-step navigation, and the
one-step states of the correspondence loss (Eq. 5).
"""
import torch
from torch import nn

State = tuple[torch.Tensor, torch.Tensor]  # (h, c), each (B, hidden_size)


class SharedLSTM(nn.Module):
    def __init__(self, feature_size: int = 64, motion_size: int = 2, hidden_size: int = 128):
        super().__init__()
        self.feature_size = int(feature_size)
        self.motion_size = int(motion_size)
        self.hidden_size = int(hidden_size)
        self.lstm = nn.LSTM(self.feature_size + self.motion_size, self.hidden_size, batch_first=True)

    def reset_parameters(self) -> None:
        """Re-initialise the weights (the 'untrained LSTM' ablation of Sec. 4.3.1)."""
        self.lstm.reset_parameters()

    def forward(
        self, features: torch.Tensor, motions: torch.Tensor, state: State | None = None
    ) -> tuple[torch.Tensor, State]:
        """features (B, T, F), motions (B, T, M) -> h (B, T, H), final (h_n, c_n).

        `state` None starts from zeros.
        """
        # (motions may arrive as float64 from numpy data; the LSTM runs in the features' dtype)
        inputs = torch.cat([features, motions.to(features.dtype)], dim=-1)
        # nn.LSTM wants states with a leading (layers * directions) axis.
        hx = None if state is None else (state[0].unsqueeze(0), state[1].unsqueeze(0))
        h, (h_n, c_n) = self.lstm(inputs, hx)
        return h, (h_n.squeeze(0), c_n.squeeze(0))

    def step(
        self, features: torch.Tensor, motions: torch.Tensor, state: State | None = None
    ) -> tuple[torch.Tensor, State]:
        """One step: features (B, F), motions (B, M) -> h (B, H), (h, c)."""
        h, state = self(features.unsqueeze(1), motions.unsqueeze(1), state)
        return h.squeeze(1), state

    def run_on(self, state: State, steps: int) -> torch.Tensor:
        """h after `steps` more steps from `state` with no input and no motion (B, H); `steps`
        0: the state's own h."""
        return self.run_on_state(state, steps)[0]

    def run_on_state(self, state: State, steps: int) -> State:
        """(h, c) after `steps` more steps from `state` with no input and no motion; `steps` 0:
        `state` itself. One fused call: the inputs do not depend on the outputs."""
        if not steps:
            return state
        batch = state[0].shape[0]
        _, final = self(state[0].new_zeros(batch, steps, self.feature_size),
                        state[0].new_zeros(batch, steps, self.motion_size), state)
        return final

    def walk_in_the_dark(self, state: State, motion: torch.Tensor,
                         max_steps: int = 50) -> tuple[State, torch.Tensor]:
        """(h, c) after walking `motion` (B, M) from `state` with no input: path integration,
        each motion cut into the fewest equal steps of at most a unit (the robot's step; at
        most max_steps); and those numbers of steps (B,). Each item's state is its own,
        whatever else shares its batch."""
        steps = motion.detach().norm(dim=-1).ceil().clamp(1, max_steps).long()
        return self.run_each(state, motion / steps[:, None], steps), steps

    def run_each(self, state: State, motion: torch.Tensor, steps: torch.Tensor) -> State:
        """(h, c) after item b took steps[b] steps of motion[b] (B, M) with no input."""
        h, c = state
        no_input = h.new_zeros(len(h), self.feature_size)
        for t in range(int(steps.max())):
            moving = (t < steps)[:, None]
            _, (h_next, c_next) = self.step(no_input, motion, (h, c))
            h, c = torch.where(moving, h_next, h), torch.where(moving, c_next, c)
        return h, c

    def one_step_state(self, features: torch.Tensor) -> State:
        """(h, c) after one step from the zero state with zero motion (h_p of Eq. 5)."""
        zero_motion = features.new_zeros(features.shape[0], self.motion_size)
        return self.step(features, zero_motion)[1]

    def held_state(self, features: torch.Tensor, steps: int = 1) -> State:
        """(h, c) after each of the features (N, F) was seen for `steps` steps with zero
        motion, from the zero state; steps 1: one_step_state."""
        if steps <= 1:
            return self.one_step_state(features)
        _, state = self(features[:, None].expand(-1, steps, -1),
                        features.new_zeros(len(features), steps, self.motion_size))
        return state


def sample_keep_mask(
    batch: int,
    steps: int,
    prob_mask: float | torch.Tensor,
    generator: torch.Generator | None = None,
    device: torch.device | str | None = None,
) -> torch.Tensor:
    """Which features reach the LSTM: bool (batch, steps), True = given.

    Each step's whole feature vector is hidden with probability `prob_mask`,
    except at step 0, which is always given so the LSTM knows where it starts
    (Sec. 3.1). prob_mask may also be a (batch,) tensor, each sequence's own rate, or a
    (batch, steps) one, each step's own.
    """
    rate = torch.as_tensor(prob_mask, dtype=torch.float32)
    if not bool(((rate >= 0.0) & (rate <= 1.0)).all()):  # also rejects NaN
        raise ValueError(f"prob_mask must be in [0, 1], got {prob_mask}")
    if rate.ndim:
        prob_mask = rate.to(device).reshape(batch, -1)
    # rand is in [0, 1): prob 0 keeps everything, prob 1 hides everything.
    keep = torch.rand(batch, steps, generator=generator, device=device) >= prob_mask
    keep[:, 0] = True
    return keep
