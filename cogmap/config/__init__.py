"""The config: its schemas and checks (validate), the room and modalities as config, how a run's
options are named (labels), and CONF_DIR, the shipped config groups."""
from pathlib import Path

CONF_DIR = Path(__file__).resolve().parent.parent.parent / "conf"
# The config groups a command line may choose an option of (`method=paper`).
GROUPS = ("stage", "modalities", "method", "pretraining", "ablation", "diagnostic", "experiment",
          "trainer", "room", "walk", "model", "model/motion_generator", "logger", "callbacks", "paths")
