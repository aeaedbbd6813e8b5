"""Predicted against actual inputs, as images for TensorBoard."""
from __future__ import annotations

import torch


def comparison_image(actual: torch.Tensor, predicted: torch.Tensor, frames: int = 8) -> torch.Tensor:
    """One sequence, (T, *shape) each, as a CHW image: actual above, predicted below.

    Images show `frames` time steps side by side; vectors (hearing, touch) show channels by
    time as two gray heat maps."""
    actual, predicted = actual.detach().float().cpu(), predicted.detach().float().cpu()
    if actual.dim() == 4:  # (T, C, H, W)
        idx = torch.linspace(0, len(actual) - 1, min(frames, len(actual))).long()
        row = lambda x: torch.cat(list(torch.nn.functional.pad(x[idx], (1, 1, 1, 1), value=1.0)), dim=2)
        return torch.cat([row(actual), row(predicted)], dim=1).clamp(0, 1)
    heat = lambda x: x.T.repeat_interleave(4, 0).repeat_interleave(2, 1)  # (C*4, T*2)
    gap = torch.ones(2, actual.shape[0] * 2)
    return torch.cat([heat(actual), gap, heat(predicted)], 0).clamp(0, 1)[None]


DISPLAY_SCALE = 3   # TensorBoard shows an image at its own size: a 16 x 64 frame is small


def log_comparison(logger, tag: str, actual: torch.Tensor, predicted: torch.Tensor,
                   step: int) -> None:
    experiment = getattr(logger, "experiment", None)
    if experiment is not None and hasattr(experiment, "add_image"):
        image = comparison_image(actual, predicted)
        image = image.repeat_interleave(DISPLAY_SCALE, 1).repeat_interleave(DISPLAY_SCALE, 2)
        experiment.add_image(tag, image, step)
