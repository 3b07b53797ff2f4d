"""The layers of ARCHITECTURE.md, checked by parsing every import (also those inside functions).

    vawt.cli -> {vawt_experiments, vawt_campaigns, vawt_cosim, vawt_fmus} -> vawt physics <- vawt.io

* the physics modules (``src/vawt/*.py``) import neither ``vawt.io`` nor ``vawt.cli`` nor any
  application package, and open no file (no ``open(``, ``read_text``, ``write_text``);
* ``vawt.io`` imports physics records, never ``vawt.cli`` nor an application package;
* only ``vawt.cli`` imports the application packages; ``vawt_cosim`` imports no ``vawt`` code at
  all (tests/cosim/test_no_vawt_import.py holds the detector's own checks);
* the FMU adapters import ``vawt`` physics and io, not ``vawt.cli`` and not the master;
* no import cycle among the modules of ``vawt``, and no module named like a standard-library one.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = {  # import name -> folder
    "vawt": REPO / "src" / "vawt",
    "vawt_cosim": REPO / "cosim",
    "vawt_fmus": REPO / "fmus",
    "vawt_experiments": REPO / "experiments",
    "vawt_campaigns": REPO / "campaigns",
}
APPLICATION = ("vawt_cosim", "vawt_fmus", "vawt_experiments", "vawt_campaigns")


def imports(source: str) -> set[str]:
    """Absolute module names imported anywhere in ``source`` (importlib calls included)."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            found |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(
                node.func, "id", None)) in ("import_module", "__import__", "bundled"):
            found |= {a.value for a in node.args
                      if isinstance(a, ast.Constant) and isinstance(a.value, str)}
    return found


def modules(package: str) -> dict[str, set[str]]:
    """Module name -> imported names, for every .py file of a package (build output excluded)."""
    folder = PACKAGES[package]
    out = {}
    for path in sorted(folder.rglob("*.py")):
        rel = path.relative_to(folder)
        if "build" in rel.parts[:1] or "__pycache__" in rel.parts:
            continue
        parts = [package, *rel.with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = imports(path.read_text())
    return out


def starts(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


VAWT = modules("vawt")
PHYSICS = {m: i for m, i in VAWT.items()
           if not starts(m, ("vawt.io", "vawt.cli")) and m != "vawt"}


@pytest.mark.parametrize("snippet", [
    "import vawt_cosim", "def f():\n    from vawt.io import turbines",
    "import importlib\nimportlib.import_module('vawt_fmus.build')",
])
def test_detector_sees_imports(snippet):
    """Guard: the checks below can fail."""
    assert {n for n in imports(snippet) if n.startswith("vawt")}


def test_the_packages_are_seen():
    assert len(PHYSICS) >= 15 and len(modules("vawt_cosim")) >= 8
    assert {"vawt.io.turbines", "vawt.io.boxes", "vawt.cli.run"} <= set(VAWT)


def test_physics_imports_neither_io_nor_the_application():
    bad = {m: sorted(n for n in i if starts(n, ("vawt.io", "vawt.cli", *APPLICATION)))
           for m, i in PHYSICS.items()}
    assert not {m: n for m, n in bad.items() if n}


#: Core modules that read files which are not input: vawt.numba_cache digests the package's own
#: sources for numba's cache of compiled kernels (the JIT's configuration, no physics and no data).
READS_OWN_SOURCES = {"vawt.numba_cache"}


def test_physics_opens_no_file():
    offenders = []
    for module in set(PHYSICS) - READS_OWN_SOURCES:
        path = PACKAGES["vawt"].joinpath(*module.split(".")[1:]).with_suffix(".py")
        text = path.read_text()
        offenders += [f"{module}: {w}" for w in ("open(", ".read_text(", ".write_text(",
                                                 "print(", "savefig(") if w in text]
    assert not offenders


def test_io_imports_no_application():
    bad = {m: sorted(n for n in i if starts(n, ("vawt.cli", *APPLICATION)))
           for m, i in VAWT.items() if starts(m, ("vawt.io",))}
    assert not {m: n for m, n in bad.items() if n}


def test_only_the_cli_imports_the_application():
    for package in ("vawt_fmus", "vawt_experiments", "vawt_campaigns"):
        for module, names in modules(package).items():
            assert not {n for n in names if starts(n, ("vawt.cli",))}, module
    for module, names in modules("vawt_fmus").items():
        assert not {n for n in names if starts(n, ("vawt_cosim", "vawt_experiments",
                                                   "vawt_campaigns"))}, module
    for module, names in modules("vawt_cosim").items():
        assert not {n for n in names if starts(n, ("vawt", "vawt_fmus", "vawt_experiments",
                                                   "vawt_campaigns"))}, module


def test_no_import_cycle_in_vawt():
    graph = {m: {n for n in i if n in VAWT and n != m} for m, i in VAWT.items()}
    state: dict[str, int] = {}

    def visit(node, path):
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                pytest.fail("import cycle: " + " -> ".join([*path, node, nxt]))
            if nxt not in state:
                visit(nxt, [*path, node])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [])


def test_no_module_shadows_the_standard_library():
    # vawt.io is the name ARCHITECTURE.md gives the readers' package; it is only ever imported
    # as vawt.io (src/vawt is never on sys.path), unlike a module such as vawt/platform.py,
    # which a script run from inside the package folder would import in place of the standard one
    clash = [m for m in VAWT if m.split(".")[-1] in sys.stdlib_module_names and m != "vawt.io"]
    assert not clash
    assert "platform" in sys.stdlib_module_names  # guard: the check sees the standard names
