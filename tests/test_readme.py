"""The README's code runs as it is written: its Python on a finished run, its modality of one's
own (the sense function and its config file) composed, validated and sensed."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra.utils import instantiate

from cogmap.commands.validate import validate

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_the_readme_has_the_blocks_this_test_runs():
    assert len(blocks("python")) == 2 and len(blocks("yaml")) == 1
    assert "cogmap.load_run(" in blocks("python")[0] and "def smell(" in blocks("python")[1]


@pytest.mark.slow   # the session's smoke run
def test_the_readmes_python_runs_on_a_finished_run(smoke_pipeline):
    code = blocks("python")[0].replace("outputs/pipeline/<time>", str(smoke_pipeline))
    names: dict = {}
    exec(compile(code, "README.md", "exec"), names)   # as pasted, the run's path put in
    assert names["trials"]["error"].shape == (50,)
    assert names["dark"]["h"].shape == names["plan"]["h"].shape


def test_the_readmes_modality_of_ones_own_composes_and_senses(tmp_path, make_cfg, monkeypatch):
    (tmp_path / "mysenses.py").write_text(blocks("python")[1])
    (tmp_path / "myconf" / "modalities").mkdir(parents=True)
    (tmp_path / "myconf" / "modalities" / "smell.yaml").write_text(blocks("yaml")[0])
    monkeypatch.syspath_prepend(str(tmp_path))   # PYTHONPATH=. as the README runs it
    monkeypatch.delitem(sys.modules, "mysenses", raising=False)
    cfg = make_cfg(f"hydra.searchpath=[file://{tmp_path / 'myconf'}]",
                   "modalities=[vision,hearing,touch,map,smell]", "stage=extend",
                   "modality=smell")
    validate(cfg)
    room = instantiate(cfg.room)
    frames = instantiate(cfg.modalities.smell.sense)(room, np.array([[6.0, -4.0], [0.0, 0.0]]))
    assert frames.shape == (2, 2) and frames.dtype == np.float32
    assert frames[0, 0] == pytest.approx(1.0) and (0 < frames).all() and (frames <= 1).all()
