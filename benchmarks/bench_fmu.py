"""Cost of the FMU path: VawtRotor through fmpy, libcosim and Ecos against the in-process core.

1. The same rotor (``--turbine``, default merz2012_130m, at 20 x 36) for N steps of 0.1 s at
   8 m/s and 0.7 rad/s with a surging platform: ``vawt.rotor.step`` in this process, and
   ``VawtRotor.fmu`` through fmpy (setReal of the four inputs, doStep, getReal of the seven
   outputs per step, preallocated buffers). Prints both wall times, their ratio and the overhead
   per step (goal: the FMU path less than 10 % slower).
2. The per-step cost of the same FMU through libcosim (libcosimpy) and Ecos (ecospy), inputs set
   once, outputs read every step.
3. The interface cost alone: SoftStallGenerator (a few microseconds of physics) per
   set + doStep + get through fmpy.
4. The same two alternated step by step (one core step, one FMU set + doStep + get), each step
   timed: the 10th percentile and the median of the FMU's excess. Less disturbed by other load
   on the machine than the best-of totals of 1.
5. One fmi2SetReal of the rotor's four inputs and one fmi2GetReal of its seven outputs, each
   timed alone (behind the status shim these take its fast path and never enter Python).

Prints figures only. Run: ``python benchmarks/bench_fmu.py [--steps N] [--fmu-dir DIR]``;
without ``--fmu-dir`` the FMUs are built into a temporary folder first.
"""

from __future__ import annotations

import argparse
import ctypes
import math
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from vawt import rotor
from vawt.io.turbines import load_turbine
from vawt_cosim.fmu import raw_call

INPUTS = ("wind_speed", "rotor_speed", "surge_position", "surge_velocity")
OUTPUTS = ("thrust", "side_force", "aero_torque", "aero_power", "azimuth",
           "induced_velocity_probe", "angle_of_attack_probe")
WIND, SPEED, DT = 8.0, 0.7, 0.1
# the arguments of the raw calls (vawt_cosim.fmu.raw_call: ctypes objects, as the master passes)
N_IN, N_OUT, STEP = ctypes.c_size_t(len(INPUTS)), ctypes.c_size_t(len(OUTPUTS)), fmi2Real(DT)


def _surge(k):
    return 0.2 * math.sin(0.05 * k), 0.01 * math.cos(0.05 * k)


def bench_core(turbine, steps):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = rotor.build_rotor(load_turbine(turbine), nominal_wind_speed=WIND,
                                  nominal_rotor_speed=SPEED)
    state = rotor.initial_state(model)
    t0 = time.perf_counter()
    for k in range(steps):
        x, v = _surge(k)
        state, out = rotor.step(model, state, DT, WIND, SPEED, x, v)
    return time.perf_counter() - t0


def _instantiate(path, name="bench", **params):
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for key, value in params.items():
        if isinstance(value, str):
            fmu.setString([refs[key]], [value])
        else:
            fmu.setReal([refs[key]], [value])
    fmu.exitInitializationMode()
    return fmu, refs


