"""Figure 8 (b)'s ablation under any method: `ablation=no_corr` tells the map and navigation
stages nothing of where map and vision agree, however many ways the method reads the
correspondence places; the other ablations leave the method as it is."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from cogmap.commands.validate import validate
from cogmap.errors import CogmapError
from cogmap.runs.identity import check_same_run, result_config
from tests.conftest import stage_on_smoke_data
from tests.test_method import spread_batch_norm

# four places none of the room's correspondence places, whose frames stand in for theirs
ELSEWHERE = np.array([[-3.0, 2.0], [4.0, 4.5], [1.0, -5.0], [-6.0, -1.5]])


@pytest.fixture(autouse=True)
def small_tensors(one_thread):
    """Smoke batches: one thread (conftest's one_thread)."""


def frames_elsewhere(module, room, prefixes):
    """The module with each named place buffer (<prefix>_vision, <prefix>_map) holding the
    frames of ELSEWHERE instead of the correspondence places'."""
    moved = copy.deepcopy(module)
    for prefix in prefixes:
        for sense, frames in (("vision", room.vision(ELSEWHERE)),
                              ("map", room.external_map(ELSEWHERE))):
            buffer = getattr(moved, f"{prefix}_{sense}")
            buffer.copy_(torch.as_tensor(frames, dtype=buffer.dtype))
    return moved


@pytest.mark.parametrize("ablation, told", [("none", True), ("no_corr", False)])
def test_no_corr_leaves_the_map_stages_loss_blind_to_the_correspondence_places(ablation, told,
                                                                              make_cfg):
    """The default method reads the places through L_corr, L_pair and the walks' start; under
    no_corr its training loss is the same whatever frames those places show (batch norm on its
    running statistics, so that the places' frames enter no statistic), and it records no place as
    told. The full model's loss moves with them."""
    module, data = stage_on_smoke_data(make_cfg("stage=map", "method=cogmap",
                                                f"ablation={ablation}"))
    assert (module.method.pair_weight > 0, module.method.walk_start == "from_pair") == (told, told)
    assert len(module.told_places()) == (4 if told else 0)
    module.eval()
    spread_batch_norm(module.net)
    batch = {k: v[:, :5] if k != "motions" else v[:, :4] for k, v in
             next(iter(data.train_dataloader())).items()}
    moved = frames_elsewhere(module, data.room, ("corr", "anchor"))
    with torch.no_grad():
        loss, moved_loss = module.training_step(batch, 0), moved.training_step(batch, 0)
    # exact: same process, same computation twice; frames a loss does not read cannot move it
    assert loss.isfinite() and (not torch.equal(loss, moved_loss)) == told


@pytest.mark.parametrize("ablation", ["none", "no_corr"])
@pytest.mark.parametrize("route", ["held", "from_pair"])
def test_the_goal_as_the_map_frames_own_state_reads_no_pair_dead_reckoning_no_encoder(
        ablation, route, make_cfg):
    """The goal as the goal map frame's own state (the default's, route 'held') goes through
    Enc^map (its weights changed, the goal state moves) and no correspondence place (their
    frames changed, it stays bit-identical), told of them or not. Dead reckoning from a pair
    (reckoned_goal's, 'from_pair') reads the places and not Enc^map, and under no_corr falls back
    to the map frame's own state."""
    module, data = stage_on_smoke_data(make_cfg("stage=navigate", "method=cogmap",
                                                f"ablation={ablation}",
                                                f"method.goal_route={route}"))
    reads_pairs = route == "from_pair" and ablation == "none"
    assert module.method.goal_route == ("from_pair" if reads_pairs else "held")
    module.eval()
    spread_batch_norm(module.net)
    goals = torch.as_tensor(data.room.external_map(np.array([[2.0, 1.0], [-4.0, 3.0]])),
                            dtype=module.pair_map.dtype)
    moved = frames_elsewhere(module, data.room, ("pair",))
    encoder = copy.deepcopy(module)
    with torch.no_grad():
        for weight in encoder.net.encoders["map"].parameters():
            weight.mul_(1.5)
        goal, moved_goal, other_goal = (m.goal_state(goals) for m in (module, moved, encoder))
    # exact: same process, same computation twice; frames it does not read cannot move it
    assert torch.equal(goal, moved_goal) != reads_pairs
    # the map's own state is its encoding; dead reckoning never passes the frame through it
    assert torch.equal(goal, other_goal) == reads_pairs
    if not reads_pairs:
        assert (goal - other_goal).abs().max() > 1e-4


@pytest.mark.parametrize("ablation", ["none", "no_corr"])
def test_a_run_saved_when_the_ablation_weighted_l_corr_is_judged_by_what_it_ran(ablation,
                                                                              make_cfg, tmp_path):
    """Runs saved before the ablation said whether the map stage is told the places named
    L_corr's weight instead: the full model's (1) is the same run as the full model's now; a
    no_corr run of then (L_corr off, the method's other uses of the places on) is another run."""
    cfg = make_cfg("stage=map", f"ablation={ablation}")
    earlier = result_config(cfg)
    told = earlier["ablation"].pop("correspondence")
    earlier["ablation"]["corr_weight"] = 1.0 if told else 0.0
    # (and the stage module of then, which took the method's keys one by one)
    module = earlier["stage"]["module"]
    for node in ("method", "ablation", "diagnostic"):
        del module[node]
    module["corr_weight"] = 1.0 if told else 0.0
    saved = tmp_path / "saved_run.yaml"
    OmegaConf.save(OmegaConf.create(earlier), saved)
    if told:
        check_same_run(saved, cfg, "run")
    else:
        with pytest.raises(CogmapError, match="corr_weight is 0.0 there"):
            check_same_run(saved, cfg, "run")
