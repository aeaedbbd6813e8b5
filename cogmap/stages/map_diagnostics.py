"""What the map stage measures about how the map was learnt, beyond the probes: whether
Gen^m's motions are displacements or a code of place, whether the prediction uses them, whether
the loss could teach them, whether map states keep their place, and whether a one-step map
state means the place its vision means. Mixed into MapStage, which provides forward()."""
from __future__ import annotations

import numpy as np
import torch
from sklearn.linear_model import LinearRegression
from sklearn.preprocessing import PolynomialFeatures

from cogmap.measures.probe import flat
from cogmap.stages.prediction import walk_memory


class MapDiagnostics:
    @torch.no_grad()
    def goal_alignment(self) -> dict[str, float]:
        """One-step states h = LSTM(Enc(x_p), 0) of vision and map on a grid of places p: a probe
        fitted on the vision states, read out on the map states (the goal states of navigation)."""
        h_vision = self.net.state_of("vision", self.grid_vision)[0].float().cpu().numpy()
        h_map = self.net.state_of("map", self.grid_map)[0].float().cpu().numpy()
        probe = LinearRegression().fit(h_vision, self.grid_positions)
        error = np.linalg.norm(probe.predict(h_map) - self.grid_positions, axis=1)
        return {"goal_error": float(error.mean())}

    def diagnose(self, datamodule, reference) -> dict[str, float]:
        """How Gen^m's motions were learnt: carry they information, could the loss teach
        them, do the states keep their place."""
        loader = datamodule.val_dataloader()
        return {**self.masked_step_errors(loader),
                "motion_gradient_r2": self.motion_gradient_r2(loader),
                **self.memories(datamodule, reference)}

    @torch.no_grad()
    def masked_step_errors(self, loader) -> dict[str, float]:
        """Per-frame MSE of the predictions after masked inputs, the LSTM driven by Gen^m's
        motions, by none, and by the walk's own displacements (same masks). Gen^m's below none:
        its motions carry information. The walk's below none: the map states path-integrate real
        displacements the way vision states do (so Gen^m could learn them)."""
        was_training = self.training
        self.eval()
        errors = {}
        for source in ("gen", "zero", "walk"):
            generator, total, count = self.mask_generator(0, "eval"), 0.0, 0
            for batch in loader:
                batch = {k: v.to(self.device) for k, v in batch.items()}
                out = self(batch, generator, motion_source=source)
                err = (out["pred"].float() - batch["obs"][:, 1:]).pow(2).flatten(2).mean(-1)
                total += err[~out["keep"]].sum().item()
                count += int((~out["keep"]).sum())
            errors[f"masked_mse_{source}_motion"] = total / max(count, 1)
        self.train(was_training)
        return errors

    def motion_gradient_r2(self, loader) -> float:
        """R² of -dL_pred/dm_t, the direction the prediction loss pushes Gen^m's motions, read
        linearly from the walk's displacement d_t (steps t >= 2, eval mode). Near 0: the loss
        gives Gen^m no signal towards the displacement, so it cannot learn it; the map states
        then do not path-integrate the way the frozen LSTM integrates motion."""
        was_training = self.training
        self.eval()
        # the gradient passes the shared LSTM, which cuDNN differentiates in train mode only
        # (and which computes the same in both modes)
        self.net.lstm.train()
        generator, pushes, displacements = self.mask_generator(0, "eval"), [], []
        for batch in loader:
            batch = {k: v.to(self.device) for k, v in batch.items()}
            with torch.enable_grad():
                out = self(batch, generator, motion_source="gen", motions_leaf=True)
                (grad,) = torch.autograd.grad(out["pred_loss"], out["motions"])
            pushes.append(-flat(grad[:, 1:].float().cpu().numpy()))
            displacements.append(flat(batch["motions"][:, 1:].float().cpu().numpy()))
        self.train(was_training)
        return motion_r2(np.concatenate(displacements), np.concatenate(pushes))

    def memories(self, datamodule, reference) -> dict[str, float]:
        """The swap test on map walks driven by Gen^m's motions, and on vision walks driven by
        the robot's: near 1, a state keeps its place over masked steps (path integration)."""
        was_training = self.training
        self.eval()
        found = {"state_memory": walk_memory(self.net, "map", datamodule.val_dataloader(),
                                             self.device, motions_from=self.generate_motions),
                 "vision_state_memory": walk_memory(self.net, "vision", reference.val_dataloader(),
                                                    self.device)}
        self.train(was_training)
        return {k: v for k, v in found.items() if v is not None}


def motion_r2(generated: np.ndarray, actual: np.ndarray) -> float:
    """R² of the walk's motions (N, 2) linearly read from Gen^m's (N, 2): 1 when Gen^m has found
    the displacement in any axes of its own, 0 when its motions say nothing of the walk's."""
    return float(LinearRegression().fit(generated, actual).score(generated, actual))


def motion_position_r2(generated: np.ndarray, next_positions: np.ndarray) -> float:
    """R² of Gen^m's motions (N, 2) from where the square goes next (N, 2), through a cubic.
    Near 0 for real displacements (they do not depend on where the walk is). High at
    initialisation too (Gen^m's output is a function of the next frame), so it shows that the
    motions stayed a code of place, not that the prediction uses them: masked_step_errors does."""
    features = PolynomialFeatures(3).fit_transform(next_positions)
    return float(LinearRegression().fit(features, generated).score(features, generated))
