"""A run someone shares is data: reading it (cogmap.load_run, cogmap-report, a model.pt) builds
only the classes cogmap's configs name, and parses its YAML within bounds."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

import cogmap
from cogmap.commands.report import main as report_main
from cogmap.errors import CogmapError
from cogmap.runs.checkpoints import load_model
from cogmap.runs.trusted import build, check_targets, read_config

pytestmark = pytest.mark.slow   # (they read the smoke pipeline)


def hostile(victim: Path) -> dict[str, dict]:
    """Nodes that would write, copy, open, link or make `victim` if they were built."""
    return {
        "write_text": {"_target_": "cogmap.runs.io.write_text", "_args_": [str(victim), "pwned"]},
        "copyfile": {"_target_": "shutil.copyfile", "_args_": [__file__, str(victim)]},
        "open": {"_target_": "builtins.open", "_args_": [str(victim), "w"]},
        "symlink": {"_target_": "os.symlink", "_args_": ["/etc/passwd", str(victim)]},
        "makedirs": {"_target_": "os.makedirs", "_args_": [str(victim)]},
        "own_module": {"_target_": "my_own_module.make", "_args_": [str(victim)]},
    }


@pytest.fixture
def run_copy(smoke_pipeline, tmp_path) -> Path:
    run = tmp_path / "run"
    shutil.copytree(smoke_pipeline, run)
    return run


def plant(config_file: Path, key: str, node: dict) -> None:
    config = OmegaConf.load(config_file)
    OmegaConf.update(config, key, node, force_add=True, merge=False)
    OmegaConf.save(config, config_file)


@pytest.mark.parametrize("name", list(hostile(Path("x"))))
@pytest.mark.parametrize("where", ["room", "map_stage_module", "navigate_net"])
def test_loading_a_run_never_builds_a_target_its_files_name(run_copy, tmp_path, name, where):
    victim = tmp_path / "victim"
    node = hostile(victim)[name]
    if where == "room":   # read from the run's own record of its config
        plant(run_copy / "run_config.yaml", "room.fields", node)
    elif where == "map_stage_module":
        plant(run_copy / "map" / "config.yaml", "stage.module.extra", node)
    else:
        plant(run_copy / "navigate" / "config.yaml", "model.net.navigator", node)
    with pytest.raises(CogmapError, match=r"names '.*', which no config of cogmap's names"):
        cogmap.load_run(run_copy)
    assert not victim.exists() and not victim.is_symlink()


def test_the_report_refuses_a_run_that_names_a_foreign_target_in_one_line(run_copy, tmp_path,
                                                                           capsys):
    victim = tmp_path / "victim"
    plant(run_copy / "run_config.yaml", "room", hostile(victim)["write_text"])
    with pytest.raises(SystemExit) as stop:
        report_main([str(run_copy)])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "room: _target_ names 'cogmap.runs.io.write_text'" in err
    assert not victim.exists()


def test_a_model_file_that_names_a_foreign_target_builds_nothing(smoke_pipeline, tmp_path):
    victim = tmp_path / "victim"
    saved = torch.load(smoke_pipeline / "map" / "model.pt", weights_only=True)
    saved["net"] = {**saved["net"], "navigator": hostile(victim)["makedirs"]}
    torch.save(saved, tmp_path / "model.pt")
    with pytest.raises(CogmapError, match="net: navigator._target_ names 'os.makedirs'"):
        load_model(tmp_path / "model.pt")
    assert not victim.exists()


def test_an_interpolation_cannot_smuggle_a_target_in(tmp_path):
    victim = tmp_path / "victim"
    node = OmegaConf.create({"name": "builtins.open",
                             "room": {"_target_": "${name}", "_args_": [str(victim), "w"]}})
    with pytest.raises(CogmapError, match="builtins.open"):
        build(node.room, "run")
    assert not victim.exists()


def test_a_class_of_the_users_own_config_directory_is_built_once_that_directory_is_given(
        tmp_path, monkeypatch):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "my_senses.py").write_text("def smell(x=1):\n    return ('smelt', x)\n")
    monkeypatch.syspath_prepend(str(tmp_path / "pkg"))
    node = {"_target_": "my_senses.smell", "x": 3}
    with pytest.raises(CogmapError, match="my_senses.smell"):
        check_targets(node, "run")
    conf = tmp_path / "conf" / "modalities"
    conf.mkdir(parents=True)
    (conf / "smell.yaml").write_text("modalities:\n  smell:\n    sense: {_target_: my_senses.smell}\n")
    cogmap.runs.trusted.trust_config_dirs([tmp_path / "conf"])
    try:
        assert build(node, "run") == ("smelt", 3)
    finally:
        cogmap.runs.trusted._user_dirs.clear()


def test_cogmaps_own_run_configs_pass_and_read_as_omegaconf_reads_them(smoke_pipeline):
    for path in [smoke_pipeline / "run_config.yaml", *smoke_pipeline.glob("*/config.yaml")]:
        check_targets(read_config(path), str(path))
        # (read by PyYAML's C parser with OmegaConf's rules: the same config to the last key)
        assert OmegaConf.to_container(read_config(path)) == \
            OmegaConf.to_container(OmegaConf.create(path.read_text()))


def test_a_run_configs_scalars_read_as_omegaconf_reads_them(tmp_path):
    path = tmp_path / "run_config.yaml"
    path.write_text("lr: 1e-3\nday: 2026-12-24\nfar: .inf\nname: null\nflag: yes\n")
    assert OmegaConf.to_container(read_config(path)) == \
        OmegaConf.to_container(OmegaConf.create(path.read_text()))
    # exact: "1e-3" parsed to the nearest float, as the literal is (no arithmetic to round)
    assert read_config(path).lr == 0.001 and read_config(path).day == "2026-12-24"


@pytest.mark.parametrize("text, why", [
    ("a: &x [1, 2]\nb: *x\n", "anchors or aliases"),
    ("- 1\n- 2\n", "not a mapping"),
    ("a: [1, 2\n", "not valid YAML"),
    ("a: 1\na: 2\n", "not valid YAML"),          # a key twice, as OmegaConf refuses it
    ("3\n", "not a mapping"),
    ("a: !!python/name:os.system\n", "not valid YAML"),
])
def test_a_run_config_is_parsed_within_bounds(tmp_path, text, why):
    path = tmp_path / "run_config.yaml"
    path.write_text(text)
    with pytest.raises(CogmapError, match=why):
        read_config(path)


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 12)]
    path = tmp_path / "run_config.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(CogmapError, match="anchors or aliases"):
        read_config(path)


def test_an_oversized_run_config_is_refused_unread(tmp_path):
    path = tmp_path / "run_config.yaml"
    with open(path, "wb") as handle:
        handle.truncate(64 << 20)   # sparse: costs no disk
    with pytest.raises(CogmapError, match="larger than any run's config"):
        read_config(path)


def test_load_run_of_a_run_with_an_alias_bomb_is_one_line(run_copy):
    (run_copy / "run_config.yaml").write_text("a: &a [1]\nb: [*a, *a]\n")
    with pytest.raises(CogmapError, match="anchors or aliases"):
        cogmap.load_run(run_copy)

