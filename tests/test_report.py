"""cogmap-report on a real smoke pipeline run: report.md, figures, analysis.json and
TensorBoard; a partial run reports its missing stages as "not run"; a directory that is not a
run is a one-line error with exit status 2. (Smoke states are noise, so only the plumbing and
the layout are checked here, not the verdicts.)"""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from cogmap.analysis.curves import curves
from cogmap.analysis.markdown import fmt, navigation_lines, steering_verdict
from cogmap.analysis.measures import analyse_run, nav_endpoints
from cogmap.analysis.rundir import open_dir
from cogmap.commands.report import group_labels, main as report_main, methods_of, write_report
from tests.conftest import run_command

STAGES = ["pretrain", "extend_hearing", "extend_touch", "map", "navigate"]
FIGURES = ["fig4_ica_modalities", "fig8_map_states", "fig11_navigation",
           "navigation_error_histogram", "probe_error_vs_steps", "predictions_vision",
           "predictions_hearing", "predictions_touch", "predictions_map"]


@pytest.fixture(scope="module")
def smoke_run(smoke_pipeline) -> Path:
    return smoke_pipeline


@pytest.fixture(scope="module")
def report(smoke_run) -> Path:
    """The report cogmap-pipeline wrote at its end."""
    return smoke_run / "report.md"


def test_report_lays_the_paper_beside_every_stage(report, smoke_run):
    text = report.read_text()
    assert "2.2 ± 0.9" in text
    for stage in STAGES:
        assert stage in text
    # each claim's row and each target's line carries the verdict claims.py gave it
    analysis = json.loads((smoke_run / "analysis.json").read_text())
    lines = text.splitlines()
    for row in analysis["claims"]:
        [line] = [l for l in lines if l.startswith(f"| {row['name']} | {row['paper']} |")]
        assert line.endswith(f"| **{row['status']}** |"), line
    for row in analysis["targets"]:
        [line] = [l for l in lines if l.startswith("- [") and f" {row['name']} {row['criterion']}: " in l]
        assert line.endswith(f"— **{row['status']}**"), line
    # the smoke schedule's figures mean nothing: no claim it could evaluate is judged, and the
    # report says so first
    statuses = {row["status"] for row in analysis["claims"]}
    assert statuses == {"not judged (smoke)", "not run"}
    assert "The smoke schedule: a few steps for the tests" in lines[2]
    ablations = [r for r in analysis["claims"] if "Fig. 8 b" in r["name"] or "Fig. 9" in r["name"]]
    assert ablations and all(r["status"] == "not run" for r in ablations)   # need ablation runs
    assert "Stage targets" in text and "tensorboard --logdir" in text
    # the run says what computed it: its thread count and processor, each time it started
    [machine] = json.loads((smoke_run / "machine.json").read_text())
    assert machine["threads"] >= 1 and machine["cores"] >= 1 and machine["accelerator"] == "cpu"
    assert f"| {machine['threads']} thread" in text
    # the units' rate maps, vision's and the map's, from the saved held-out walks
    for modality in ("vision", "map"):
        assert f"![rate_maps_{modality}](figures/rate_maps_{modality}.png)" in text
        assert (smoke_run / "figures" / f"rate_maps_{modality}.png").stat().st_size > 10_000
    map_metrics = json.loads((smoke_run / "map" / "metrics.json").read_text())
    assert f"as the walk's displacements: R² {fmt(map_metrics['motion_r2'])}" in text
    assert f"from the walk's displacement: R² {fmt(map_metrics['motion_gradient_r2'])}" in text
    assert f"map states {map_metrics['state_memory']:.3f}, vision states" in text
    # (as the report writes a number: three decimals, three digits from 100 on; a smoke R² can
    # be far below zero)
    assert f"positions: R² {fmt(map_metrics['vision_readout_affine_r2'])}, error" in text
    assert (f"vision probe error {map_metrics['vision_at_map_mask_cross_error']:.3f} units"
            in text)
    assert ("on the goal states h_goal (from the goal map's own state (its frame through "
            "Enc^map and the frozen LSTM)): error") in text
    assert ("own state h = LSTM(Enc^map(x_p), 0) (the frame seen 2 steps, then run on 5 steps "
            "without input), by the probe") in text
    nav_metrics = json.loads((smoke_run / "navigate" / "metrics.json").read_text())
    assert (f"steers by the vision probe ends {nav_metrics['steered_error_mean']:.2f} ± "
            in text)
    # the map under every shipped walk and mask rate, for each modality learnt on the LSTM
    walks = analysis["runs"][0]["walks"]
    assert list(walks) == ["vision", "hearing", "touch"]
    assert "### Under other walks and mask rates" in text
    for modality, found in walks.items():
        assert f"**{modality}** ({found['n']} walks of {found['steps']} steps each" in text
        row = next(r for r in found["rows"] if r["walk"] == "wall_following" and r["mask"] == 0)
        assert f"| wall_following ({row['mean_step']:.2f} a step) | {row['error']:.3f} |" in text


