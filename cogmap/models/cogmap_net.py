"""CogMap: the whole network of every stage, so one state dict carries over.

Per modality s an encoder Enc^s and a decoder Dec^s around the shared LSTM,
plus the motion generator Gen^m (map stage) and navigation module Gen^nav.
Prediction (Eqs. 1-3), with t = 0 .. T-1 here:

    f_t = Enc(x_t),  (h_t, c_t) = LSTM(Mask(f_t), m_t, h_{t-1}, c_{t-1}),  x̂_{t+1} = Dec(h_t).
"""
from collections.abc import Mapping

import torch
from torch import nn

from .motion_generator import MotionGenerator
from .navigation import NavigationModule
from .shared_lstm import SharedLSTM, State


class CogMap(nn.Module):
    """Encoders and decoders are keyed by modality ('vision', 'hearing', 'touch', 'map', any
    other the config declares: conf/modalities/).

    BatchNorm caveat: in training mode `predict` runs the encoder on the kept
    frames only, so the encoder's batch statistics are those of the kept frames;
    `predict_naive` encodes every frame and zeroes the masked features after, so
    its statistics include frames the LSTM never sees. `predict(encode_all=True)`
    is the naive function (the paper's), with the fused LSTM. In eval mode
    (running statistics) all three are the same function. The kept frames are
    about half first steps, never masked: fine where a walk's first frame is
    like any other (vision), not where it is not (touch walks start on a bump),
    hence `encode_all` (conf/modalities). Training-mode BN also needs more than one
    kept frame per batch, which step 0 guarantees for batch size > 1.
    """

    def __init__(
        self,
        lstm: SharedLSTM,
        encoders: Mapping[str, nn.Module],
        decoders: Mapping[str, nn.Module],
        motion_generator: MotionGenerator,
        navigator: NavigationModule,
    ):
        super().__init__()
        self.lstm = lstm
        # A plain dict copy: Hydra may hand over a DictConfig holding the modules.
        self.encoders = nn.ModuleDict({str(k): v for k, v in encoders.items()})
        self.decoders = nn.ModuleDict({str(k): v for k, v in decoders.items()})
        self.motion_generator = motion_generator
        self.navigator = navigator

    # --- single frames -------------------------------------------------------

    def encode(self, modality: str, x: torch.Tensor) -> torch.Tensor:
        """Frames (N, *shape) -> features (N, F)."""
        return self.encoders[modality](x)

    def decode(self, modality: str, h: torch.Tensor) -> torch.Tensor:
        """LSTM states (N, H) -> predicted frames (N, *shape)."""
        return self.decoders[modality](h)

    def state_of(self, modality: str, x: torch.Tensor) -> State:
        """(h, c) = LSTM(Enc(x), 0): unmasked, zero motion, from zeros (Eq. 5)."""
        return self.lstm.one_step_state(self.encode(modality, x))

    def held_state(self, modality: str, x: torch.Tensor, steps: int = 1) -> State:
        """(h, c) after the frames x (N, *shape) were each seen for `steps` steps with zero
        motion, from zeros; steps 1: state_of (Eq. 5)."""
        return self.lstm.held_state(self.encode(modality, x), steps)

    def settled_state(self, modality: str, x: torch.Tensor, feed_steps: int = 1,
                      settle_steps: int = 0) -> torch.Tensor:
        """h (N, H) after the frames x (N, *shape) were each seen for feed_steps steps (zero
        motion, from zeros), then run on for settle_steps steps with no input and no motion:
        the navigate stage's goal state; feed 1 and settle 0: state_of's h (Eq. 5)."""
        return self.lstm.run_on(self.held_state(modality, x, feed_steps), settle_steps)

    # --- sequence prediction -------------------------------------------------

    def masked_features(self, modality: str, frames: torch.Tensor, keep: torch.Tensor,
                        encode_all: bool = False) -> torch.Tensor:
        """Mask(Enc(x_t)) for frames (B, T, *shape), keep (B, T) -> (B, T, F).

        Only the kept frames go through the encoder (with prob_mask 0.99 about
        2 in 100); the hidden ones get zero features without being encoded.
        With encode_all every frame is encoded and the hidden ones zeroed after,
        as the paper writes it: in training mode batch norm then normalises
        against every frame (see the class docstring).
        """
        if encode_all:
            encoded = self.encode(modality, frames.flatten(0, 1)).unflatten(0, keep.shape)
            return encoded * keep.unsqueeze(-1).to(encoded.dtype)
        encoded = self.encode(modality, frames[keep])
        features = encoded.new_zeros(*keep.shape, encoded.shape[-1])
        features[keep] = encoded
        return features

    def predict_from_features(
        self, modality: str, features: torch.Tensor, motions: torch.Tensor, state: State | None = None
    ) -> dict:
        """Already masked features (B, T, F) and motions (B, T, M) -> predictions.

        For callers that encode every frame themselves, e.g. the map stage,
        whose motion generator needs all unmasked features anyway.
        Returns dict(pred (B, T, *shape) of x_1 .. x_T, h (B, T, H),
        features (B, T, F) as given, state (h_T, c_T)).
        """
        # The LSTM's inputs never depend on its outputs here: one fused call.
        h, final_state = self.lstm(features, motions, state)
        pred = self.decode(modality, h.flatten(0, 1))
        return dict(pred=pred.unflatten(0, h.shape[:2]), h=h, features=features, state=final_state)

    def predict(
        self,
        modality: str,
        obs: torch.Tensor,
        motions: torch.Tensor,
        keep: torch.Tensor,
        state: State | None = None,
        encode_all: bool = False,
    ) -> dict:
        """Predict obs[:, 1 : T + 1] from obs[:, :T], motions (B, T, M) and keep (B, T).

        `obs` is (B, T + 1, *shape) (inputs and targets) or (B, T, *shape);
        frames past T are never read. `motions` may carry gradient (Gen^m).
        Returns dict(pred (B, T, *shape), h (B, T, H), features (B, T, F)
        masked LSTM inputs, state (h_T, c_T)).
        """
        frames = self._input_frames(obs, motions, keep)
        features = self.masked_features(modality, frames, keep, encode_all)
        return self.predict_from_features(modality, features, motions, state)

    def predict_naive(
        self,
        modality: str,
        obs: torch.Tensor,
        motions: torch.Tensor,
        keep: torch.Tensor,
        state: State | None = None,
    ) -> dict:
        """`predict` written the obvious way: the reference it is tested against.

        Encodes every frame and multiplies by the mask, then steps the LSTM one
        step at a time (same weights). See the class docstring on BatchNorm.
        """
        frames = self._input_frames(obs, motions, keep)
        batch, steps = keep.shape
        encoded = self.encode(modality, frames.flatten(0, 1)).unflatten(0, (batch, steps))
        features = encoded * keep.unsqueeze(-1).to(encoded.dtype)
        hs = []
        for t in range(steps):
            h_t, state = self.lstm.step(features[:, t], motions[:, t], state)
            hs.append(h_t)
        h = torch.stack(hs, dim=1)
        pred = self.decode(modality, h.flatten(0, 1)).unflatten(0, (batch, steps))
        return dict(pred=pred, h=h, features=features, state=state)

    @staticmethod
    def _input_frames(obs: torch.Tensor, motions: torch.Tensor, keep: torch.Tensor) -> torch.Tensor:
        batch, steps = keep.shape
        if motions.shape[:2] != keep.shape or obs.shape[0] != batch or obs.shape[1] < steps:
            raise ValueError(
                f"obs {tuple(obs.shape)}, motions {tuple(motions.shape)} and keep {tuple(keep.shape)}"
                " do not describe the same (B, T) sequences"
            )
        return obs[:, :steps]

    def generate_motions(self, features: torch.Tensor, frames: torch.Tensor | None = None) -> torch.Tensor:
        """Gen^m's motions (B, T, M) from the unmasked features (B, T + 1, F) of a walk, or from
        what else the generator reads (`reads`): their one-step states, or the frames
        (B, T + 1, *shape) themselves."""
        reads = getattr(self.motion_generator, "reads", "features")
        if reads == "frames":
            if frames is None:
                raise ValueError("this Gen^m reads the map frames: pass frames")
            return self.motion_generator(frames)
        if reads == "one_step_state":
            states = self.lstm.one_step_state(features.flatten(0, 1))[0]
            return self.motion_generator(states.unflatten(0, features.shape[:2]))
        return self.motion_generator(features)

    def motion_between(self, modality: str, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        """Gen^m's motion (N, M) from frame a to frame b (each (N, *shape)), read as along a
        walk, with the generator in eval mode."""
        frames = torch.stack([a, b], 1)
        # (a Gen^m that reads the frames needs no features: the encoder, in training mode, would
        # fold these frames into its batch-norm statistics)
        features = None if getattr(self.motion_generator, "reads", "features") == "frames" else \
            self.encode(modality, frames.flatten(0, 1)).unflatten(0, frames.shape[:2])
        was_training = self.motion_generator.training
        self.motion_generator.eval()
        try:
            return self.generate_motions(features, frames)[:, 0]
        finally:
            self.motion_generator.train(was_training)

    def motions_from_each(self, modality: str, sources: torch.Tensor,
                          targets: torch.Tensor) -> torch.Tensor:
        """Gen^m's motion (K, N, M) from each of the frames sources (K, *shape) to each of the
        frames targets (N, *shape), as motion_between reads it. A Gen^m whose motion is a
        difference of per-frame read-outs (`from_each`) reads each frame once instead of K x N
        times."""
        generator = self.motion_generator
        if hasattr(generator, "from_each"):
            was_training = generator.training
            generator.eval()
            try:
                return generator.from_each(sources, targets)
            finally:
                generator.train(was_training)
        k, n = len(sources), len(targets)
        return self.motion_between(modality, sources.repeat_interleave(n, 0),
                                   targets.repeat(k, *([1] * (targets.dim() - 1)))).view(k, n, -1)

    def pair_arrival_error(self, modality: str, pair_vision: torch.Tensor,
                           pair_frames: torch.Tensor, gain: float = 1.0,
                           pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        """L_pair's measure: from each correspondence place's vision state, the LSTM walks
        gain x Gen^m's motion to each other place in the dark; the mean squared distance of
        where it arrives from where that place's vision state, run on as long, stands.
        pairs: the ordered pairs (i, j) of places walked (default: every one, ordered_pairs)."""
        return self.pair_arrival_errors(modality, pair_vision, pair_frames, [gain], pairs)[0]

    def pair_arrival_errors(self, modality: str, pair_vision: torch.Tensor,
                            pair_frames: torch.Tensor, gains,
                            pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        """pair_arrival_error at each of the gains (G,): Gen^m and the vision states read once,
        the walks at every gain taken as one batch."""
        i, j = ordered_pairs(len(pair_frames)) if pairs is None else pairs
        i, j = i.to(pair_frames.device), j.to(pair_frames.device)
        motion = self.motion_between(modality, pair_frames[i], pair_frames[j])
        start, end = self.state_of("vision", pair_vision[i]), self.state_of("vision", pair_vision[j])
        gains = torch.as_tensor(gains, dtype=motion.dtype, device=motion.device).view(-1, 1, 1)
        count = len(gains)
        each = lambda state: tuple(s.repeat(count, 1) for s in state)   # noqa: E731
        (h, _), steps = self.lstm.walk_in_the_dark(each(start), (gains * motion).flatten(0, 1))
        target, _ = self.lstm.run_each(each(end), h.new_zeros(len(h), motion.shape[-1]), steps)
        return (h - target).pow(2).view(count, -1).mean(-1)

    def pair_gain(self, modality: str, pair_vision: torch.Tensor, pair_frames: torch.Tensor,
                  gains: torch.Tensor | None = None,
                  pairs: tuple[torch.Tensor, torch.Tensor] | None = None) -> float:
        """The gain on Gen^m's motions at which walks between the correspondence places arrive
        best (pair_arrival_error), from a grid of gains (default: 0.25 to 4, 4 % apart):
        Gen^m's scale read from the pairs alone, with every part in eval mode and no gradient.
        pairs: the ordered pairs walked (default: every one)."""
        gains = torch.exp(torch.linspace(-1.386, 1.386, 71)) if gains is None else gains
        modes = {m: m.training for m in self.modules()}
        self.eval()
        try:
            with torch.no_grad():
                errors = self.pair_arrival_errors(modality, pair_vision, pair_frames, gains, pairs)
        finally:
            for m, mode in modes.items():
                m.train(mode)
        return float(gains[int(errors.argmin())])

    def state_from_pair(self, modality: str, x: torch.Tensor, pair_vision: torch.Tensor,
                        pair_frames: torch.Tensor, gain: float = 1.0) -> State:
        """Where the frames x (N, *shape) of `modality` (the map) put the robot, read from a
        place it knows: Gen^m's motion from each correspondence place's frame (pair_frames
        (K, *shape)) to x; from the nearest pair by that motion's length, the LSTM walks the
        motion in the dark from that place's vision state (pair_vision (K, *shape)). No
        position is read: the pairs are the only link between map and vision. gain scales
        Gen^m's motion (pair_gain)."""
        n = len(x)
        from_each = self.motions_from_each(modality, pair_frames, x)
        nearest = from_each.norm(dim=-1).argmin(0)
        motion = gain * from_each[nearest, torch.arange(n, device=x.device)]
        # (each pair's vision state once, then one per frame: the frames may be many)
        h, c = self.state_of("vision", pair_vision)
        return self.lstm.walk_in_the_dark((h[nearest], c[nearest]), motion)[0]

    # --- navigation ----------------------------------------------------------

    def navigate(self, h_goal: torch.Tensor, start: State, steps: int,
                 navigator: nn.Module | None = None) -> dict:
        """Internal simulation of navigation (Sec. 5.1) for `steps` (T_nav) steps.

        From start = (h, c) (e.g. state_of('vision', x_start)) Gen^nav picks
        m_t = Gen^nav(h_goal - h_t) and the LSTM moves with it. No sensation
        reaches the LSTM during the simulation, so its feature input is zero,
        as for a masked step. Returns dict(h (B, steps, H) = h_1 .. h_T,
        motions (B, steps, M) = m_0 .. m_{T-1}). `navigator` (default: Gen^nav) lets
        analysis run another controller through the same simulation.
        """
        navigator = self.navigator if navigator is None else navigator
        h, state = start[0], start
        no_feature = h.new_zeros(h.shape[0], self.lstm.feature_size)
        hs, motions = [], []
        for _ in range(steps):
            motion = navigator(h_goal, h)
            h, state = self.lstm.step(no_feature, motion, state)
            hs.append(h)
            motions.append(motion)
        return dict(h=torch.stack(hs, dim=1), motions=torch.stack(motions, dim=1))


def ordered_pairs(k: int, count: int | None = None,
                  generator: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """Indices (i, j) of every ordered pair of k places, i != j; with count, `count` of them
    drawn without replacement by `generator` (all of them where there are no more)."""
    i, j = torch.meshgrid(torch.arange(k), torch.arange(k), indexing="ij")
    i, j = i[i != j], j[i != j]
    if count is None or count >= len(i):
        return i, j
    chosen = torch.randperm(len(i), generator=generator)[:count]
    return i[chosen], j[chosen]
