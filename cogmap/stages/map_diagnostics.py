"""What the map stage measures about how the map was learnt, beyond the probes: whether
Gen^m's motions are displacements or a code of place, whether the prediction uses them, whether
the loss could teach them, whether map states keep their place, and whether map states are read
as vision's would be at the map's mask rate. A callback of the final evaluation, which MapStage
adds with diagnostics=True: it runs the stage's network on each held-out walk as the test loop
hands it over; the stage's results add its figures to the stage's."""
from __future__ import annotations

import lightning as L
import numpy as np
import torch
from sklearn.linear_model import LinearRegression
from sklearn.preprocessing import PolynomialFeatures

from cogmap.measures.alignment import sheet_alignment
from cogmap.measures.probe import cross_probe, flat
from cogmap.stages.held_out import Gathered, gather_memory_inputs, walk_memory
from cogmap.stages.prediction import gather_states, states_of

SOURCES = ("gen", "zero", "walk")


class MapDiagnostics(L.Callback):
    def on_test_epoch_start(self, trainer, stage) -> None:
        # Each measure masks the walks as the stage's own figures do (the evaluation's stream 0
        # on map walks; the vision baseline at the map's mask rate reads stream 2).
        self.masked = {source: stage.mask_generator(0, "eval") for source in SOURCES}
        self.masked_sums = {source: [0.0, 0] for source in SOURCES}
        self.gradients = Gathered(stage.mask_generator(0, "eval"))
        self.same_mask = Gathered(stage.mask_generator(2, "eval"))
        self.map_memory, self.vision_memory = Gathered(), Gathered()

    def on_test_batch_end(self, trainer, stage, outputs, batch, batch_idx,
                          dataloader_idx=0) -> None:
        if dataloader_idx == stage.REFERENCE:
            gather_memory_inputs(stage.net, "vision", batch, self.vision_memory)
            gather_states(stage.net, "vision", batch, stage.prob_mask, self.same_mask)
            return
        for source in SOURCES:
            total, count = masked_step_errors(stage, batch, source, self.masked[source])
            self.masked_sums[source][0] += total
            self.masked_sums[source][1] += count
        motion_gradients(stage, batch, self.gradients)
        gather_memory_inputs(stage.net, "map", batch, self.map_memory,
                             motions_from=lambda f: stage.generate_motions(f, batch["obs"]))

    def on_test_end(self, trainer, stage) -> None:
        """The figures MapStage.results adds to its own."""
        masked = {f"masked_mse_{source}_motion": total / max(count, 1)
                  for source, (total, count) in self.masked_sums.items()}
        memories = {"state_memory": walk_memory(stage.net, self.map_memory),
                    "vision_state_memory": walk_memory(stage.net, self.vision_memory)}
        self.figures = {
            **masked,
            "motion_gradient_r2": motion_r2(self.gradients.cat("displacements"),
                                            self.gradients.cat("pushes")),
            **{k: v for k, v in memories.items() if v is not None},
            **same_mask_baseline(states_of(stage.vision), states_of(self.same_mask))}


def masked_step_errors(stage, batch: dict, source: str,
                       generator: torch.Generator) -> tuple[float, int]:
    """Per-frame MSE of the predictions after masked inputs, the LSTM driven by Gen^m's motions,
    by none, or by the walk's own displacements (same masks). Gen^m's below none: its motions
    carry information. The walk's below none: the map states path-integrate real displacements
    the way vision states do (so Gen^m could learn them). Of one batch: the errors' sum over its
    masked steps, and their count."""
    out = stage(batch, generator, motion_source=source)
    err = (out["pred"].float() - batch["obs"][:, 1:]).pow(2).flatten(2).mean(-1)
    return err[~out["keep"]].sum().item(), int((~out["keep"]).sum())


def motion_gradients(stage, batch: dict, gathered: Gathered) -> None:
    """-dL_pred/dm_t, the direction the prediction loss pushes Gen^m's motions, beside the walk's
    displacement d_t (steps t >= 2), for motion_gradient_r2: the R² of the first read linearly
    from the second. Near 0: the loss gives Gen^m no signal towards the displacement, so it
    cannot learn it; the map states then do not path-integrate the way the frozen LSTM
    integrates motion."""
    # the gradient passes the shared LSTM, which cuDNN differentiates in train mode only (and
    # which computes the same in both modes)
    stage.net.lstm.train()
    with torch.enable_grad():
        out = stage(batch, gathered.generator, motion_source="gen", motions_leaf=True)
        (grad,) = torch.autograd.grad(out["pred_loss"], out["motions"])
    stage.net.lstm.eval()
    gathered.arrays["pushes"].append(-flat(grad[:, 1:].float().cpu().numpy()))
    gathered.arrays["displacements"].append(flat(square_moves(batch)[:, 1:].float().cpu().numpy()))


def same_mask_baseline(vision: dict, same: dict) -> dict[str, float]:
    """The cross-modal figures of vision itself at the map's mask rate: the floor that the map's
    can be held to. States that saw their input a step ago sit off the sheet of states trained at
    0.99 masking, so even vision, read at 0.8, is not read perfectly."""
    cross = cross_probe(vision["h"], vision["positions"], same["h"], same["positions"])
    sheet = sheet_alignment(vision["h"], vision["positions"], same["h"], same["positions"])
    return {"vision_at_map_mask_cross_error": cross["error"],
            "vision_at_map_mask_readout_r2": sheet["vision_readout_affine_r2"],
            "vision_at_map_mask_off_sheet_ratio": sheet["off_sheet_ratio"]}


def square_moves(batch: dict) -> torch.Tensor:
    """How the map's square moved at each step of a batch of walks (B, T, 2): what Gen^m can
    see, and what its motions are measured against. The walk's motion input, except where a
    wall absorbed a commanded step (room.walk_into_walls): there the square moved less."""
    return batch["positions"].diff(dim=1)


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
