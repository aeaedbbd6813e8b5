"""cogmap.load_run and what a loaded run does, against what the stages and the report computed
on the same walks, places and pairs (the session's smoke run)."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import cogmap
from cogmap.analysis.network import navigation_endpoint_states
from cogmap.api.imagination import start_state
from cogmap.commands.train import stage_datamodule
from cogmap.errors import CogmapError


def refusal(path) -> str:
    with pytest.raises(CogmapError) as err:
        cogmap.load_run(path)
    message = str(err.value)
    assert "\n" not in message
    return message


# --- what is not a finished run, refused without training anything ----------------------------


def test_a_directory_that_is_no_run_is_refused_in_one_line(tmp_path):
    assert "does not exist" in refusal(tmp_path / "nowhere")
    assert "is not a cogmap run" in refusal(tmp_path)
    (tmp_path / "multirun.yaml").write_text("{}\n")
    assert "is a sweep" in refusal(tmp_path)


def test_a_run_that_has_not_finished_names_the_missing_file(tmp_path):
    (tmp_path / "run_config.yaml").write_text(
        "pipeline: [[pretrain, pretrain, vision], [map, map, map]]\n")
    (tmp_path / "pretrain").mkdir()
    for name in ("config.yaml", "model.pt", "metrics.json"):
        (tmp_path / "pretrain" / name).write_text("{}\n")
    assert refusal(tmp_path).endswith("pretrain/states.npz is missing (stage pretrain has not "
                                      "finished)")
    stage = tmp_path / "pretrain"
    (stage / "config.yaml").write_text("stage: {schedule_key: pretrain}\n")
    assert "pretrain/states.npz is missing" in refusal(stage)


# --- a finished run ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run(smoke_pipeline):
    return cogmap.load_run(smoke_pipeline)


def test_a_loaded_run_holds_its_config_room_network_metrics_and_files(run, smoke_pipeline):
    summary = json.loads((smoke_pipeline / "summary.json").read_text())
    assert run.stages == list(summary) and run.metrics == summary
    assert run.room == run.saved.room and run.config.seed == 0
    assert not run.net.training and not any(p.requires_grad for p in run.net.parameters())
    assert run.files["navigate/model.pt"] == smoke_pipeline / "navigate" / "model.pt"
    assert {"report.md", "run_config.yaml", "pretrain/states.npz"} <= set(run.files)


def test_one_stage_of_a_run_loads_as_the_run_up_to_it(smoke_pipeline, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(smoke_pipeline, copy, ignore=shutil.ignore_patterns("checkpoints", "tb*"))
    (copy / "navigate" / "metrics.json").unlink()   # navigation never finished
    assert refusal(copy).endswith("navigate/metrics.json is missing (stage navigate has not "
                                  "finished)")
    upto_map = cogmap.load_run(copy / "map")
    assert upto_map.stages == ["pretrain", "extend_hearing", "extend_touch", "map"]
    with pytest.raises(CogmapError, match="needs the navigate stage"):
        upto_map.navigate([[0.0, 0.0]], [[1.0, 1.0]])
    lone = shutil.copytree(copy / "map", tmp_path / "lone")   # a stage outside any run
    alone = cogmap.load_run(lone)
    assert alone.stages == ["map"] and alone.files["model.pt"] == lone / "model.pt"
    # exact: the same weights' copy and the same walks, in this process
    np.testing.assert_array_equal(alone.walk_states("map", n=2)["h"],
                                  upto_map.walk_states("map", n=2)["h"])
    # a stage trained on its own into a directory named as the stage (cogmap-train
    # hydra.run.dir=<dir>/map) is that stage alone: the directory above holds no stage before it
    named = shutil.copytree(copy / "map", tmp_path / "retrained" / "map")
    assert cogmap.load_run(named).stages == ["map"]


def test_states_along_walks_are_the_stages_own(run):
    """The stages' held-out walks, masked as the stages masked them, give the states they saved:
    the map's with Gen^m's motions, vision's from frames the data cache kept as uint8."""
    for modality, stage, atol in (("map", "map", 1e-6), ("hearing", "extend_hearing", 1e-6),
                                  ("vision", "pretrain", 1e-4)):
        walks = stage_datamodule(run.saved.stage_config(stage), run.room).load("test")
        saved = {k[len(modality) + 1:]: v for k, v in run.saved.states(stage).items()
                 if k.startswith(f"{modality}_")}
        states = run.walk_states(modality, walks["positions"], walks["motions"],
                                 mask=saved["keep"])
        np.testing.assert_allclose(states["h"], saved["h"], atol=atol)
        np.testing.assert_array_equal(states["positions"], saved["positions"])
        if modality == "map":
            np.testing.assert_allclose(states["motions"], saved["motions"], atol=1e-6)


