"""Cost of the co-simulation master per macro step, and of the 600 s floating-VAWT run.

1. A loop of K trivially cheap pass-through FMUs (pythonfmu, y = u), built in a temporary folder,
   run for N steps by our master (Jacobi), by a bare loop making the same FMI calls through
   fmpy with preallocated buffers (the time spent in the FMUs and fmpy's call wrappers), and by
   libcosim and Ecos.  The master's overhead per step is its time minus the bare loop's.
2. If ``fmus/build`` holds the floating-VAWT FMUs: CPU and wall time of
   ``models/systems/floating_vawt`` over 600 s at h = 0.05 s with uniform wind in a warm process
   (after one run), loading included, best of 3 (issue 10 item 6: <= 4 s warm), and the loading
   alone (a run of one step).

Prints figures only.  Run: ``python benchmarks/bench_master.py [--steps N]``.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from vawt_cosim.master import run_system

REPO = Path(__file__).resolve().parents[1]
SLAVE = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class BenchPassthrough(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 1.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.y = self.u
        return True
'''


def build_passthrough(folder: Path) -> Path:
    from pythonfmu.builder import FmuBuilder

    script = folder / "bench_passthrough.py"
    script.write_text(SLAVE)
    return Path(FmuBuilder.build_FMU(script, dest=folder))


def write_loop(folder: Path, fmu: Path, k: int, stop: float, step: float) -> Path:
    """P0.y -> P1.u -> ... -> P{k-1}.y -> P0.u in folder/SystemStructure.ssd."""
    comps = "".join(
        f'<ssd:Component name="P{i}" source="{fmu.name}"><ssd:Connectors>'
        '<ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>'
        '<ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>'
        "</ssd:Connectors></ssd:Component>" for i in range(k))
    conns = "".join(f'<ssd:Connection startElement="P{i}" startConnector="y" '
                    f'endElement="P{(i + 1) % k}" endConnector="u"/>' for i in range(k))
    path = folder / f"loop{k}" / "SystemStructure.ssd"
    path.parent.mkdir()
    shutil.copy(fmu, path.parent)
    path.write_text(
        '<?xml version="1.0"?><ssd:SystemStructureDescription '
        'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
        'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" '
        f'name="loop"><ssd:System name="loop"><ssd:Elements>{comps}</ssd:Elements>'
        f"<ssd:Connections>{conns}</ssd:Connections></ssd:System>"
        f'<ssd:DefaultExperiment startTime="0" stopTime="{stop!r}"><ssd:Annotations>'
        '<ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm>'
        f'<osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm></ssc:Annotation>'
        "</ssd:Annotations></ssd:DefaultExperiment></ssd:SystemStructureDescription>")
    return path


def bare_loop(fmu: Path, k: int, n_steps: int, step: float) -> float:
    """Seconds per step of the FMI calls alone: per FMU and step one set, one doStep, one get."""
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slaves, dirs = [], []
    for i in range(k):
        dirs.append(extract(fmu))
        s = FMU2Slave(guid=md.guid, unzipDirectory=dirs[-1], instanceName=f"B{i}",
                      modelIdentifier=md.coSimulation.modelIdentifier)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves.append(s)
    vr_u, vr_y = (fmi2ValueReference * 1)(vr["u"]), (fmi2ValueReference * 1)(vr["y"])
    values = [(fmi2Real * 1)(1.0) for _ in range(k)]
    t0 = time.perf_counter()
    for n in range(n_steps):
        for i, s in enumerate(slaves):
            s.fmi2SetReal(s.component, vr_u, 1, values[i - 1])
        for i, s in enumerate(slaves):
            s.fmi2DoStep(s.component, n * step, step, 1)
            s.fmi2GetReal(s.component, vr_y, 1, values[i])
    elapsed = time.perf_counter() - t0
    for s, d in zip(slaves, dirs, strict=True):
        s.terminate()
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
    return elapsed / n_steps


def timed(fn, *args, **kwargs) -> float:
    t0 = time.perf_counter()
    fn(*args, **kwargs)
    return time.perf_counter() - t0


def whole_run(fn, path, n_steps: int, step: float, repeats: int = 3) -> float:
    """Seconds per step of whole runs ``fn(path, stop_time=n_steps * step)``, loading and
    instantiation included; best of ``repeats``."""
    return min(timed(fn, path, stop_time=n_steps * step) for _ in range(repeats)) / n_steps


def master_loop(path, n_steps: int) -> float:
    """Seconds per step of our master's stepping loop alone (exchange, doStep, record)."""
    from vawt_cosim import master
    from vawt_cosim.checks import plan_run
    from vawt_cosim.progress import Progress
    from vawt_cosim.recorder import Recorder
    from vawt_cosim.ssp import load_system

    plan = plan_run(load_system(path), stop_time=n_steps * 0.01, step_size=0.01)
    coupling = master._Coupling(plan)
    recorder = Recorder([v.key for v in plan.signals], [v.unit for v in plan.signals],
                        [coupling.slot[v] for v in plan.signals], plan.n_steps + 1)
    instances = [master.FmuInstance(c.name, c.source, plan.model_descriptions[c.name])
                 for c in plan.system.components]
    try:
        master._initialize(plan, instances, coupling)
        t0 = time.perf_counter()
        master._advance(plan, instances, coupling, recorder,
                        Progress(n_steps, 0.0, 0.01, enabled=False))
        return (time.perf_counter() - t0) / n_steps
    finally:
        for inst in instances:
            inst.close()


