"""One FMU instance driven through fmpy's low-level FMI 2.0 API, with its log and its errors.

Every FMI call that fails (fmpy raises ``FMICallException`` for ``fmi2Discard``, ``fmi2Error``,
``fmi2Fatal``) becomes a :class:`~vawt_cosim.errors.CosimError` naming the component, the simulation
time, the FMI function and the messages the FMU logged.

Logging: fmpy's native proxy, which formats the FMU's variadic log messages, forwards them all to
the Python logger registered last, so there is one module-level logger; it files each message
under the ``componentEnvironment`` pointer of the instance that logged it (each instance gets its
own number).
"""

from __future__ import annotations

import ctypes
import itertools
import math
import operator
import shutil
from collections import deque

import numpy as np
from fmpy import calloc, extract, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2True,
    fmi2ValueReference,
)
from fmpy.logging import addLoggerProxy

from vawt_cosim import pythonfmu_exit
from vawt_cosim.errors import CosimError

STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
STATUS_NAMES = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")
#: messages kept per instance (older ones are dropped)
LOG_LENGTH = 500
#: messages quoted in an error message
QUOTED_MESSAGES = 20

_LOGS: dict[int, deque] = {}
_BY_NAME: dict[bytes, int] = {}  # for FMUs that pass no componentEnvironment back
_IDS = itertools.count(1)


def _log_message(env, instance_name, status, category, message) -> None:
    box = _LOGS.get(env or _BY_NAME.get(instance_name or b"", 0))
    if box is None:
        return
    label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
    text = (message or b"").decode("utf-8", "replace")
    box.append((status, f"[{label}] {(category or b'').decode('utf-8', 'replace')}: {text}"))


# pythonfmu FMUs without our status shim corrupt the heap at exit unless their interpreter
# state is released first (cosim/pythonfmu_exit.py).
pythonfmu_exit.register()

_LOGGER = fmi2CallbackLoggerTYPE(_log_message)
#: fmi2DoStep's noSetFMUStatePriorToCurrentPoint: the master never goes back (raw_call: ctypes)
_NO_SET_STATE_PRIOR = fmi2Boolean(fmi2True)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)

# per FMI type: ctypes element type, fmpy getter and setter function names
_CTYPES = {"Real": (fmi2Real, "fmi2GetReal", "fmi2SetReal"),
           "Integer": (fmi2Integer, "fmi2GetInteger", "fmi2SetInteger"),
           "Enumeration": (fmi2Integer, "fmi2GetInteger", "fmi2SetInteger"),
           "Boolean": (fmi2Boolean, "fmi2GetBoolean", "fmi2SetBoolean")}


def raw_call(fmu: FMU2Slave, name: str):
    """The FMU's C function ``name`` without fmpy's Python wrapper and without ctypes' argument
    conversion: a function object of its own (fmpy's, ``fmu.dll.<name>``, keeps its argument
    types), returning the fmi2Status as an int, to be called with ctypes objects only (the
    component as ``c_void_p``, counts as ``c_size_t``, times as ``fmi2Real``, arrays).

    Why: fmpy's wrapper costs about 7 us per call (80 us per macro step of the floating-VAWT
    system), and ctypes' conversion of the arguments by ``argtypes`` another 0.5 us per call
    (fmi2GetReal of the rotor's seven outputs 0.85 -> 0.36 us, fmi2SetReal of its four inputs
    0.90 -> 0.36 us, measured), a tenth of the FMU path's cost over the rotor's step. The
    callers check the returned status themselves (:func:`_check`).
    """
    function = fmu.dll[name]  # indexing gives a new function object; attributes are shared
    function.argtypes = None
    function.restype = ctypes.c_int
    return function


def _check(status: int, function: str) -> None:
    """Raise fmpy's exception for a status worse than fmi2Warning, as fmpy's wrapper does."""
    if status > 1:
        raise FMICallException(function, status)


