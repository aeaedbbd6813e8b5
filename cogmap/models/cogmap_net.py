"""CogMap: the whole network of every stage, so one state dict carries over.

Per modality s an encoder Enc^s and a decoder Dec^s around the shared LSTM,
plus the motion generator Gen^m (map stage), the navigation module Gen^nav and, in a room with
walls, the outcome of a commanded motion (MotionOutcome, taught by the walls stage).
Prediction (Eqs. 1-3), with t = 0 .. T-1 here:

    f_t = Enc(x_t),  (h_t, c_t) = LSTM(Mask(f_t), m_t, h_{t-1}, c_{t-1}),  x̂_{t+1} = Dec(h_t).
"""
from collections.abc import Mapping

import torch
from torch import nn

from .motion_generator import MotionGenerator
from .motion_outcome import MotionOutcome
from .navigation import NavigationModule
from .shared_lstm import SharedLSTM, State


PAIRS_AT_ONCE = 4096   # frame pairs motions_from_each reads at a time (4096 maps: 200 MB)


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
        outcome: MotionOutcome | None = None,
    ):
        super().__init__()
        self.lstm = lstm
        # A plain dict copy: Hydra may hand over a DictConfig holding the modules.
        self.encoders = nn.ModuleDict({str(k): v for k, v in encoders.items()})
        self.decoders = nn.ModuleDict({str(k): v for k, v in decoders.items()})
        self.motion_generator = motion_generator
        self.navigator = navigator
        self.outcome = outcome

    @property
    def knows_walls(self) -> bool:
        """Whether each commanded motion reaches the LSTM through a taught MotionOutcome (a
        network of shapes alone, on the meta device, is taken as untaught)."""
        return self.outcome is not None and not self.outcome.taught.is_meta \
            and bool(self.outcome.taught)

    def walk_lstm(self, features: torch.Tensor, motions: torch.Tensor,
                  state: State | None = None) -> tuple[torch.Tensor, State]:
        """The shared LSTM over features (B, T, F) and commanded motions (B, T, M): h (B, T, H)
        and the final state. Fused over the sequence, or, where the network knows the walls,
        one step at a time, each motion the outcome's from the state before it."""
        if not self.knows_walls:
            return self.lstm(features, motions, state)
        h = features.new_zeros(len(features), self.lstm.hidden_size) if state is None else state[0]
        hs = []
        for t in range(features.shape[1]):
            h, state = self.lstm.step(features[:, t], self.outcome(h, motions[:, t]), state)
            hs.append(h)
        return torch.stack(hs, dim=1), state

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

    def settled(self, modality: str, x: torch.Tensor, feed_steps: int = 1,
                settle_steps: int = 0) -> State:
        """(h, c) after the frames x (N, *shape) were each seen for feed_steps steps (zero
        motion, from zeros), then run on for settle_steps steps with no input and no motion:
        how the navigate stage reads its start and its goal; feed 1 and settle 0: state_of
        (Eq. 5)."""
        return self.lstm.run_on_state(self.held_state(modality, x, feed_steps), settle_steps)

    def settled_state(self, modality: str, x: torch.Tensor, feed_steps: int = 1,
                      settle_steps: int = 0) -> torch.Tensor:
        """h (N, H) of `settled`: the navigate stage's goal state."""
        return self.settled(modality, x, feed_steps, settle_steps)[0]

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
        # The LSTM's inputs never depend on its outputs here: one fused call (unless the
        # outcome of each motion depends on the state it starts from).
        h, final_state = self.walk_lstm(features, motions, state)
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
        times; any other reads the K x N pairs of frames a few thousand at a time (400 places
        to 400 goals would be 160,000 pairs of frames at once)."""
        generator = self.motion_generator
        if hasattr(generator, "from_each"):
            was_training = generator.training
            generator.eval()
            try:
                return generator.from_each(sources, targets)
            finally:
                generator.train(was_training)
        k, n = len(sources), len(targets)
        chunk = max(1, PAIRS_AT_ONCE // k)
        return torch.cat([self.motion_between(
            modality, sources.repeat_interleave(len(part), 0),
            part.repeat(k, *([1] * (part.dim() - 1)))).view(k, len(part), -1)
            for part in targets.split(chunk)], dim=1)

    # --- navigation ----------------------------------------------------------

    def navigate(self, h_goal: torch.Tensor, start: State, steps: int,
                 navigator: nn.Module | None = None) -> dict:
        """Internal simulation of navigation (Sec. 5.1) for `steps` (T_nav) steps.

        From start = (h, c) (e.g. state_of('vision', x_start)) Gen^nav picks
        m_t = Gen^nav(h_goal - h_t) and the LSTM moves with it. No sensation
        reaches the LSTM during the simulation, so its feature input is zero,
        as for a masked step; where the network knows the walls, each motion moves it as the
        outcome expects (a motion into a wall, stopped). Returns dict(h (B, steps, H) = h_1 .. h_T,
        motions (B, steps, M) = m_0 .. m_{T-1}, moved (B, steps, M): the motions the LSTM
        integrated, what the outcome left of them (the motions themselves where it does not know
        the walls), state = (h_T, c_T), from which a simulation can go on). `navigator` (default: Gen^nav) lets
        analysis run another controller through the same simulation.
        """
        navigator = self.navigator if navigator is None else navigator
        h, state = start[0], start
        no_feature = h.new_zeros(h.shape[0], self.lstm.feature_size)
        knows_walls = self.knows_walls
        hs, motions, moves = [], [], []
        for _ in range(steps):
            motion = navigator(h_goal, h)
            moved = self.outcome(h, motion) if knows_walls else motion
            h, state = self.lstm.step(no_feature, moved, state)
            hs.append(h)
            motions.append(motion)
            moves.append(moved)
        motions = torch.stack(motions, dim=1)
        # untaught, the motions integrated are the commanded ones: the same tensor, not a copy
        moved = torch.stack(moves, dim=1) if knows_walls else motions
        return dict(h=torch.stack(hs, dim=1), motions=motions, moved=moved, state=state)

