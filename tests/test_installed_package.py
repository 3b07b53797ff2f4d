"""What the README shows, from a non-editable install, run from a folder outside the repository.

The wheel is built from this checkout, installed (without its dependencies, which the test
environment already has) into a fresh virtual environment, and the commands run from a temporary
folder with a private ``XDG_DATA_HOME``, so that nothing is found through the checkout: bundled
turbines and systems by name, ``vawt build-fmus`` into its default location (the user's data
folder, never site-packages) and ``vawt run floating_vawt`` finding the FMUs there.

The fresh environment sees the dependencies where the running interpreter has them, whether that
is the system's Python (as ``.ci/run`` runs the tests) or a virtual environment of its own: a
``.pth`` file lists the running interpreter's site-packages folders (``--system-site-packages``
would give the system's, which a virtual environment's dependencies are not in). Those folders
are added as plain paths, so the ``.pth`` files inside them are not run: the checkout's own
editable install (a ``.pth`` with an import finder) stays out, and a module missing from the
wheel cannot be found through it.
"""

from __future__ import annotations

import os
import site
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _run(command, cwd, env, timeout=600):
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=timeout, check=False)
    assert result.returncode == 0, f"{command}:\n{result.stdout}\n{result.stderr}"
    return result


def _site_folders():
    """The running interpreter's site-packages folders (its own, a virtual environment's base
    ones if it includes them, the user's), where the dependencies are installed."""
    folders = list(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        folders.append(site.getusersitepackages())
    return [f for f in folders if os.path.isdir(f)]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin folder, environment, working folder) of a venv holding the installed wheel."""
    root = tmp_path_factory.mktemp("installed")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "VAWT_MODELS_DIR", "VAWT_FMU_DIR")}
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(REPO), "-w",
          str(root / "dist")], root, env)
    wheels = sorted((root / "dist").glob("vawt_cosim-*.whl"))
    assert len(wheels) == 1
    venv.create(root / "venv", with_pip=True)
    bin_dir = root / "venv" / "bin"
    purelib = _run([str(bin_dir / "python"), "-c",
                    "import sysconfig; print(sysconfig.get_path('purelib'))"], root, env)
    (Path(purelib.stdout.strip()) / "_running_interpreter.pth").write_text(
        "".join(f"{folder}\n" for folder in _site_folders()))
    _run([str(bin_dir / "python"), "-m", "pip", "install", "-q", "--no-deps", str(wheels[0])],
         root, env)
    work = root / "work"
    work.mkdir()
    env |= {"XDG_DATA_HOME": str(root / "data"), "MPLBACKEND": "Agg",
            "PATH": f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"}
    return bin_dir, env, work


def test_the_package_is_not_the_checkout(installed):
    bin_dir, env, work = installed
    out = _run([str(bin_dir / "python"), "-c",
                "import vawt, vawt_cosim, vawt_fmus, vawt_models; "
                "from vawt.io.bundled import models_dir, fmu_dir; "
                "print(vawt.__file__); print(models_dir()); print(fmu_dir())"], work, env)
    package, models, fmus = out.stdout.split()
    assert "site-packages" in package and "site-packages" in models
    venv_root = bin_dir.parent.resolve()  # the wheel in the fresh environment, nothing else
    assert Path(package).resolve().is_relative_to(venv_root), package
    assert Path(models).resolve().is_relative_to(venv_root), models
    assert str(REPO) not in package + models + fmus
    assert "site-packages" not in fmus  # FMUs are built into the user's data folder


def test_bundled_turbine_by_name(installed):
    bin_dir, env, work = installed
    _run([str(bin_dir / "vawt"), "performance", "sandia17m", "--rpm", "33.6", "--wind", "8:8:1",
          "--rows", "4", "--columns", "12", "--revolutions", "3", "--out", "curve.csv"], work, env)
    header, row = (work / "curve.csv").read_text().splitlines()[:2]
    assert header.startswith("wind_speed") and float(row.split(",")[0]) == 8.0


def test_build_fmus_then_run_a_bundled_system_by_name(installed):
    bin_dir, env, work = installed
    built = _run([str(bin_dir / "vawt"), "build-fmus"], work, env).stdout
    assert "VawtRotor" in built and str(Path(env["XDG_DATA_HOME"])) in built
    _run([str(bin_dir / "vawt"), "run", "floating_vawt", "--stop-time", "1", "--out", "res",
          "--no-progress"], work, env)
    lines = (work / "res" / "results.csv").read_text().splitlines()
    assert len(lines) == 1 + 21  # header, t = 0 .. 1 s at the system's 0.05 s step
    assert (work / "res" / "time_series.png").stat().st_size > 1000