class _Group:
    """Variables of one type of one instance, exchanged with one FMI call through fixed buffers.

    With ``values`` (the master's value vector, float64) a group of Reals needs no copy where it
    can: outputs whose slots are consecutive are read by fmi2GetReal straight into ``values``
    (``view`` is then that part of it), and inputs are gathered from ``values`` into the buffer
    without NumPy (a NumPy call on a few elements costs about 1 us; per macro step of the
    floating-VAWT system the master made about 30 of them).
    """

    def __init__(self, fmu: FMU2Slave, type_name: str, vrs, slots, getter: bool,
                 values: np.ndarray | None = None) -> None:
        ctype, get_name, set_name = _CTYPES[type_name]
        self.name = get_name if getter else set_name
        self.call = raw_call(fmu, self.name)
        self.component = ctypes.c_void_p(fmu.component)
        self.n = len(vrs)
        self.count = ctypes.c_size_t(self.n)  # the n of the call (raw_call: ctypes objects)
        self.vrs = (fmi2ValueReference * self.n)(*vrs)
        self.buffer = (ctype * self.n)()
        self.view = np.ctypeslib.as_array(self.buffer)
        self.slots = np.asarray(slots, dtype=np.intp)
        self.real = type_name == "Real"
        self.boolean = type_name == "Boolean"
        self.values = None  # the value vector this group reads into or gathers from directly
        self.gather = None  # values' memoryview -> the inputs' values (a tuple, or one float)
        usable = (values is not None and self.real and self.n > 0 and values.dtype == np.float64
                  and values.ndim == 1 and values.flags.c_contiguous)
        if usable and getter and np.array_equal(self.slots, np.arange(self.slots[0],
                                                                    self.slots[0] + self.n)):
            self.values = values
            self.view = values[self.slots[0]:self.slots[0] + self.n]
            self.buffer = self.view.ctypes.data_as(ctypes.POINTER(fmi2Real))
            self.memory = memoryview(self.view)  # sum() of it costs a tenth of np.isfinite()
        elif usable and not getter:
            self.values = values
            self.memory = memoryview(values)
            self.gather = operator.itemgetter(*self.slots.tolist())


