"""The outcome of a commanded motion (cogmap.models.MotionOutcome) and where the network uses
it: untaught, never called; taught, every motion of a walk and of internal simulation goes
through it; the walls stage teaches it only in a room with walls, with a method that learns them."""
from __future__ import annotations

import pytest
import torch
from hydra.utils import instantiate

from cogmap.errors import CogmapError
from cogmap.models import MotionOutcome
from cogmap.runs.checkpoints import load_into, save_model
from cogmap.stages import WallsStage
from cogmap.stages.network import build_network
from tests.conftest import composed


@pytest.fixture
def net(one_thread):
    return build_network(composed().model.net, 0).eval()


def walk(net, seed: int = 0, steps: int = 12):
    g = torch.Generator().manual_seed(seed)
    features = torch.randn(3, steps, net.lstm.feature_size, generator=g)
    motions = torch.randn(3, steps, net.lstm.motion_size, generator=g)
    return features, motions


class Stopped(MotionOutcome):
    """An outcome that stops every motion: the walls everywhere."""

    def forward(self, h, motion):
        return torch.zeros_like(motion)


def test_an_untaught_outcome_is_never_called_and_changes_nothing(net):
    assert net.outcome is not None and not net.knows_walls
    without = build_network(composed().model.net, 0).eval()
    without.outcome = None
    features, motions = walk(net)
    # the same process, the same fused call: bit for bit
    with torch.no_grad():
        assert torch.equal(net.walk_lstm(features, motions)[0],
                           without.walk_lstm(features, motions)[0])
    # ... and building it draws nothing that the other parts' weights depend on
    for (name, a), b in zip(net.lstm.state_dict().items(), without.lstm.state_dict().values()):
        assert torch.equal(a, b), name


def test_a_taught_outcome_steps_the_lstm_with_the_motions_it_gives(net):
    features, motions = walk(net)
    with torch.no_grad():
        fused, _ = net.walk_lstm(features, motions)
        net.outcome.taught.fill_(True)
        assert net.knows_walls
        # its last layer starts at zero: the identity, stepped one step at a time (another
        # order of the sums than the fused call's, hence the tolerance)
        stepped, _ = net.walk_lstm(features, motions)
        torch.testing.assert_close(stepped, fused, atol=1e-5, rtol=1e-5)
        net.outcome.net[-1].bias.fill_(0.5)
        moved, _ = net.walk_lstm(features, motions)
    assert (moved - fused).abs().max() > 1e-2


def test_a_motion_of_zero_stays_zero_whatever_the_outcome_learnt():
    outcome = MotionOutcome(hidden_size=8, width=4)
    with torch.no_grad():
        outcome.net[-1].bias.fill_(3.0)
    h = torch.randn(5, 8)
    assert torch.equal(outcome(h, torch.zeros(5, 2)), torch.zeros(5, 2))
    assert not torch.allclose(outcome(h, torch.ones(5, 2)), torch.ones(5, 2))


def test_internal_simulation_moves_as_the_outcome_says(net):
    h_goal = torch.randn(4, net.lstm.hidden_size)
    start = net.lstm.one_step_state(torch.randn(4, net.lstm.feature_size))
    with torch.no_grad():
        free = net.navigate(h_goal, start, 6)
        net.outcome = Stopped(net.lstm.hidden_size)
        untaught = net.navigate(h_goal, start, 6)
        net.outcome.taught.fill_(True)
        stopped = net.navigate(h_goal, start, 6)
        standing = net.lstm.run_on_state(start, 6)
    torch.testing.assert_close(untaught["state"][0], free["state"][0], atol=0, rtol=0)
    # every motion stopped: the imagined robot stands where it started, as with no motion at all
    torch.testing.assert_close(stopped["state"][0], standing[0], atol=1e-5, rtol=1e-5)
    assert (stopped["state"][0] - free["state"][0]).abs().max() > 1e-3
    # the motions it returns are the commanded ones, which the robot executes in the room
    assert stopped["motions"].abs().sum() > 0


def test_a_checkpoint_written_before_the_outcome_loads_with_it_untaught(net, tmp_path):
    old = build_network(composed().model.net, 1)
    old.outcome = None
    save_model(old, tmp_path / "old.pt", "map")
    load_into(net, tmp_path / "old.pt")
    torch.testing.assert_close(net.lstm.lstm.weight_ih_l0, old.lstm.lstm.weight_ih_l0,
                               atol=0, rtol=0)
    assert not net.knows_walls
    # one whose outcome does not fit is refused, not dropped
    wide = instantiate(composed("model.net.outcome.width=16").model.net)
    save_model(wide, tmp_path / "wide.pt", "walls")
    with pytest.raises(CogmapError, match="outcome"):
        load_into(net, tmp_path / "wide.pt")


def test_the_walls_stage_needs_an_outcome_and_trains_nothing_else(net):
    stage = WallsStage(net, "vision", prob_mask=0.9, lr=0.001)
    assert stage.trainable == ["outcome"]
    assert {n for n, p in net.named_parameters() if p.requires_grad} == {
        n for n, _ in net.named_parameters() if n.startswith("outcome.")}
    net.outcome = None
    with pytest.raises(CogmapError, match="model.net.outcome is null"):
        WallsStage(net, "vision", prob_mask=0.9, lr=0.001)


@pytest.mark.parametrize("overrides, walls", [
    (("room=doorway",), True), (("room=pillar",), True), (("room=chambers",), True),
    ((), False), (("room=doorway", "method=paper"), False),
    (("room=doorway", "method.learn_walls=false"), False)])
def test_the_pipeline_has_a_walls_stage_where_the_method_learns_walls_in_a_walled_room(
        overrides, walls):
    steps = [key for key, _, _ in composed(*overrides).pipeline]
    assert ("walls" in steps) is walls
    if walls:
        assert steps[steps.index("walls") - 1:] == ["map", "walls", "navigate"]


class Seeing:
    """A stand-in network whose state is where the robot is (it always knows), or, with
    `integrate`, where the commanded motions lead from the first frame (it never knows walls)."""

    def __init__(self, integrate: bool):
        self.integrate = integrate

    def parameters(self):
        return iter([torch.zeros(1)])

    def predict(self, modality, obs, motions, keep):
        if self.integrate:
            return {"h": obs[:, :1] + motions.cumsum(1)}
        return {"h": obs[:, 1:motions.shape[1] + 1]}


@pytest.mark.parametrize("integrate", [False, True])
def test_pushes_in_the_dark_read_the_state_against_the_robot_and_the_point_through(integrate):
    from cogmap.measures.pushes import pushes_in_the_dark
    from cogmap.sim import Room
    room = Room(inner_walls=(((0.0, -10.0), (0.0, 10.0)),))
    pushed = pushes_in_the_dark(Seeing(integrate), room, lambda p: p, lambda h: h, n=200)
    assert pushed["pushes"] > 20 and pushed["robot_to_through_wall"] > 1.0
    if integrate:   # imagination through the wall: at the point through, far from the robot
        assert pushed["through_wall"] < 1e-4
        assert pushed["at_wall"] == pytest.approx(pushed["robot_to_through_wall"], rel=1e-4)
    else:           # a state that knows the wall: at the robot
        assert pushed["at_wall"] < 1e-6 and pushed["open"] < 1e-6
        assert pushed["through_wall"] == pytest.approx(pushed["robot_to_through_wall"], rel=1e-4)
