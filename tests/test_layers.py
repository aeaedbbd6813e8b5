"""The package's layers import downwards only: sim and models at the bottom, then measures, then
the stages and data, then training, then the report. A stage that imported the report (or the
report's helpers that import the stages) would tie the method to how it is written up."""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "cogmap"

# package -> the cogmap packages and modules it must not import
FORBIDDEN = {
    "sim": ("models", "measures", "stages", "data", "analysis", "train", "pipeline", "report"),
    "models": ("measures", "stages", "data", "analysis", "train", "pipeline", "report"),
    "measures": ("stages", "data", "analysis", "train", "pipeline", "report"),
    "stages": ("analysis", "train", "pipeline", "report", "sweep"),
    "data": ("stages", "analysis", "train", "pipeline", "report"),
}


def cogmap_imports(path: Path) -> set[str]:
    """The cogmap modules a file imports anywhere in it (inside functions too)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found |= {n.split(".")[1] for n in names if n.startswith("cogmap.")}
    return found


def test_each_layer_imports_only_the_layers_below_it():
    wrong = []
    for package, forbidden in FORBIDDEN.items():
        for path in sorted((PACKAGE / package).glob("*.py")):
            wrong += [f"{path.relative_to(PACKAGE)} imports cogmap.{name}"
                      for name in sorted(cogmap_imports(path) & set(forbidden))]
    assert not wrong, wrong
