"""The walls stage (ours; the paper's room has none): what the walls leave of a commanded motion,
learnt by the network's MotionOutcome alone, every other part frozen.

Vision is predicted along walks sent into the walls (every destination drawn regardless of them:
a walk presses against a wall until the wall lets it slide), under a high mask rate, each
commanded motion passing through the outcome before the shared LSTM integrates it. Only through
the outcome can the prediction of the frames in the dark get better: where the state says that a
wall is ahead, the outcome learns to stop the motion there. The LSTM stays as vision pretrained
it, its code of place as sharp; an LSTM that learnt the pushes itself blurs that code
(docs/findings.md, "Walls by a motion's outcome")."""
from __future__ import annotations

from torch import nn

from cogmap.data.generate import sense_at
from cogmap.errors import CogmapError
from cogmap.measures.probe import fit_probe
from cogmap.measures.pushes import pushes_in_the_dark
from cogmap.stages.prediction import PredictionStage, states_of


class WallsStage(PredictionStage):
    def __init__(self, net: nn.Module, modality: str, prob_mask: float, lr: float,
                 seed: int = 0, lr_schedule: str = "constant", pushes: int = 600):
        """pushes: the robots of the final pushes into walls in the dark (cogmap.measures.pushes),
        read with and without the outcome."""
        if getattr(net, "outcome", None) is None:
            raise CogmapError("stage=walls teaches the network's outcome of a motion, and "
                              "model.net.outcome is null")
        super().__init__(net, modality, ["outcome"], prob_mask, lr, seed=seed,
                         lr_schedule=lr_schedule)
        self.pushes = pushes

    def on_fit_start(self) -> None:
        # from the first step on, every motion reaches the LSTM through the outcome
        self.net.outcome.taught.fill_(True)

    def results(self) -> tuple[dict, dict]:
        metrics, arrays = super().results()
        found = states_of(self.states)
        probe = fit_probe(found["h"], found["positions"])
        room, sense = self.trainer.datamodule.room, self.trainer.datamodule.sense

        def frames(positions):
            return sense_at(sense, room, positions)

        def read(h):
            return probe.predict(h.reshape(-1, h.shape[-1])).reshape(*h.shape[:-1], 2)

        taught = bool(self.net.outcome.taught)
        for name, knows in (("", True), ("untaught_", False)):
            self.net.outcome.taught.fill_(knows)
            pushed = pushes_in_the_dark(self.net, room, frames, read, self.modality,
                                        n=self.pushes)
            metrics.update({f"{name}push_{k}": v for k, v in pushed.items()})
        self.net.outcome.taught.fill_(taught)
        return metrics, arrays
