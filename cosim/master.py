"""The master algorithm: fixed communication step, Jacobi or Gauss-Seidel coupling.

Sequence (FMI 2.0 co-simulation):

1. every component: extract, ``fmi2Instantiate`` (logging on), set the ``.ssv`` values;
2. every component: ``fmi2SetupExperiment``, ``fmi2EnterInitializationMode``;
3. one exchange in initialization mode: read every connected output, then set every input, so
   that what the FMUs compute on leaving initialization sees the connected values;
4. every component: ``fmi2ExitInitializationMode``; read the outputs; record ``t0``;
5. for ``n = 0 .. N-1`` with ``t_n = t0 + n h`` (time counted in integer steps, no drift):

   * Jacobi: set every component's inputs from the outputs at ``t_n``, then step every component
     from ``t_n`` to ``t_n + h`` and read its outputs;
   * Gauss-Seidel: for each component in turn (``.ssd`` order or a given order) set its inputs
     from the latest outputs (already at ``t_{n+1}`` for the components stepped before it in this
     step), step it and read its outputs;

   then record the row at ``t_{n+1}``;
6. ``fmi2Terminate`` and ``fmi2FreeInstance`` every component.

The master knows FMUs only; it never imports the ``vawt`` package.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from vawt_cosim import interrupt
from vawt_cosim.checks import Plan, plan_run
from vawt_cosim.errors import CosimError, Interrupted
from vawt_cosim.fmu import FmuInstance
from vawt_cosim.progress import Progress
from vawt_cosim.recorder import Recorder, Results
from vawt_cosim.ssp import SystemDescription, load_system

__all__ = ["run_system", "run_plan", "Results", "CosimError"]


class _Coupling:
    """Slots of the value vector: every variable read after a step has one."""

    def __init__(self, plan: Plan) -> None:
        read = list(dict.fromkeys([link.start for link in plan.links] + list(plan.signals)))
        # the variables of one component and type take consecutive slots, so that the FMU
        # reads them straight into the value vector (FmuInstance.bind)
        order = {comp.name: i for i, comp in enumerate(plan.system.components)}
        read.sort(key=lambda var: (order.get(var.component, len(order)), var.type))
        self.slot: dict = {var: i for i, var in enumerate(read)}
        self.values = np.zeros(len(self.slot))

    def bind(self, plan: Plan, instance: FmuInstance) -> None:
        """Give ``instance`` its output and input groups."""
        outputs = defaultdict(lambda: ([], []))
        for var, slot in self.slot.items():
            if var.component == instance.name:
                outputs[var.type][0].append(var.vr)
                outputs[var.type][1].append(slot)
        inputs = defaultdict(lambda: ([], [], [], []))
        for link in plan.links:
            if link.end.component == instance.name:
                group = inputs[link.end.type]
                for column, value in zip(group, (link.end.vr, self.slot[link.start],
                                                 link.factor, link.offset), strict=True):
                    column.append(value)
        instance.bind(dict(outputs), dict(inputs), self.values)


def _initialize(plan: Plan, instances: list[FmuInstance], coupling: _Coupling) -> None:
    values, t0 = coupling.values, plan.start_time
    for inst in instances:
        comp = plan.system.component(inst.name)
        inst.instantiate(comp.parameters, plan.variables[inst.name])
        coupling.bind(plan, inst)
    for inst in instances:
        inst.enter_initialization(t0, plan.stop_time)
    for inst in instances:
        inst.read(values, t0)
    for inst in instances:
        inst.write(values, t0)
    for inst in instances:
        inst.exit_initialization()
    for inst in instances:
        inst.read(values, t0)


def _advance(plan: Plan, ordered: list[FmuInstance], coupling: _Coupling, recorder: Recorder,
             progress: Progress, stop=None) -> None:
    values, t0, h = coupling.values, plan.start_time, plan.step_size
    jacobi = plan.method == "jacobi"
    for n in range(plan.n_steps):
        t, t_next = t0 + n * h, t0 + (n + 1) * h
        if jacobi:
            for inst in ordered:
                inst.write(values, t)
            for inst in ordered:
                inst.step(t, h)
                inst.read(values, t_next)
        else:
            for inst in ordered:
                inst.write(values, t)
                inst.step(t, h)
                inst.read(values, t_next)
        recorder.record(t_next, values)
        progress.update(n + 1)
        if stop:  # Ctrl-C (cosim.interrupt.deferred): stop at this communication point
            raise Interrupted(f"interrupted at t = {t_next:.9g} s", time=t_next)


def run_plan(plan: Plan, progress: bool = True, csv_path=None, stop=None) -> Results:
    """Run a checked system (see :func:`vawt_cosim.checks.plan_run`).

    Parameters
    ----------
    plan : Plan
    progress : bool
        Report progress on standard error.
    csv_path : str or os.PathLike, optional
        Write the results there, also (the rows so far) when the run fails.
    stop : object, optional
        Read after each communication step; when true the run stops there with
        :class:`~cosim.errors.Interrupted` (e.g. :func:`cosim.interrupt.deferred`'s flag).

    Returns
    -------
    Results

    Raises
    ------
    CosimError
        When an FMU fails (or produces a non-finite value); names the component, the time [s]
        and the FMU's messages, and carries the results recorded so far in ``results``.
        :class:`~cosim.errors.Interrupted` when ``stop`` became true.
    """
    coupling = _Coupling(plan)
    names = [v.key for v in plan.signals]
    recorder = Recorder(names, [v.unit for v in plan.signals],
                        [coupling.slot[v] for v in plan.signals], plan.n_steps + 1)
    instances: list[FmuInstance] = []
    bar = Progress(plan.n_steps, plan.start_time, plan.step_size, enabled=progress)
    failure = None
    try:
        for comp in plan.system.components:
            md = plan.model_descriptions[comp.name]
            instances.append(FmuInstance(comp.name, comp.source, md))
        _initialize(plan, instances, coupling)
        recorder.record(plan.start_time, coupling.values)
        by_name = {inst.name: inst for inst in instances}
        _advance(plan, [by_name[name] for name in plan.order], coupling, recorder, bar, stop)
    except BaseException as err:  # a failure, stopped, or a fault of this program: keep the
        failure = err  # rows so far, and free the FMUs in every case (below)
    # The results are written before the FMUs are terminated (should one of them hang or
    # crash), and a Ctrl-C cuts short neither (interrupt.shielded).
    with interrupt.shielded() as pressed:
        bar.close()
        messages = {inst.name: inst.messages() for inst in instances}
        if isinstance(failure, KeyboardInterrupt):
            results = recorder.results(False)
        else:
            results = recorder.results(failure is None, messages)
        if isinstance(failure, CosimError):
            failure.results = results
        if csv_path is not None:
            results.to_csv(csv_path)
        for inst in instances:
            inst.close()
    if failure is not None:
        raise failure
    if pressed:  # Ctrl-C while the finished run was saved: it is saved, now stop
        raise KeyboardInterrupt
    return results


def run_system(ssd_path, stop_time=None, step_size=None, method="jacobi", signals=None,
               progress=True, *, order=None, start_time=None, csv_path=None,
               fmu_path=(), stop=None) -> Results:
    """Load, check and run a system description.

    Parameters
    ----------
    ssd_path : str or os.PathLike or SystemDescription
        A ``.ssd`` file, a folder holding ``SystemStructure.ssd``, or a ``.ssp`` archive; or a
        system already loaded (:func:`vawt_cosim.ssp.load_system`, then perhaps
        :func:`vawt_cosim.overrides.apply_parameters`).
    stop_time : float, optional
        [s]; default the ``.ssd``'s ``ssd:DefaultExperiment/@stopTime``.
    step_size : float, optional
        Communication step [s]; default the ``.ssd``'s ``osp:FixedStepAlgorithm/@baseStepSize``.
        Must divide ``stop_time - start_time`` (relative tolerance 1e-9).
    method : {"jacobi", "gauss-seidel"}
    signals : sequence of str, optional
        ``Component.variable`` names to record; default every numeric output.
    progress : bool
        Report progress on standard error.
    order : sequence of str, optional
        Gauss-Seidel stepping order of the components; default the ``.ssd`` order.
    start_time : float, optional
        [s]; default the ``.ssd``'s ``startTime`` (0).
    csv_path : str or os.PathLike, optional
        Also write the results there (the rows so far if the run fails).
    stop : object, optional
        See :func:`run_plan`.
    fmu_path : sequence of str or os.PathLike, optional
        Folders searched for an FMU whose ``source`` does not exist beside the ``.ssd``
        (:func:`vawt_cosim.ssp.load_system`).

    Returns
    -------
    Results

    Raises
    ------
    SystemDescriptionError
        Before anything runs, for invalid input (naming the file and the element).
    CosimError
        When an FMU fails during the run.
    """
    system = (ssd_path if isinstance(ssd_path, SystemDescription)
              else load_system(ssd_path, fmu_path))
    plan = plan_run(system, stop_time, step_size, method, order, signals,
                    start_time)
    return run_plan(plan, progress=progress, csv_path=csv_path, stop=stop)