def overhead(n_steps: int, step: float = 0.01) -> None:
    from vawt_cosim.thirdparty import run_ecos, run_libcosim

    with tempfile.TemporaryDirectory(prefix="bench_master_") as tmp:
        folder = Path(tmp)
        fmu = build_passthrough(folder)
        print("loop of K pass-through FMUs (pythonfmu, y = u), time per macro step [us], best "
              f"of 5 runs of {n_steps} steps:")
        print(f"{'K':>3} {'master':>9} {'bare FMI':>9} {'overhead':>9} {'per FMU':>9} "
              f"{'libcosim':>9} {'Ecos':>9}")
        for k in (1, 2, 4, 8):
            path = write_loop(folder, fmu, k, n_steps * step, step)
            ours = min(master_loop(path, n_steps) for _ in range(5))
            bare = min(bare_loop(fmu, k, n_steps, step) for _ in range(5))
            libcosim = whole_run(run_libcosim, path, 5 * n_steps, step)
            ecos = whole_run(run_ecos, path, 5 * n_steps, step)
            over = ours - bare
            print(f"{k:>3} {ours * 1e6:9.1f} {bare * 1e6:9.1f} {over * 1e6:9.1f} "
                  f"{over / k * 1e6:9.1f} {libcosim * 1e6:9.1f} {ecos * 1e6:9.1f}")
        print("master: our stepping loop (exchange, doStep, read, record every output); bare "
              "FMI: one set, one doStep, one get\nper FMU and step through fmpy and nothing "
              "else; libcosim, Ecos: whole runs of 5 N steps (loading included), best of 3")


def floating_vawt(repeats: int = 3) -> None:
    system = REPO / "models" / "systems" / "floating_vawt"
    names = ("WindSource", "VawtRotor", "SoftStallGenerator", "SurgePlatform")
    missing = [n for n in names if not (REPO / "fmus" / "build" / f"{n}.fmu").is_file()]
    if missing:
        print(f"floating_vawt: skipped, FMUs not built ({', '.join(missing)}); "
              "run `vawt build-fmus`")
        return
    # Warm: the first run in a process also imports the FMUs' vawt and loads the compiled
    # kernels (about 1 s); a run of one step (extraction, instantiation, initialisation: the
    # loading every run pays) is timed beside the whole runs.
    run_system(system, stop_time=0.05, progress=False)
    runs, loads = [], []
    for _ in range(repeats):  # the FMUs run in this process: CPU time counts them
        cpu = time.process_time()
        run_system(system, stop_time=0.05, progress=False)
        loads.append(time.process_time() - cpu)
        cpu, wall = time.process_time(), time.perf_counter()
        run_system(system, progress=False)
        runs.append((time.process_time() - cpu, time.perf_counter() - wall))
    cpu, wall = min(runs)
    load = min(loads)
    print(f"floating_vawt, 600 s at 0.05 s (12000 steps), uniform 8 m/s wind, warm, best of "
          f"{repeats}: {cpu:.2f} s CPU time, {wall:.2f} s wall time (goal <= 4 s; on a shared "
          f"machine the CPU time is the fairer figure); loading {load:.2f} s CPU, stepping "
          f"{(cpu - load) / 12000 * 1e6:.0f} us CPU per step")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2000, help="N of the overhead runs")
    parser.add_argument("--only-floating", action="store_true",
                        help="skip the pass-through loops (1.)")
    args = parser.parse_args()
    if not args.only_floating:
        overhead(args.steps)
    floating_vawt()


if __name__ == "__main__":
    main()
