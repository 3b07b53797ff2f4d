"""The master knows FMUs only: no module of cosim/ imports the vawt package."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

COSIM = Path(__file__).resolve().parents[2] / "cosim"


def vawt_imports(source: str) -> list[str]:
    """Names of the ``vawt`` modules imported anywhere in ``source`` (also inside functions)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.split(".")[0] == "vawt"]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] == "vawt":
                found.append(node.module)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(
                node.func, "id", None)) in ("import_module", "__import__"):
            args = [a.value for a in node.args if isinstance(a, ast.Constant)]
            found += [a for a in args if isinstance(a, str) and a.split(".")[0] == "vawt"]
    return found


@pytest.mark.parametrize("snippet", [
    "import vawt", "import numpy, vawt.rotor as r", "from vawt.rotor import step",
    "def f():\n    from vawt import turbine_files",
    "import importlib\nimportlib.import_module('vawt.x')",
])
def test_detector_finds_vawt_imports(snippet):
    """Guard: the check below can fail."""
    assert vawt_imports(snippet)


@pytest.mark.parametrize("snippet", ["import vawtlike", "from . import vawt", "x = 'vawt'"])
def test_detector_ignores_other_names(snippet):
    assert not vawt_imports(snippet)


def test_cosim_does_not_import_vawt():
    files = sorted(COSIM.glob("*.py"))
    assert len(files) >= 8  # the check sees the package
    offenders = {f.name: vawt_imports(f.read_text()) for f in files}
    assert not {k: v for k, v in offenders.items() if v}
