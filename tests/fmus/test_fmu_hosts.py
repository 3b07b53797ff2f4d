"""VawtRotor.fmu in other FMI hosts: libcosim (libcosimpy), Ecos (ecospy) and a plain C program.

Each runs the rotor at constant wind and rotor speed and must give the thrust and torque history
of fmpy. The hosts pass slightly different step sizes: libcosim counts integer nanoseconds and
passes the difference of the double times, t_(k+1) - t_k, which differs from 0.1 in the last bit
at some steps; Ecos and the C program pass the constant 0.1. An ulp of azimuth is amplified by
the rotor's column interpolation to about 1e-9 of the loads within 20 steps, so each host is
compared with fmpy given that host's own step sequence: then the histories agree bit for bit.
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmu_harness import OK, Harness

WIND, SPEED, DT, STEPS = 8.0, 0.7, 0.1, 20
DOC = Path(__file__).resolve().parents[2] / "docs" / "fmus.md"


def _fmpy_history(path, step_sizes):
    """Thrust and aero_torque after each step, through fmpy, for the given step sizes."""
    fmu = Harness(path)
    assert fmu.initialize(wind_speed=WIND, rotor_speed=SPEED) == OK
    history = []
    for dt in step_sizes:
        assert fmu.step(dt) == OK
        history.append(fmu.get("thrust", "aero_torque"))
    fmu.close()
    return np.array(history)


@pytest.fixture(scope="module")
def reference(built_fmus):
    """The fmpy history for a constant step of DT."""
    return _fmpy_history(built_fmus["VawtRotor"], [DT] * STEPS)


def test_libcosim_gives_the_fmpy_history(built_fmus):
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    nanoseconds = int(round(DT * 1e9))
    execution = CosimExecution.from_step_size(step_size=nanoseconds)
    slave = CosimLocalSlave(fmu_path=str(built_fmus["VawtRotor"]), instance_name="rotor")
    index = execution.add_local_slave(slave)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    execution.real_initial_value(index, refs["wind_speed"], WIND)
    execution.real_initial_value(index, refs["rotor_speed"], SPEED)
    history = []
    for _ in range(STEPS):
        assert execution.step()
        history.append(observer.last_real_values(index, [refs["thrust"], refs["aero_torque"]]))
    times = [k * nanoseconds / 1e9 for k in range(STEPS + 1)]  # libcosim's double times
    steps = [b - a for a, b in zip(times[:-1], times[1:], strict=True)]
    assert len(set(steps)) > 1  # not all 0.1: the comparison below would not need this
    np.testing.assert_array_equal(history, _fmpy_history(built_fmus["VawtRotor"], steps))


def test_ecos_gives_the_fmpy_history(built_fmus, reference):
    pytest.importorskip("ecospy")
    from ecospy import EcosSimulation, EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("rotor", str(built_fmus["VawtRotor"]))
    sim = EcosSimulation(structure=structure, step_size=DT)
    sim.set_real("rotor::wind_speed", WIND)
    sim.set_real("rotor::rotor_speed", SPEED)
    sim.init()
    history = []
    for _ in range(STEPS):
        sim.step()
        history.append((sim.get_real("rotor::thrust"), sim.get_real("rotor::aero_torque")))
    sim.terminate()
    sim.free()
    np.testing.assert_array_equal(history, reference)


def _doc_block(language, marker):
    """The fenced code block of docs/fmus.md that follows the line holding ``marker``."""
    text = DOC.read_text(encoding="utf-8")
    pattern = re.escape(marker) + r".*?```" + language + r"\n(.*?)```"
    match = re.search(pattern, text, flags=re.DOTALL)
    assert match, f"no {language} block after {marker!r} in {DOC}"
    return match.group(1)


@pytest.mark.parametrize("provide", ["LD_PRELOAD", "VAWT_LIBPYTHON"])
def test_c_host_from_the_documentation_runs_the_fmu(built_fmus, reference, tmp_path, provide):
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler")
    source = tmp_path / "vawt_rotor_host.c"
    source.write_text(_doc_block("c", "<!-- c-host -->"), encoding="utf-8")
    include = Path(fmpy.__file__).resolve().parent / "c-code"
    host = tmp_path / "vawt_rotor_host"
    subprocess.run([compiler, "-O2", "-Wall", "-I", str(include), "-o", str(host), str(source),
                    "-ldl"], check=True, capture_output=True, text=True)
    unzipped = fmpy.extract(built_fmus["VawtRotor"], tmp_path / "VawtRotor")
    libpython = Path(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME"))
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("PYTHON") and k not in ("LD_PRELOAD", "VAWT_LIBPYTHON")}
    # libpython preloaded, or loaded by the FMU's shim from VAWT_LIBPYTHON (docs/fmus.md).
    env.update({provide: str(libpython), "PYTHONHOME": sys.base_prefix,
                "PYTHONPATH": os.pathsep.join(p for p in sys.path if p.endswith("site-packages"))})
    run = subprocess.run([str(host), str(unzipped), "10"], env=env, capture_output=True,
                         text=True, timeout=120, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    thrust = [float(line.split()[2]) for line in run.stdout.splitlines()
              if line.startswith("step")]
    # The C host steps with the same double 0.1: the same history.
    np.testing.assert_array_equal(thrust, reference[:10, 0])
