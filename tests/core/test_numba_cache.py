"""numba's cache of the package's kernels follows a change of any of its modules
(vawt.numba_cache)."""

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import vawt
from vawt import numba_cache

PACKAGE = Path(vawt.__file__).parent

CALLEE = """from numba import njit


@njit(inline="always")
def value():
    return {value}
"""
KERNEL = """from numba import njit

from vawt import numba_cache  # noqa: F401
from vawt._probe_callee import value


@njit(cache=True)
def kernel():
    return value()
"""
RUN = ("from vawt._probe_kernel import kernel; "
       "print(kernel(), sum(kernel.stats.cache_hits.values()))")


def _package(folder: Path, value: float) -> None:
    """A package ``vawt`` in ``folder``: this package's cache module, and a kernel that inlines
    a function of another module of the package."""
    root = folder / "vawt"
    root.mkdir(exist_ok=True)
    (root / "__init__.py").write_text("")
    shutil.copy(PACKAGE / "numba_cache.py", root / "numba_cache.py")
    (root / "_probe_callee.py").write_text(CALLEE.format(value=value))
    (root / "_probe_kernel.py").write_text(KERNEL)


def _run(folder: Path, install: bool = True) -> tuple[float, int]:
    """The kernel's value and its cache hits, in a fresh interpreter."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(folder)
    code = RUN if install else (  # the package's locators taken out again
        "import vawt.numba_cache as n; c = n._locator_list(); "
        "c[:] = [k for k in c if not getattr(k, n._MARK, False)]; " + RUN)
    out = subprocess.run([sys.executable, "-c", code], cwd=folder, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), int(out[1])


@pytest.mark.parametrize("install", [True, False], ids=["package stamp", "numba alone"])
def test_a_changed_callee_in_another_module_recompiles_the_kernel(tmp_path, install):
    _package(tmp_path, 1.0)
    assert _run(tmp_path, install) == (1.0, 0)  # compiled, cached
    assert _run(tmp_path, install) == (1.0, 1)  # loaded from the cache
    _package(tmp_path, 2.0)  # only the callee's module changes
    if install:
        assert _run(tmp_path) == (2.0, 0)  # compiled again
        assert _run(tmp_path) == (2.0, 1)  # and cached again
    else:
        # The hazard the package stamp removes: numba alone keys the kernel on its own file
        # and loads the stale machine code. (If a numba version fixes this, this half of the
        # test says so: the package stamp is then redundant, not wrong.)
        assert _run(tmp_path, install) == (1.0, 1)


def test_the_package_kernels_use_the_package_stamp():
    from vawt import rotor_kernels

    locator = rotor_kernels.step._cache._impl.locator
    assert getattr(type(locator), numba_cache._MARK, False)
    assert numba_cache.package_root(rotor_kernels.__file__) == str(PACKAGE)
    assert numba_cache.package_root(os.path.abspath(ast.__file__)) is None


def test_every_module_with_cached_kernels_imports_the_cache_module_first():
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text()
        if "cache=True" not in text or path.name == "numba_cache.py":
            continue
        tree = ast.parse(text)
        imports = [node.lineno for node in tree.body if isinstance(node, ast.ImportFrom)
                   and node.module == "vawt" and any(a.name == "numba_cache" for a in node.names)]
        first_kernel = min(node.lineno for node in ast.walk(tree)
                           if isinstance(node, ast.keyword) and node.arg == "cache")
        assert imports and imports[0] < first_kernel, path.name