class FmuInstance:
    """An extracted, instantiated FMU for one ``ssd:Component``.

    Parameters
    ----------
    name : str
        Component (instance) name.
    fmu_path : pathlib.Path
        The ``.fmu`` file.
    model_description : fmpy.model_description.ModelDescription
    """

    def __init__(self, name: str, fmu_path, model_description) -> None:
        self.name = name
        self.md = model_description
        self.id = next(_IDS)
        _LOGS[self.id] = deque(maxlen=LOG_LENGTH)
        _BY_NAME[name.encode("utf-8")] = self.id
        self.status = "extracting"
        self.unzip_dir = None
        self.fmu = None
        self.time = None
        self.outputs: list[_Group] = []
        self.inputs: list[tuple[_Group, np.ndarray, np.ndarray]] = []
        try:
            self.unzip_dir = extract(fmu_path)
            self.fmu = FMU2Slave(guid=model_description.guid, unzipDirectory=self.unzip_dir,
                                 modelIdentifier=model_description.coSimulation.modelIdentifier,
                                 instanceName=name)
        except Exception as err:  # fmpy raises plain Exceptions (missing binary, bad zip)
            self.close()
            raise CosimError(f"component {name}: cannot load {fmu_path} ({err})",
                             component=name) from None
        self.status = "loaded"

    # -- log and errors ----------------------------------------------------------------------
    def messages(self) -> list[str]:
        """All messages this instance logged (at most :data:`LOG_LENGTH`), oldest first."""
        return [text for _, text in _LOGS.get(self.id, ())]

    def _quoted(self) -> list[str]:
        logged = list(_LOGS.get(self.id, ()))
        serious = [text for status, text in logged if status >= 1]
        return (serious or [text for _, text in logged])[-QUOTED_MESSAGES:]

    def fail(self, err: Exception, what: str) -> CosimError:
        """Return the :class:`CosimError` for ``err`` raised by FMI call ``what``."""
        if isinstance(err, FMICallException):
            status = STATUS_NAMES[err.status] if 0 <= err.status < 6 else str(err.status)
            what = f"{err.function} returned {status}"
            self.status = "fatal" if err.status == 4 else "failed"
        else:
            what = f"{what} failed ({err})"
            self.status = "failed"
        quoted = self._quoted()
        when = f"t = {self.time:.9g} s" if self.time is not None else "before the first step"
        text = f"component {self.name} failed at {when}: {what}"
        text += ("\nFMU log:\n  " + "\n  ".join(quoted)) if quoted else "\n(the FMU logged nothing)"
        return CosimError(text, component=self.name, time=self.time, messages=quoted)

    # -- life cycle --------------------------------------------------------------------------
    def instantiate(self, parameters, variables) -> None:
        """Instantiate with logging on and set the ``.ssv`` values (state *instantiated*)."""
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = _LOGGER
        callbacks.allocateMemory = _ALLOCATE
        callbacks.freeMemory = _FREE
        callbacks.componentEnvironment = ctypes.c_void_p(self.id)
        addLoggerProxy(ctypes.byref(callbacks))
        self._callbacks = callbacks  # keep alive as long as the instance
        try:
            self.fmu.instantiate(callbacks=callbacks, loggingOn=True)
            self.status = "instantiated"
            for p in parameters:
                var = variables[p.name]
                setter = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
                          "Enumeration": self.fmu.setInteger, "Boolean": self.fmu.setBoolean,
                          "String": self.fmu.setString}[var.type]
                setter([var.vr], [p.value])
        except Exception as err:
            raise self.fail(err, "fmi2Instantiate") from None

    def enter_initialization(self, start_time: float, stop_time: float) -> None:
        """``fmi2SetupExperiment`` then ``fmi2EnterInitializationMode``."""
        self.time = start_time
        try:
            self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            self.fmu.enterInitializationMode()
            self.status = "initializing"
        except Exception as err:
            raise self.fail(err, "fmi2EnterInitializationMode") from None

    def exit_initialization(self) -> None:
        """``fmi2ExitInitializationMode``."""
        try:
            self.fmu.exitInitializationMode()
            self.status = "running"
        except Exception as err:
            raise self.fail(err, "fmi2ExitInitializationMode") from None

    def close(self) -> None:
        """Terminate (unless failed), free the instance and delete the extracted files."""
        try:
            if self.fmu is None:
                pass
            elif self.fmu.component is None:
                self.fmu.freeLibrary()
            else:
                if self.status in ("initializing", "running"):
                    self.fmu.terminate()
                if self.status != "fatal":  # after fmi2Fatal no FMI call is allowed
                    self.fmu.freeInstance()
        except Exception:  # closing after a failure must not hide that failure
            pass
        finally:
            self.status = "closed"
            _LOGS.pop(self.id, None)
            if _BY_NAME.get(self.name.encode("utf-8")) == self.id:
                del _BY_NAME[self.name.encode("utf-8")]
            if self.unzip_dir is not None:
                shutil.rmtree(self.unzip_dir, ignore_errors=True)

    # -- exchange ----------------------------------------------------------------------------
    def bind(self, outputs: dict, inputs: dict, values: np.ndarray | None = None) -> None:
        """Prepare the buffers.

        Parameters
        ----------
        outputs : dict
            ``{type: (vrs, slots)}``: variables read after every step into ``values[slots]``.
        inputs : dict
            ``{type: (vrs, source slots, factors, offsets)}``: inputs set before a step to
            ``factor * values[source slot] + offset``.
        values : numpy.ndarray, optional
            The value vector that :meth:`read` and :meth:`write` will be given: Reals are then
            exchanged with it without copies where possible (:class:`_Group`).
        """
        self.outputs = [_Group(self.fmu, t, vrs, slots, True, values) for t, (vrs, slots) in
                        outputs.items()]
        names = {v.valueReference: v.name for v in self.md.modelVariables if v.type == "Real"}
        self._real_names = {id(g): [names.get(vr, str(vr)) for vr in g.vrs]
                            for g in self.outputs if g.real}
        self.inputs = []
        for t, (vrs, src, fac, off) in inputs.items():
            fac, off = np.asarray(fac, float), np.asarray(off, float)
            identity = bool(np.all(fac == 1.0) and np.all(off == 0.0))
            group = _Group(self.fmu, t, vrs, src, False, values if identity else None)
            self.inputs.append((group, None if identity else fac, None if identity else off))
        self._do_step = raw_call(self.fmu, "fmi2DoStep")
        self._component = ctypes.c_void_p(self.fmu.component)

    def read(self, values: np.ndarray, time: float) -> None:
        """Read the bound variables at ``time`` [s] into ``values``.

        Raises
        ------
        CosimError
            When an FMI call fails, or when a Real is not finite: the run stops with the FMU
            that produced the value blamed (its neighbours would otherwise fail on it later).
        """
        self.time = time
        try:
            for g in self.outputs:
                if g.values is values:  # read straight into values (_Group)
                    status = g.call(g.component, g.vrs, g.count, g.buffer)
                    if status > 1:
                        raise FMICallException(g.name, status)
                    # a sum is finite when every term is (NaN and inf propagate); a finite sum
                    # that overflows is looked at term by term
                    if not math.isfinite(sum(g.memory)) and not np.isfinite(g.view).all():
                        raise self._non_finite(g)
                    continue
                _check(g.call(g.component, g.vrs, g.count, g.buffer), g.name)
                if g.real and not np.isfinite(g.view).all():
                    raise self._non_finite(g)
                values[g.slots] = g.view
        except CosimError:
            raise
        except Exception as err:
            raise self.fail(err, "fmi2Get") from None

    def _non_finite(self, group: _Group) -> CosimError:
        names = self._real_names.get(id(group), [])
        bad = [f"{name} = {value!r}" for name, value in zip(names, group.view.tolist(),
                                                             strict=False)
               if not np.isfinite(value)]
        self.status = "failed"
        quoted = self._quoted()
        text = (f"component {self.name} produced a non-finite output at t = {self.time:.9g} s: "
                f"{', '.join(bad)} (its FMI calls returned fmi2OK); the run stops here")
        text += ("\nFMU log:\n  " + "\n  ".join(quoted)) if quoted else ""
        return CosimError(text, component=self.name, time=self.time, messages=quoted)

    def write(self, values: np.ndarray, time: float) -> None:
        """Set the bound inputs at ``time`` [s] from ``values``."""
        self.time = time
        try:
            for g, factor, offset in self.inputs:
                if g.values is values:  # gathered without NumPy (_Group)
                    if g.n == 1:
                        g.buffer[0] = g.gather(g.memory)
                    else:
                        g.buffer[:] = g.gather(g.memory)
                elif factor is None and g.real:  # identity transformation: the common case
                    g.view[:] = values[g.slots]
                else:
                    x = values[g.slots] if factor is None else values[g.slots] * factor + offset
                    g.view[:] = x if g.real else ((x != 0) if g.boolean else np.rint(x))
                _check(g.call(g.component, g.vrs, g.count, g.buffer), g.name)
        except Exception as err:
            raise self.fail(err, "fmi2Set") from None

    def step(self, time: float, step_size: float) -> None:
        """``fmi2DoStep`` from ``time`` [s] over ``step_size`` [s]."""
        self.time = time
        try:
            status = self._do_step(self._component, fmi2Real(time), fmi2Real(step_size),
                                   _NO_SET_STATE_PRIOR)
            if status > 1:
                raise FMICallException("fmi2DoStep", status)
        except Exception as err:
            raise self.fail(err, "fmi2DoStep") from None