def test_walks_drawn_and_masked_at_a_rate(run):
    every = run.walk_states("touch", n=3, steps=6, mask=0.0, seed=1)
    assert every["h"].shape == (3, 6, run.net.lstm.hidden_size) and every["keep"].all()
    assert every["walk"].shape == (3, 7, 2) and np.allclose(every["positions"], every["walk"][:, 1:])
    np.testing.assert_allclose(every["motions"], np.diff(every["walk"], axis=1), atol=1e-6)
    blind = run.walk_states("touch", every["walk"], mask=1.0)
    assert blind["keep"][:, 0].all() and not blind["keep"][:, 1:].any()
    assert not np.allclose(blind["h"][:, 1:], every["h"][:, 1:])
    with pytest.raises(CogmapError, match="motions: .N, T, 2."):
        run.walk_states("vision", every["walk"], every["motions"][:, :3])


def test_places_are_the_navigation_trials_start_and_goal_states(run):
    ends = navigation_endpoint_states(run.saved)
    nav = run.saved.states("navigate")
    # a start given as positions is read as the navigate stage reads its start (the default:
    # held 2 steps, run on 5), not as the one-step place state
    h, _, _ = start_state(run, nav["nav_path"][:, 0])
    # (the same function; a frame's encoding differs in its last bits with the frames encoded
    # beside it, and seven LSTM steps carry that to about 1e-6)
    np.testing.assert_allclose(h.numpy(), ends["h_start"], atol=1e-5)
    assert np.abs(run.place_states("vision", nav["nav_path"][:, 0]) - ends["h_start"]).max() > 1e-3
    # (the stage read its goal maps from the data cache's uint8 frames; the API renders them:
    # a goal read from a pair, through Gen^m's soft-argmax, moves by up to ~1e-3 with that)
    np.testing.assert_allclose(run.place_states("map", nav["nav_goal"], settled=True),
                               ends["h_goal"], atol=1e-3)


