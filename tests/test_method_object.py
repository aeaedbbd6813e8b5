"""The method as one typed object: conf/method/paper.yaml is cogmap.method.Method at its
defaults, every other method file changes fields only, the object checks its own ranges, and
the stages take it whole (from its node or as the object)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from cogmap.analysis.labels import option_values
from cogmap.errors import CogmapError
from cogmap.method import Ablation, Diagnostic, Method, as_dataclass
from cogmap.stages import MapStage, NavigateStage
from tests.conftest import CONF, paper_network

FIELDS = [f.name for f in dataclasses.fields(Method)]


def test_method_paper_is_the_dataclass_at_its_defaults_and_the_others_change_fields_only():
    assert {k: v for k, v in option_values("method", "paper").items() if k in FIELDS} == \
        dataclasses.asdict(Method())
    for path in sorted((Path(CONF) / "method").glob("*.yaml")):
        own = {k for k in yaml.safe_load(path.read_text()) if k != "defaults"}
        assert own <= set(FIELDS), path.name   # a method file sets fields, nothing else


def test_told_nothing_turns_off_everything_that_reads_the_correspondence_places():
    cogmap = Method(**{k: v for k, v in option_values("method", "cogmap").items() if k in FIELDS})
    blind = cogmap.told_nothing()
    assert (blind.corr_weight, blind.pair_weight, blind.pair_gain) == (0.0, 0.0, False)
    assert (blind.walk_start, blind.consistency_target, blind.goal_route) == ("zero", "walk", "held")
    # what is not read from the places stays the method's
    assert (blind.consistency_weight, blind.path_weight, blind.corr_batch) == (
        cogmap.consistency_weight, cogmap.path_weight, cogmap.corr_batch)


@pytest.mark.parametrize("fields, message", [
    ({"goal_settle_steps": -1}, "^method.goal_settle_steps=-1: must be an integer >= 0$"),
    ({"start_feed_steps": 0}, "^method.start_feed_steps=0: must be an integer >= 1$"),
    ({"start_settle_steps": 1.5}, "^method.start_settle_steps=1.5: must be an integer >= 0$"),
    ({"walk_start": "anywhere"}, "^method.walk_start=anywhere: must be one of zero, from_pair$"),
    ({"pair_weight": -2.0}, "^method.pair_weight=-2: must be a number >= 0$"),
])
def test_the_method_checks_its_own_ranges_in_one_line_naming_the_key(fields, message):
    with pytest.raises(CogmapError, match=message):
        Method(**fields)


def test_a_node_becomes_the_object_and_an_unknown_field_is_one_line():
    assert as_dataclass(Method, {"_target_": "cogmap.method.Method", "pair_weight": 2.0},
                        "method") == Method(pair_weight=2.0)
    with pytest.raises(CogmapError, match="^stage.module.method.pair_wieght: not a field of "
                                          "Method; did you mean stage.module.method.pair_weight"):
        as_dataclass(Method, {"pair_wieght": 2.0}, "stage.module.method")
    with pytest.raises(CogmapError, match="^diagnostic.motion_source=robot"):
        as_dataclass(Diagnostic, {"motion_source": "robot"}, "diagnostic")


def test_the_stages_take_the_method_whole_as_a_node_or_as_the_object():
    net = paper_network()
    by_node = MapStage(net, {"path_weight": 1.0}, ["encoders.map"], prob_mask=0.8, lr=1e-3)
    by_object = MapStage(net, Method(path_weight=1.0), ["encoders.map"], prob_mask=0.8, lr=1e-3)
    assert by_node.method == by_object.method and by_node.hparams == by_object.hparams
    assert by_node.hparams["method"]["path_weight"] == 1.0   # plain data, for the checkpoint
    blind = NavigateStage(net, Method(goal_route="from_pair", pair_gain=True), ["navigator"],
                          steps=3, lr=1e-3, ablation=Ablation(correspondence=False))
    assert (blind.method.goal_route, blind.method.pair_gain) == ("held", False)