def test_figures_are_real_images_linked_from_the_report(report, smoke_run):
    text = report.read_text()
    for name in FIGURES:
        png = smoke_run / "figures" / f"{name}.png"
        assert f"(figures/{name}.png)" in text
        image = imread(png)
        assert image.shape[0] > 200 and image.shape[1] > 200
        assert image[..., :3].std() > 0.02, f"{name} looks blank"
    for link in re.findall(r"\]\((figures/[^)]+)\)", text):
        assert (smoke_run / link).is_file()


def test_analysis_json_holds_the_numbers(report, smoke_run):
    analysis = json.loads((smoke_run / "analysis.json").read_text())
    run = analysis["runs"][0]
    metrics = json.loads((smoke_run / "pretrain" / "metrics.json").read_text())
    vision = run["modalities"]["vision"]
    # the report's probe is the stage's probe, from the same saved states
    assert vision["probe"]["r2"] == pytest.approx(metrics["probe_r2"], rel=1e-4, abs=1e-4)
    for key in ("shuffled_probe", "participation_ratio", "own_ica_axes",
                "error_by_steps_since_input", "untrained"):
        assert vision[key] is not None, key
    assert np.isfinite(vision["untrained"]["probe"]["r2"])
    for m in ("hearing", "touch", "map"):
        assert {"probe", "vision_probe", "vision_ica_axes"} <= run["modalities"][m].keys()
    nav = json.loads((smoke_run / "navigate" / "metrics.json").read_text())
    assert run["navigation"]["error_mean"] == pytest.approx(nav["error_mean"], rel=1e-5)
    assert {"within_1", "within_2", "within_3", "histogram"} <= run["navigation"].keys()
    statuses = {row["status"] for row in analysis["claims"] + analysis["targets"]}
    assert statuses <= {"not judged (smoke)", "not run"}   # (the smoke schedule)