def _c_calls(fmu, refs):
    """Value-reference and value buffers of the inputs and outputs, and fmi2SetReal, fmi2DoStep
    and fmi2GetReal as fmpy loaded them: called as the master calls them (cosim/fmu.py), one set
    and one get per step, without fmpy's Python wrapper."""
    vr_in = (fmi2ValueReference * 4)(*(refs[n] for n in INPUTS))
    vr_out = (fmi2ValueReference * 7)(*(refs[n] for n in OUTPUTS))
    values_in, values_out = (fmi2Real * 4)(), (fmi2Real * 7)()
    calls = (raw_call(fmu, n) for n in ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal"))
    return (vr_in, vr_out, values_in, values_out, *calls)


def bench_fmpy_rotor(path, turbine, steps):
    fmu, refs = _instantiate(path, turbine=turbine, wind_speed=WIND, rotor_speed=SPEED)
    vr_in, vr_out, values_in, values_out, set_real, do_step, get_real = _c_calls(fmu, refs)
    component = ctypes.c_void_p(fmu.component)
    t, t0 = 0.0, time.perf_counter()
    for k in range(steps):
        x, v = _surge(k)
        values_in[:] = [WIND, SPEED, x, v]
        status = set_real(component, vr_in, N_IN, values_in)
        status |= do_step(component, fmi2Real(t), STEP, 1)
        status |= get_real(component, vr_out, N_OUT, values_out)
        if status > 1:
            raise RuntimeError(f"VawtRotor.fmu: status {status} at t = {t}")
        t += DT
    elapsed = time.perf_counter() - t0
    fmu.terminate()
    fmu.freeInstance()
    return elapsed


def bench_alternated(path, turbine, steps):
    """Per-step times [s] of the core step and of the FMU's set + doStep + get, alternated."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = rotor.build_rotor(load_turbine(turbine), nominal_wind_speed=WIND,
                                  nominal_rotor_speed=SPEED)
    state = rotor.initial_state(model)
    fmu, refs = _instantiate(path, turbine=turbine, wind_speed=WIND, rotor_speed=SPEED)
    vr_in, vr_out, values_in, values_out, set_real, do_step, get_real = _c_calls(fmu, refs)
    component, clock = ctypes.c_void_p(fmu.component), time.perf_counter
    core, through_fmpy = np.empty(steps), np.empty(steps)
    t = 0.0
    for k in range(steps):
        x, v = _surge(k)
        t0 = clock()
        state, out = rotor.step(model, state, DT, WIND, SPEED, x, v)
        t1 = clock()
        values_in[:] = [WIND, SPEED, x, v]
        status = set_real(component, vr_in, N_IN, values_in)
        status |= do_step(component, fmi2Real(t), STEP, 1)
        status |= get_real(component, vr_out, N_OUT, values_out)
        t2 = clock()
        if status > 1:
            raise RuntimeError(f"VawtRotor.fmu: status {status} at t = {t}")
        core[k], through_fmpy[k] = t1 - t0, t2 - t1
        t += DT
    fmu.terminate()
    fmu.freeInstance()
    return core, through_fmpy


def bench_calls(path, turbine, calls):
    """CPU time [s] of one fmi2SetReal of the four inputs and of one fmi2GetReal of the seven
    outputs (step complete), each the best of 5 loops of ``calls`` calls."""
    fmu, refs = _instantiate(path, turbine=turbine, wind_speed=WIND, rotor_speed=SPEED)
    vr_in, vr_out, values_in, values_out, set_real, _, get_real = _c_calls(fmu, refs)
    values_in[:] = [WIND, SPEED, 0.0, 0.0]
    times = []
    component = ctypes.c_void_p(fmu.component)
    for function, vrs, n, values in ((set_real, vr_in, N_IN, values_in),
                                     (get_real, vr_out, N_OUT, values_out)):
        best = math.inf
        for _ in range(5):
            t0 = time.process_time()
            for _ in range(calls):
                function(component, vrs, n, values)
            best = min(best, time.process_time() - t0)
        times.append(best / calls)
    fmu.terminate()
    fmu.freeInstance()
    return times


def bench_libcosim(path, turbine, steps):
    try:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave
    except ImportError:
        return None
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=int(round(DT * 1e9)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name="rotor"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    execution.string_initial_value(index, refs["turbine"], turbine)
    execution.real_initial_value(index, refs["wind_speed"], WIND)
    execution.real_initial_value(index, refs["rotor_speed"], SPEED)
    out = [refs[n] for n in OUTPUTS]
    execution.step()  # initialisation happens in the first step
    t0 = time.perf_counter()
    for _ in range(steps):
        execution.step()
        observer.last_real_values(index, out)
    return time.perf_counter() - t0


def bench_ecos(path, turbine, steps):
    try:
        from ecospy import EcosSimulation, EcosSimulationStructure
    except (ImportError, OSError):  # OSError: its native library (or libtbb) cannot be loaded
        return None
    structure = EcosSimulationStructure()
    structure.add_model("rotor", str(path))
    sim = EcosSimulation(structure=structure, step_size=DT)
    sim.set_string("rotor::turbine", turbine)
    sim.set_real("rotor::wind_speed", WIND)
    sim.set_real("rotor::rotor_speed", SPEED)
    sim.init()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
        for name in OUTPUTS:
            sim.get_real(f"rotor::{name}")
    elapsed = time.perf_counter() - t0
    sim.terminate()
    sim.free()
    return elapsed


def bench_generator(path, steps):
    fmu, refs = _instantiate(path)
    vr_in = (fmi2ValueReference * 1)(refs["aero_torque"])
    vr_out = (fmi2ValueReference * 3)(*(refs[n] for n in ("rotor_speed", "generator_torque",
                                                          "electrical_power")))
    values_in, values_out = (fmi2Real * 1)(6.0e6), (fmi2Real * 3)()
    set_real, do_step, get_real = (raw_call(fmu, n) for n in
                                   ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal"))
    component, one, three = ctypes.c_void_p(fmu.component), ctypes.c_size_t(1), ctypes.c_size_t(3)
    t, t0 = 0.0, time.perf_counter()
    for _ in range(steps):
        set_real(component, vr_in, one, values_in)
        do_step(component, fmi2Real(t), STEP, 1)
        get_real(component, vr_out, three, values_out)
        t += DT
    elapsed = time.perf_counter() - t0
    fmu.terminate()
    fmu.freeInstance()
    return elapsed


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)  # 300 gave +-4 % between runs
    parser.add_argument("--turbine", default="merz2012_130m")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    parser.add_argument("--fmu-dir", help="folder with built FMUs (default: build them now)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        if args.fmu_dir:
            folder = Path(args.fmu_dir)
        else:
            from vawt_fmus.build import build

            folder = Path(tmp)
            build(folder, only=["VawtRotor", "SoftStallGenerator"])
        rotor_fmu, generator_fmu = folder / "VawtRotor.fmu", folder / "SoftStallGenerator.fmu"
        n = args.steps
        core_times, fmpy_times = [], []
        for _ in range(args.repeat):  # interleaved, so that a busy machine hurts both alike
            core_times.append(bench_core(args.turbine, n))
            fmpy_times.append(bench_fmpy_rotor(rotor_fmu, args.turbine, n))
        core, through_fmpy = min(core_times), min(fmpy_times)
        lib = bench_libcosim(rotor_fmu, args.turbine, n)
        ecos = bench_ecos(rotor_fmu, args.turbine, n)
        gen = min(bench_generator(generator_fmu, 10 * n) for _ in range(args.repeat))
        alternated = bench_alternated(rotor_fmu, args.turbine, 2 * n)
        set_call, get_call = bench_calls(rotor_fmu, args.turbine, 10 * n)
    us = 1e6
    print(f"rotor {args.turbine} (20 x 36), {n} steps of {DT} s, best of {args.repeat} "
          "interleaved runs")
    print(f"  core rotor.step in process : {core:8.3f} s  ({core / n * us:8.1f} us/step)")
    print(f"  VawtRotor.fmu through fmpy : {through_fmpy:8.3f} s  "
          f"({through_fmpy / n * us:8.1f} us/step)")
    print(f"  ratio fmpy / core          : {through_fmpy / core:8.3f}  "
          f"(overhead {(through_fmpy - core) / n * us:+.1f} us/step, "
          f"{100 * (through_fmpy / core - 1):+.1f} %)")
    for label, value in (("libcosim", lib), ("Ecos", ecos)):
        if value is None:
            print(f"  VawtRotor.fmu through {label:<8}: not installed")
        else:
            print(f"  VawtRotor.fmu through {label:<8}: {value:6.3f} s  ({value / n * us:8.1f} "
                  f"us/step, ratio to core {value / core:.3f})")
    (c10, c50), (f10, f50) = (np.percentile(a, (10, 50)) * us for a in alternated)
    print(f"  alternated step by step ({2 * n} steps), 10th percentile / median: core "
          f"{c10:.1f} / {c50:.1f} us, fmpy {f10:.1f} / {f50:.1f} us, excess {f10 - c10:+.1f} / "
          f"{f50 - c50:+.1f} us ({100 * (f10 / c10 - 1):+.1f} / {100 * (f50 / c50 - 1):+.1f} %)")
    excesses = (100 * (through_fmpy / core - 1), 100 * (f10 / c10 - 1), 100 * (f50 / c50 - 1))
    print(f"  goal of issue 10, the FMU path at most +10 % over the core step: met on "
          f"{sum(e <= 10.0 for e in excesses)} of the 3 measures above (best-of totals, "
          "alternation's 10th percentile and median)")
    print(f"  one call (CPU time, best of 5 x {10 * n}): fmi2SetReal of the 4 inputs "
          f"{set_call * us:.2f} us, fmi2GetReal of the 7 outputs {get_call * us:.2f} us")
    print(f"SoftStallGenerator.fmu through fmpy, set + doStep + get: "
          f"{gen / (10 * n) * us:.1f} us/step ({10 * n} steps)")
    return np.array([core, through_fmpy])


if __name__ == "__main__":
    main()
