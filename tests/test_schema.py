"""A node typed by its class (cogmap/config/schema.py): the structured config made from a constructor's
signature, and a class of one's own typed from a config directory of one's own."""
from __future__ import annotations

import dataclasses
import typing

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from hydra.utils import instantiate
from omegaconf import MISSING, OmegaConf

from cogmap.commands.cli import search_dirs
from cogmap.config.schema import config_type, register_schemas, structured_config
from cogmap.errors import CogmapError
from tests.conftest import CONF


class Sniffer:
    """A class of one's own, as a user's package would hold it."""

    def __init__(self, net, gain: float, sizes: tuple[int, ...] = (8, 8), name: str | None = None,
                 mode: typing.Literal["a", "b"] = "a", seed: int = 0, **extra):
        self.net, self.gain, self.sizes, self.name, self.mode = net, gain, sizes, name, mode


class LoudSniffer(Sniffer):
    def __init__(self, *args, volume: int = 3, **kwargs):
        super().__init__(*args, **kwargs)
        self.volume = volume


def test_a_constructor_gives_its_arguments_types_and_defaults():
    schema = structured_config(f"{__name__}.Sniffer")
    fields = {f.name: f for f in dataclasses.fields(schema)}
    # **extra has no type; what cogmap's own classes are given when built is left out (below)
    assert list(fields) == ["_target_", "net", "gain", "sizes", "name", "mode", "seed"]
    assert fields["_target_"].default == f"{__name__}.Sniffer"
    assert fields["gain"].default is MISSING                       # required: ???
    assert fields["sizes"].default_factory() == [8, 8]             # a tuple held as a list
    assert fields["mode"].type is typing.Any                      # a Literal: the class checks it
    # a constructor that passes **kwargs on: its own arguments, then its base's
    loud = [f.name for f in dataclasses.fields(structured_config(f"{__name__}.LoudSniffer"))]
    assert loud == ["_target_", "volume", "net", "gain", "sizes", "name", "mode", "seed"]
    stage = [f.name for f in dataclasses.fields(structured_config("cogmap.stages.MapStage"))]
    assert "net" not in stage and "seed" not in stage   # a stage is given them (GIVEN_WHEN_BUILT)
    assert config_type(typing.Optional[int]) == typing.Optional[int]
    assert config_type(list[float]) == typing.List[float]
    assert config_type(dict[str, typing.Callable]) is typing.Any


def test_a_class_of_ones_own_is_typed_from_ones_own_config_directory(tmp_path):
    conf = tmp_path / "conf" / "model"
    conf.mkdir(parents=True)
    (conf / "sniffing.yaml").write_text(
        "defaults:\n"
        "  - cogmap\n"
        f"  - /schema@sniffer: {__name__}.Sniffer\n"
        "  - _self_\n"
        "sniffer:\n"
        "  gain: 2\n")
    argv = [f"hydra.searchpath=[file://{tmp_path / 'conf'}]", "model=sniffing"]
    assert search_dirs(argv) == [tmp_path / "conf"]
    register_schemas(tmp_path / "conf")
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = compose("config", overrides=argv)
            assert cfg.model.sniffer.gain == 2.0 and cfg.model.sniffer.sizes == [8, 8]
            built = instantiate(cfg.model.sniffer, net="the network")
            assert (built.net, built.gain, built.sizes) == ("the network", 2.0, [8, 8])
            with pytest.raises(ConfigCompositionException):
                compose("config", overrides=[*argv, "model.sniffer.gain=loud"])
    finally:
        GlobalHydra.instance().clear()
    assert OmegaConf.get_type(cfg.model.sniffer).__name__ == "SnifferConfig"


def test_a_schema_of_a_class_that_does_not_exist_is_refused_in_one_line(tmp_path):
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "bad.yaml").write_text("defaults:\n  - /schema@x: cogmap.models.Nowhere\n")
    with pytest.raises(CogmapError, match=r"^/schema: cogmap.models.Nowhere is not an importable "
                                          r"class$"):
        register_schemas(tmp_path)