def test_tensorboard_gets_figures_scalars_and_the_embedding(report, smoke_run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    tb = smoke_run / "tb_report"
    events = EventAccumulator(str(tb), size_guidance={"images": 0})
    events.Reload()
    for name in FIGURES:  # each figure as the report saved it
        (image,) = events.Images(f"report/{name}")
        height, width = imread(smoke_run / "figures" / f"{name}.png").shape[:2]
        assert (image.height, image.width) == (height, width), name
    assert "navigation/error_mean" in events.Tags()["scalars"]
    assert (tb / "projector_config.pbtxt").is_file()  # add_embedding wrote its projector data


@pytest.mark.parametrize("removed", [["navigate"], STAGES[1:]], ids=["no-navigate", "pretrain-only"])
def test_a_partial_run_reports_not_run(smoke_run, tmp_path, removed):
    partial = tmp_path / "partial"
    shutil.copytree(smoke_run, partial, ignore=shutil.ignore_patterns("report.md", "figures",
                                                                      "tb_report", "analysis.json"))
    for stage in removed:
        shutil.rmtree(partial / stage)
    text = write_report(partial).read_text()
    assert "Figure 11: not run" in text
    analysis = json.loads((partial / "analysis.json").read_text())
    assert analysis["runs"][0]["navigation"] is None
    assert all(analysis["runs"][0]["stages"][s] == "not run" for s in removed)
    nav_claim = next(r for r in analysis["claims"] if r["name"].startswith("navigation error"))
    assert nav_claim["status"] == "not run"
    assert (partial / "figures" / "fig4_ica_modalities.png").is_file()


@pytest.mark.parametrize("make", [lambda tmp: tmp / "missing", lambda tmp: tmp],
                         ids=["missing", "not-a-run"])
def test_user_errors_are_one_line_and_exit_2(tmp_path, make):
    target = make(tmp_path)
    result = run_command(report_main, str(target), cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cogmap-report: error: ")
    assert str(target) in lines[0]


def test_a_sweep_over_a_method_key_is_drawn_as_a_curve_per_method(smoke_run, tmp_path):
    """Jobs that differ in method.corr_grid give a curve for each method, x in pairs (n x n);
    the numbers are the jobs' own (smoke states: only the plumbing is checked)."""
    from omegaconf import OmegaConf
    sweep = tmp_path / "sweep"
    for i, (method, grid) in enumerate([("cogmap", 2), ("cogmap", 3), ("paper", None),
                                        ("paper", 3)]):
        job = sweep / f"{i}_job"
        shutil.copytree(smoke_run, job, ignore=shutil.ignore_patterns(
            "report.md", "figures", "tb_report", "analysis.json", ".cogmap-written.json"))
        cfg = OmegaConf.load(job / "run_config.yaml")
        cfg.method = OmegaConf.create({"name": method, "corr_grid": grid,
                                       "goal_settle_steps": 30 if method == "cogmap" else 0})
        OmegaConf.save(cfg, job / "run_config.yaml")
    text = write_report(sweep).read_text()
    analysis = json.loads((sweep / "analysis.json").read_text())
    curve = analysis["curves"]["corr_grid"]
    assert set(curve) == {"cogmap", "paper"}
    assert curve["cogmap"]["x"] == [4, 9] and curve["paper"]["x"] == [4, 9]
    nav = json.loads((smoke_run / "navigate" / "metrics.json").read_text())["error_mean"]
    assert curve["paper"]["navigation error"]["mean"] == pytest.approx([nav, nav], rel=1e-5)
    assert "## Curve: against corr_grid" in text
    assert imread(sweep / "figures" / "curve_corr_grid.png").shape[0] > 100
    for i, rate in enumerate([0.8, 0.99]):  # the map stage's masking rate (its footnote)
        cfg = OmegaConf.load(sweep / f"{i + 2}_job" / "run_config.yaml")
        cfg.method.corr_grid, cfg.mask.map = None, rate
        OmegaConf.save(cfg, sweep / f"{i + 2}_job" / "run_config.yaml")
    # (the curves as the report computes them, without drawing the sweep's figures again)
    _, runs = open_dir(sweep)
    swept = curves(runs, [analyse_run(run, nav_endpoints(run)) for run in runs])
    assert swept["mask.map"]["paper"]["x"] == [0.8, 0.99] and "paper" not in swept["corr_grid"]


def test_a_sweep_over_rooms_keeps_each_rooms_runs_apart(smoke_run, tmp_path):
    """Jobs of one method and seed in two rooms are two groups, each checked on its own, not
    one room's run taken for another seed of the other's (smoke states: the plumbing only)."""
    from omegaconf import OmegaConf
    sweep = tmp_path / "sweep"
    for i, walls in enumerate([[], [[[0.0, -10.0], [0.0, -2.0]], [[0.0, 2.0], [0.0, 10.0]]]]):
        job = sweep / f"{i}_job"
        shutil.copytree(smoke_run, job, ignore=shutil.ignore_patterns(
            "report.md", "figures", "tb_report", "analysis.json", ".cogmap-written.json"))
        cfg = OmegaConf.load(job / "run_config.yaml")
        cfg.room.inner_walls = walls
        cfg.room.inner_wall_colors = [[0.8, 0.2, 0.8], [0.0, 0.8, 0.8]][:len(walls)]
        OmegaConf.save(cfg, job / "run_config.yaml")
        if i == 0:   # one room's runs alone: one group, named by its method only (as the report
            # groups them, without drawing its figures twice)
            (method,) = methods_of(group_labels(open_dir(sweep)[1]))
    text = write_report(sweep).read_text()
    analysis = json.loads((sweep / "analysis.json").read_text())
    groups = [f"{method} in paper", f"{method} in doorway"]
    assert analysis["methods"] == groups
    assert {row["method"] for row in analysis["claims"]} == set(groups)
    for group in groups:
        assert f"## The paper's claims, checked on method {group}" in text
        assert f"method {group} (smoke; 1 seed)" in text


def test_the_navigation_section_says_how_the_start_was_read(smoke_run, report):
    """The report names the start state's reading: the default's frame held and run on; a run
    saved before the start was a method field (no such keys) read the one-step state."""
    nav = json.loads((smoke_run / "analysis.json").read_text())["runs"][0]["navigation"]
    assert (nav["start_feed_steps"], nav["start_settle_steps"]) == (2, 5)   # the default's
    held = "h_start (the start's vision frame seen 2 steps, then run on 5 steps without input)"
    assert held in navigation_lines(nav) and held in report.read_text()
    for key in ("start_feed_steps", "start_settle_steps"):
        del nav[key]
    assert "h_start (the start's vision frame seen once, the one-step state of Eq. 5)" in \
        navigation_lines(nav)


def test_steering_verdict_follows_the_numbers():
    nav = {"error_mean": 2.8, "nav_loss": 0.36}
    assert "minimum is not at the goal" in steering_verdict(
        {**nav, "steered_error_mean": 1.9, "steered_nav_loss": 0.38})
    assert "stopped short" in steering_verdict(
        {**nav, "steered_error_mean": 1.9, "steered_nav_loss": 0.30})
    assert "not nearer" in steering_verdict(
        {**nav, "steered_error_mean": 8.7, "steered_nav_loss": 0.28})


def test_a_room_of_ones_own_is_named_by_its_own_name(smoke_run, tmp_path):
    """A run in a room file of the user's own (room=onewall from their config directory) is
    named so in reports, as Hydra recorded the choice; a shipped room by what it is."""
    import shutil
    from omegaconf import OmegaConf
    from cogmap.analysis.rundir import Run
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(smoke_run / "run_config.yaml", run / "run_config.yaml")
    assert Run(run).room_name == "paper"
    (run / ".hydra").mkdir()
    for choice, named in (("paper", "paper"), ("onewall", "onewall")):
        OmegaConf.save(OmegaConf.create({"hydra": {"runtime": {"choices": {"room": choice}}}}),
                       run / ".hydra" / "hydra.yaml")
        assert Run(run).room_name == named


def test_each_stages_tensorboard_has_its_lr_its_final_figures_once_and_navigation_in_room_units(
        smoke_run):
    """A stage's own TensorBoard run: the learning rate each epoch, every final figure once
    (with the hyper-parameters that compare runs in the HParams tab), navigation's error in
    room units each epoch, and prediction images at three times their size."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    def events(stage):
        accumulator = EventAccumulator(str(smoke_run / stage / "tb"),
                                       size_guidance={"images": 0, "scalars": 0})
        accumulator.Reload()
        return accumulator

    navigate, vision = events("navigate"), events("pretrain")
    assert "val/error" in navigate.Tags()["scalars"] and "lr-Adam" in navigate.Tags()["scalars"]
    assert len(navigate.Scalars("final/error_mean")) == 1
    nav = json.loads((smoke_run / "navigate" / "metrics.json").read_text())
    assert navigate.Scalars("final/error_mean")[0].value == pytest.approx(nav["error_mean"])
    (image, *_) = vision.Images("predictions/vision")
    assert image.height == 3 * (2 * 18)   # two rows of 16-pixel frames, framed, tripled
