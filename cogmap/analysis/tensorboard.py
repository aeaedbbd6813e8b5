"""The report in TensorBoard (`tensorboard --logdir DIR/tb_report`): report.md as text, the
figures, every number as a scalar, the probe-error curve over steps since input, the navigation
error histogram, and the internal states as an embedding (Projector tab) with their positions
and modality, so the map can be explored in 3-D."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.image import imread
from torch.utils.tensorboard import SummaryWriter

from cogmap.analysis.rundir import Run
from cogmap.measures.probe import flat

EMBED_PER_MODALITY = 1000  # points per modality in the projector: a few thousand in all


def scalars(tree, prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a nested dict as {"a/b/c": value} (lists and strings left out)."""
    out = {}
    for k, v in tree.items():
        tag = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(scalars(v, tag + "/"))
        elif isinstance(v, (int, float, np.number)) and not isinstance(v, bool):
            out[tag] = float(v)
    return out


def embedding(run: Run, seed: int = 0) -> tuple[np.ndarray, list[list[str]]] | None:
    """Up to EMBED_PER_MODALITY states of each modality (and of navigation), with metadata
    rows [x, y, modality]."""
    rng = np.random.default_rng(seed)
    chunks, meta = [], []
    sources = {m: run.modality(m) for m in run.modalities}
    nav = run.states("navigate")
    if nav is not None:
        sources["navigation"] = {"h": nav["nav_h"], "positions": nav["nav_path"][:, 1:]}
    for name, s in sources.items():
        if s is None:
            continue
        h, p = flat(s["h"]), flat(s["positions"])
        pick = rng.choice(len(h), size=min(EMBED_PER_MODALITY, len(h)), replace=False)
        chunks.append(h[pick])
        meta += [[f"{x:.2f}", f"{y:.2f}", name] for x, y in p[pick]]
    return (np.concatenate(chunks), meta) if chunks else None


def log_report(log_dir: Path, figures: dict[str, Path], analysis: dict,
               run: Run | None = None, text: str | None = None) -> None:
    """`figures`: the report's PNG files by name (shown as saved: drawing a figure again for
    TensorBoard would cost as much as drawing it the first time)."""
    with SummaryWriter(str(log_dir)) as writer:
        if text:
            writer.add_text("report", text, 0)
        for name, png in figures.items():
            writer.add_image(f"report/{name}", imread(png)[..., :3], 0, dataformats="HWC")
        for tag, value in scalars({k: analysis[k] for k in ("modalities", "navigation")
                                   if analysis.get(k)}).items():
            writer.add_scalar(tag, value, 0)
        for m, a in (analysis.get("modalities") or {}).items():
            curve = (a or {}).get("error_by_steps_since_input")
            for step, err in zip(curve["from_step"], curve["error"]) if curve else ():
                writer.add_scalar(f"curves/{m}_probe_error_by_steps_since_input", err, step)
        if run is not None and run.states("navigate") is not None:
            writer.add_histogram("navigation/final_error", run.states("navigate")["nav_error"], 0)
        points = embedding(run, run.seed) if run is not None else None
        if points is not None:
            writer.add_embedding(points[0], metadata=points[1],
                                 metadata_header=["x", "y", "modality"], tag="internal_states")