def test_the_vision_probe_reads_the_map_as_the_report_does(run, smoke_pipeline):
    analysis = json.loads((smoke_pipeline / "analysis.json").read_text())["runs"][0]
    map_states = run.saved.modality("map")
    held_out = slice(len(map_states["h"]) // 2, None)   # the half the report scores on
    score = run.position_probe().score(map_states["h"][held_out], map_states["positions"][held_out])
    assert score == pytest.approx(analysis["modalities"]["map"]["vision_probe"])
    assert run.position_probe().read(map_states["h"]).shape == map_states["positions"].shape


def test_navigation_trials_are_the_stages_and_end_where_their_error_says(run, smoke_pipeline):
    analysis = json.loads((smoke_pipeline / "analysis.json").read_text())["runs"][0]
    nav = run.saved.states("navigate")
    trials = run.navigate(nav["nav_path"][:, 0], nav["nav_goal"])
    np.testing.assert_allclose(trials["path"], nav["nav_path"], atol=1e-2)   # (uint8 goal maps)
    np.testing.assert_allclose(trials["error"],
                               np.linalg.norm(trials["path"][:, -1] - nav["nav_goal"], axis=1))
    assert trials["baselines"] == pytest.approx(analysis["navigation"]["baselines"])
    np.testing.assert_allclose(trials["h_goal"], run.place_states("map", nav["nav_goal"], True),
                               atol=1e-6)
    with pytest.raises(CogmapError, match="inside the room's walls"):
        run.navigate([[0.0, 0.0]], [[30.0, 0.0]])
    # in a room with no inner walls the route is the goal alone: the one-leg trial again
    routed = run.navigate(nav["nav_path"][:, 0], nav["nav_goal"], along_route=True)
    assert all(len(w) == 1 for w in routed["waypoints"])
    np.testing.assert_allclose(routed["route_path"], trials["path"], atol=1e-3)   # (one by one)


def test_a_plan_is_the_navigation_trials_motions_before_they_are_executed(run):
    """run.plan: Gen^nav's motions and imagined states from the internal simulation, the very
    ones a trial then executes; each imagined step and the goal state read by the vision
    probe."""
    starts, goals = run.sample_pairs(5, seed=3)
    plan, trials = run.plan(starts, goals), run.navigate(starts, goals)
    # exact: the same forward pass twice, in this process
    np.testing.assert_array_equal(plan["motions"], trials["motions"])
    np.testing.assert_array_equal(plan["h"], trials["h"])
    np.testing.assert_array_equal(plan["h_goal"], trials["h_goal"])
    probe = run.position_probe()
    np.testing.assert_allclose(plan["read"], probe.read(plan["h"]), atol=1e-6)
    assert plan["goal_read"].shape == (5, 2) and plan["read"].shape == plan["motions"].shape


def test_imagination_walks_the_state_in_the_dark_as_the_simulation_does(run):
    """run.imagine along a plan's motions from the start's vision gives the plan's imagined
    states (the navigate stage's simulation is that walk); from a state it goes on where the
    last walk stopped; the path beside it is the motions executed in the room."""
    starts, goals = run.sample_pairs(4, seed=5)
    plan = run.plan(starts, goals)
    walked = run.imagine(starts, plan["motions"])
    # (the simulation steps the LSTM cell by cell, imagine runs it fused: a stated tolerance)
    np.testing.assert_allclose(walked["h"], plan["h"], atol=1e-5)
    np.testing.assert_allclose(walked["path"], run.navigate(starts, goals)["path"], atol=1e-5)
    half = plan["motions"].shape[1] // 2
    first = run.imagine(starts, plan["motions"][:, :half])
    rest = run.imagine(first["state"], plan["motions"][:, half:])
    np.testing.assert_allclose(rest["h"], walked["h"][:, half:], atol=1e-5)
    assert "path" not in rest   # a state has no place in the room
    with pytest.raises(CogmapError, match=r"motions: \(N, T, 2\) with N = 4 starts"):
        run.imagine(starts, plan["motions"][:2])
    with pytest.raises(CogmapError, match="finite"):
        run.imagine(starts, np.full((4, 3, 2), np.nan))


def test_the_apis_corners(run, smoke_pipeline):
    """The correspondence places the map stage was told, navigation pairs drawn as the stage
    draws them, the error by the goal's distance to the places, predictions along every walk,
    and the API in dir(cogmap)."""
    np.testing.assert_array_equal(run.correspondence_places,
                                  run.saved.states("map")["corr_positions"])
    starts, goals = run.sample_pairs(7, seed=2)
    again = run.sample_pairs(7, seed=2)
    assert starts.shape == goals.shape == (7, 2) and np.array_equal(starts, again[0])
    assert not np.array_equal(starts, goals)
    trials = run.navigate(starts, goals)
    table = run.error_by_distance(trials, width=2.0)
    assert sum(row["n"] for row in table["bins"]) == 7
    assert all(row["to"] - row["from"] == 2.0 for row in table["bins"])
    every = run.walk_states("hearing", n=3, steps=4, predictions=True)
    first = run.walk_states("hearing", n=3, steps=4)
    assert every["predicted"].shape == (3, 4, *first["predicted"].shape[1:])
    np.testing.assert_allclose(every["predicted"][0], first["predicted"], atol=1e-6)
    np.testing.assert_array_equal(every["h"], first["h"])
    assert "load_run" in dir(cogmap) and "os" not in dir(cogmap)


def test_the_reports_figures_of_the_run_and_of_given_trials(run):
    trials = run.navigate([[0.0, 0.0], [-4.0, 6.0]], [[5.0, 5.0], [3.0, -7.0]])
    shown = {"figure4": run.figure4(), "figure8": run.figure8(), "figure11": run.figure11(),
             "figure11 (given)": run.figure11(trials),
             "predictions": run.prediction_figure("map"),
             "predictions (given)": run.prediction_figure("hearing", run.walk_states("hearing", n=2))}
    assert all(isinstance(fig, Figure) and fig.axes for fig in shown.values())
    assert len(shown["figure4"].axes) == 1 + 3   # the color map, vision, hearing and touch


def run_notebook(path: Path) -> list[list]:
    """The notebook's code cells run in order in one namespace, as a Jupyter kernel runs them,
    in this process: what each cell showed (its last expression's value, if not None, then
    the pyplot figures it left open, which the inline backend shows and closes). A line magic
    (`%matplotlib inline`) is the kernel's own: skipped. An error in a cell fails the test."""
    import ast
    import matplotlib.pyplot as plt

    notebook = json.loads(path.read_text())
    assert notebook["nbformat"] == 4 and notebook["cells"]
    namespace, shown = {"__name__": "__main__"}, []
    plt.close("all")
    for number, cell in enumerate(notebook["cells"]):
        if cell["cell_type"] != "code":
            continue
        source = "".join(cell["source"])
        lines = [line for line in source.splitlines() if not line.lstrip().startswith("%")]
        tree = ast.parse("\n".join(lines), filename=f"{path.name}, cell {number}")
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        exec(compile(tree, f"{path.name}, cell {number}", "exec"), namespace)
        value = None if last is None else eval(
            compile(ast.Expression(last.value), f"{path.name}, cell {number}", "eval"), namespace)
        shown.append(([value] if value is not None else []) +
                     [plt.figure(n) for n in plt.get_fignums()])
        plt.close("all")
    return shown


@pytest.mark.slow
def test_the_example_notebook_runs_end_to_end(smoke_pipeline, monkeypatch, tmp_path):
    monkeypatch.setenv("COGMAP_RUN", str(smoke_pipeline))
    monkeypatch.chdir(tmp_path)
    notebook = Path(__file__).resolve().parent.parent / "examples" / "explore_a_run.ipynb"
    shown = run_notebook(notebook)
    figures = [value for cell in shown for value in cell if isinstance(value, Figure)]
    assert len(figures) >= 4 and all(fig.axes for fig in figures)   # the figures were shown


def test_the_map_under_other_walks_and_mask_rates_is_the_probe_on_walk_states(run):
    from cogmap.config.walks import shipped_walk, single_walk_names
    from cogmap.data import generate
    table = run.walk_generalisation("touch", n=4, rates=(0.0, 0.99))
    rows = table["rows"]
    assert [(r["walk"], r["mask"]) for r in rows] == [
        (name, rate) for name in single_walk_names() for rate in (0.0, 0.99)]
    assert table["trained_mask"] == run.config.mask.extend and table["steps"] == run.config.data.steps
    # one row again by hand: the test stream's walks (touch's start on a bump), the probe's error
    rng = generate.rng_for(run.config.data.seed, "walks:smooth_turning:touch", "test")
    drawn = generate.walks(run.room, 4, table["steps"], rng, "bump", shipped_walk("smooth_turning"))
    states = run.walk_states("touch", drawn["positions"], drawn["motions"], mask=0.99, seed=1)
    error = np.linalg.norm(run.position_probe().read(states["h"]) - states["positions"], axis=-1)
    row = rows[[(r["walk"], r["mask"]) for r in rows].index(("smooth_turning", 0.99))]
    # (the table encodes each frame once for every rate, walk_states the kept frames together:
    # the same features up to the order of the encoder's sums)
    assert row["error"] == pytest.approx(float(error.mean()), rel=1e-5)
    assert row["error_last_step"] == pytest.approx(float(error[:, -1].mean()), rel=1e-5)
    assert row["mean_step"] == pytest.approx(float(np.linalg.norm(drawn["motions"], axis=-1).mean()))
    steps = np.linalg.norm(run.draw_walks(3, 20, walk="variable_speed")[1], axis=-1)
    assert steps.std() > 0.1   # a shipped walk by name (the paper's takes unit steps)
