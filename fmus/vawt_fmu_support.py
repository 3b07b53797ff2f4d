"""Common machinery of the vawt FMU slaves (pythonfmu 0.7.0): variables, errors, state, imports.

Every slave of ``fmus/`` derives from :class:`VawtSlave` and declares its variables as a tuple
of :class:`Variable` (name, causality, unit, description, start, range, and for outputs what
their value after initialisation depends on). From that one table the slave registers its
pythonfmu variables and the build writes units, descriptions, ranges and the model structure
into modelDescription.xml (:mod:`vawt_fmus.model_description`).

What pythonfmu 0.7.0 does, and what this class does about it
------------------------------------------------------------
* ``do_step`` returning False becomes fmi2Discard; any exception escaping a slave method becomes
  fmi2Fatal and pythonfmu drops its reference to the slave object. So every entry point here
  catches everything, logs it (with the traceback for unexpected exceptions) through
  ``self.log(..., Fmi2Status.error)``, and records the status the host should see in
  ``self._status``. The FMU's binary, a small shim in front of pythonfmu's library
  (fmus/shim/fmi2_status_shim.c), reads that status through the hidden Integer value reference
  :data:`STATUS_VALUE_REFERENCE` after the calls that can fail and returns fmi2Error when asked.
  Without the shim (an FMU built with ``--no-shim``, or the win64 binary), errors at
  initialisation surface at the first fmi2DoStep, as fmi2Discard.
* fmi2Error is sticky, as FMI 2.0 prescribes: after it, do_step refuses until the FMU is reset or
  a state saved before the error is restored with fmi2SetFMUstate. fmi2Discard (an exception in
  the physics of one step) leaves the state as it was before the step, so a retry with a smaller
  step is possible.
* pythonfmu's get/set FMU state saves only registered variables; :meth:`VawtSlave._get_fmu_state`
  also saves the internal state (the attributes named by :attr:`VawtSlave.STATE_ATTRIBUTES`,
  deep-copied, and the model objects of :attr:`VawtSlave.MODEL_ATTRIBUTES`, shared) in a
  :class:`SavedState`, so that step, save, step, restore, step repeats itself exactly.
* Serialisation. pythonfmu 0.7.0 (src/pythonfmu/PySlaveInstance.cpp) serialises a state by
  calling the slave *class*'s ``_fmu_state_to_bytes(state)`` (by default ``json.dumps`` of the
  state dict, which can hold neither arrays nor records) and deserialises with the class's
  ``_fmu_state_from_bytes(bytes)``; it adds no version, no checksum and no check of which FMU the
  bytes come from, and an exception in either destroys the slave object (fmi2Fatal). So both
  are overridden here and never raise: the payload is :mod:`vawt_fmu_state`'s (the dynamic state
  and the variables; the model objects are rebuilt from the saved parameters when a
  deserialised state is set, :meth:`VawtSlave.build_models`), and the status shim wraps it in
  an envelope with a format version, the FMU's GUID and model name, the size and an FNV-1a
  checksum, which it checks before the bytes reach Python. A state that cannot be restored is
  refused by fmi2SetFMUstate with fmi2Error and a message (:data:`REFUSED`), and the instance
  is left as it was.
* The fast path (item 8 of the shim's header). Each call through pythonfmu enters Python (the
  GIL, argument lists, a method call). So the values of the Real inputs and outputs live in two
  ``array.array`` buffers (:class:`Buffered` attributes; :meth:`VawtSlave._make_buffers`) whose
  addresses, with those of their value references and of the inputs' limits, the slave hands
  the shim with the status word; once initialised (:meth:`VawtSlave._arm`) the shim sets
  inputs that pass the checks of :meth:`VawtSlave.set_real`'s fast path and gets these
  variables without calling into Python, and everything else takes the checked path here.
  The slave also hands over its log queue and its prepared step (:meth:`VawtSlave._prepare_step`,
  built for the installed models), which the shim calls itself in fmi2DoStep instead of
  pythonfmu's dispatch of do_step (item 9); do_step runs the same prepared step.
* All pythonfmu FMUs in a process share one interpreter. The ``vawt`` package each FMU carries
  in ``resources/vawt`` is imported with :func:`bundled`: as the process's ``vawt`` when no other
  is loaded, else as a private copy (the ``vawt`` entries of ``sys.modules`` are swapped for the
  import), so an FMU always runs its own sources and reads its own ``resources/models``.
"""

import array
import copy
import ctypes
import hashlib
import importlib
import math
import operator
import os
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import vawt_fmu_state
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

#: Hidden Integer value reference through which the status shim reads the status a slave asks
#: for (fmi2OK = 0, fmi2Discard = 2, fmi2Error = 3). Must equal SHIM_STATUS_VR of the shim.
STATUS_VALUE_REFERENCE = 2147483000
#: Hidden String value reference through which the shim hands the slave the address of the
#: status word it reads instead (:class:`_StatusWord`). Must equal SHIM_WORD_VR of the shim.
STATUS_WORD_VALUE_REFERENCE = 2147483001
#: Written into the word's ``magic`` once the slave keeps ``status`` up to date. Must equal
#: SHIM_WORD_MAGIC of the shim.
STATUS_WORD_MAGIC = 0x56415754
#: Written into the fast path's ``armed`` while the shim may use the buffers (the slave is
#: initialised and the inputs' limits are those of the installed models). Must equal
#: SHIM_FAST_MAGIC of the shim.
FAST_PATH_MAGIC = 0x46415354

OK, DISCARD, ERROR = int(Fmi2Status.ok), int(Fmi2Status.discard), int(Fmi2Status.error)
#: Status read by the shim after fmi2SetFMUstate when the slave refused the state: the shim
#: returns fmi2Error but leaves the instance in its state (usable), as for fmi2SetFMUstate(NULL).
#: Must equal SHIM_REFUSED of the shim.
REFUSED = 100
#: Relative tolerance on currentCommunicationPoint: a step must start where the last one ended,
#: within this fraction of (1 + |t|) (round-off of t0 + n h against a running sum).
COMMUNICATION_TOLERANCE = 1e-9

_CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
              "output": Fmi2Causality.output}
_KINDS = {"Real": Real, "Integer": Integer, "String": String}
#: The Python (and NumPy) types a variable's value may have in a deserialised state.
_PYTHON_KINDS = {"Real": (float, int, np.floating, np.integer), "Integer": (int, np.integer),
                 "String": (str,)}


@dataclass(frozen=True)
class Variable:
    """One FMU variable, described once for registration, modelDescription.xml and the docs.

    Parameters
    ----------
    name : str
        Variable name (also the slave attribute holding the value).
    causality : str
        ``parameter``, ``input`` or ``output``.
    description : str
        One line, for modelDescription.xml and documentation/index.html.
    unit : str
        Unit of a Real (``"1"`` for dimensionless); empty for Integer and String.
    start : float, int or str, optional
        Start value of parameters and inputs (outputs are calculated).
    kind : str
        ``Real``, ``Integer`` or ``String``.
    minimum, maximum : float, optional
        Range written as min/max (inclusive) for parameters and inputs.
    initial_dependencies : tuple of str, optional
        For outputs: the parameters and inputs the value after initialisation depends on
        (ModelStructure/InitialUnknowns). After a step, outputs depend on inputs only through the
        state (no direct feedthrough): ModelStructure/Outputs declares dependencies="".
    """

    name: str
    causality: str
    description: str
    unit: str = ""
    start: object = None
    kind: str = "Real"
    minimum: float | None = None
    maximum: float | None = None
    initial_dependencies: tuple | None = None


class VariableError(ValueError):
    """A parameter or input outside what the model allows; names the variable, value and range.

    Parameters
    ----------
    name : str
        The variable.
    value : object
        The offending value.
    allowed : str
        What is allowed (a range with units, or the valid choices).
    """

    def __init__(self, name, value, allowed):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name} = {shown(value)} is not allowed; allowed: {allowed}")


#: Longest text of a value quoted in a message [characters].
SHOWN_LENGTH = 120


def shown(value):
    """A value as quoted in a message: strings in quotes and cut to :data:`SHOWN_LENGTH`."""
    if isinstance(value, str):
        if len(value) > SHOWN_LENGTH:
            return repr(value[:SHOWN_LENGTH]) + f"... ({len(value)} characters)"
        return repr(value)
    return f"{value}"


def brief(text, length=4 * SHOWN_LENGTH):
    """``text`` (e.g. an exception's message quoting a value) cut to ``length`` characters."""
    text = str(text)
    return text if len(text) <= length else text[:length] + f"... ({len(text)} characters)"


def span(limit):
    """``minimum``/``maximum`` keywords of :class:`Variable` from a :class:`vawt.limits.Limit`."""
    return {"minimum": limit.lower, "maximum": limit.upper}


def check_finite(name, value, unit=""):
    """Raise :class:`VariableError` unless ``value`` is a finite number."""
    if not math.isfinite(value):
        raise VariableError(name, value, f"a finite number{' [' + unit + ']' if unit else ''}")
    return value


def check_range(name, value, lower, upper, unit="", note=""):
    """Raise :class:`VariableError` unless lower <= value <= upper (and finite)."""
    if not (math.isfinite(value) and lower <= value <= upper):
        extra = f" ({note})" if note else ""
        raise VariableError(name, value, f"[{lower:.6g}, {upper:.6g}] {unit}".rstrip() + extra)
    return value


def check_positive(name, value, unit=""):
    """Raise :class:`VariableError` unless ``value`` is finite and > 0."""
    if not (math.isfinite(value) and value > 0):
        raise VariableError(name, value, f"a finite number > 0{' ' + unit if unit else ''}")
    return value


def check_choice(name, value, choices):
    """Raise :class:`VariableError` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise VariableError(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


# ---------------------------------------------------------------------------------------------
# Importing the bundled vawt package
# ---------------------------------------------------------------------------------------------

_IMPORT_LOCK = threading.RLock()
#: resources folder (real path) -> {module name: module} of its private vawt copy
_BUNDLES: dict = {}
#: Modification time [s since 1970] the build gives the bundled vawt sources. numba keys its
#: cache of compiled kernels (shipped in resources/vawt/__pycache__) on the source's
#: (mtime, size); unpacking an FMU sets new mtimes, so they are put back before the import and
#: the shipped kernels load instead of being compiled again (several seconds).
SOURCE_MTIME = 946684800  # 2000-01-01 00:00:00 UTC


def stamp_sources(folder):
    """Give every ``*.py`` under ``folder`` the mtime :data:`SOURCE_MTIME` (where allowed).

    A read-only folder is left as it is; numba then compiles the kernels once and caches them
    in its user-wide cache directory instead.
    """
    for top, _, names in os.walk(folder):
        for name in names:
            if name.endswith(".py"):
                path = os.path.join(top, name)
                try:
                    if os.stat(path).st_mtime != SOURCE_MTIME:
                        os.utime(path, (SOURCE_MTIME, SOURCE_MTIME))
                except OSError:
                    return


def _is_vawt(name):
    return name == "vawt" or name.startswith("vawt.")


#: Modules of plain record classes that a private copy shares with the process's ``vawt`` when
#: their sources are identical: numba keys compiled kernels on the record classes, so a private
#: copy with classes of its own would miss the kernels its FMU ships and compile them again.
SHARED_MODULES = ("vawt.rotor_records",)


#: source file -> sha256 of its bytes, taken while the file exists (an FMU's temporary folder is
#: deleted when its instance is freed, but its modules stay in the process)
_DIGESTS = {}


def _digest(path):
    path = os.path.realpath(path)
    if path not in _DIGESTS:
        with open(path, "rb") as fh:
            _DIGESTS[path] = hashlib.sha256(fh.read()).hexdigest()
    return _DIGESTS[path]


def _remember_shared(root):
    """Digest the copy's shared modules now, while its folder exists (see :func:`_shared`)."""
    for name in SHARED_MODULES:
        try:
            _digest(os.path.join(root, *name.split(".")) + ".py")
        except OSError:
            continue


def _shared(root):
    """The process's modules of :data:`SHARED_MODULES` whose source equals the copy's in root."""
    shared = {}
    for name in SHARED_MODULES:
        ours = os.path.join(root, *name.split(".")) + ".py"
        try:
            module = importlib.import_module(name)  # the process's vawt (not yet swapped)
            if _digest(module.__file__) == _digest(ours):
                shared[name] = module
        except (ImportError, OSError, AttributeError, TypeError):
            continue
    return shared


def _inside(path, folder):
    try:
        return os.path.commonpath([os.path.realpath(path), folder]) == folder
    except ValueError:
        return False


#: The copies stamped in this process: {folder: (device, inode, mtime) of the folder}.
_STAMPED: dict = {}


def _stamp_once(folder):
    """:func:`stamp_sources` of ``folder`` once per process and extraction: the copy that is the
    process's ``vawt`` is looked up on every :func:`bundled` call (several per restore of a
    state), and walking its sources each time (0.26 ms) took a fifth of a rotor state's restore
    (measured). A folder extracted anew at the same path (another device, inode or mtime) is
    stamped again."""
    st = os.stat(folder)
    key = (st.st_dev, st.st_ino, st.st_mtime_ns)
    if _STAMPED.get(folder) != key:
        stamp_sources(folder)
        _STAMPED[folder] = key


def bundled(resources, name):
    """Import the module ``name`` (``vawt`` or ``vawt.*``) from ``resources/vawt``.

    Parameters
    ----------
    resources : str or None
        The FMU's resources folder. Without a ``vawt`` folder in it (a slave used outside an
        FMU), the normal import is used.
    name : str
        Module name, e.g. ``"vawt.rotor"``.

    Returns
    -------
    module
        The module from the resources copy: the process's ``vawt`` if none or this very copy
        was loaded before, else a private copy imported with ``sys.modules`` swapped.

    Notes
    -----
    A private copy's functions that import inside their body (``from vawt.x import y`` at call
    time) get the process's ``vawt.x``.
    """
    if not resources or not os.path.isdir(os.path.join(resources, "vawt")):
        return importlib.import_module(name)
    root = os.path.realpath(resources)
    with _IMPORT_LOCK:
        bundle = _BUNDLES.get(root)
        if bundle is not None and name in bundle:
            return bundle[name]
        if bundle is None:
            _stamp_once(os.path.join(root, "vawt"))
        current = sys.modules.get("vawt")
        if bundle is None and (current is None or _inside(current.__file__, root)):
            # No other vawt in the process (or this very copy): import it as the vawt.
            sys.path.insert(0, root)
            try:
                return importlib.import_module(name)
            finally:
                sys.path.remove(root)
                _remember_shared(root)
        if bundle is None:
            bundle = _BUNDLES.setdefault(root, _shared(root))
        saved = {k: sys.modules.pop(k) for k in [k for k in sys.modules if _is_vawt(k)]}
        sys.modules.update(bundle)
        sys.path.insert(0, root)
        try:
            importlib.invalidate_caches()
            return importlib.import_module(name)
        finally:
            sys.path.remove(root)
            for key in [k for k in sys.modules if _is_vawt(k)]:
                bundle[key] = sys.modules.pop(key)
            sys.modules.update(saved)


# ---------------------------------------------------------------------------------------------
# The slave base class
# ---------------------------------------------------------------------------------------------


class Buffered:
    """A Real variable whose value lives in one of the slave's fast-path buffers.

    The buffers (``array.array`` of doubles, one for the inputs and one for the outputs, see
    :meth:`VawtSlave._make_buffers`) are shared with the status shim, which writes inputs into
    them in fmi2SetReal and copies values out of them in fmi2GetReal without calling into
    Python. Every Python read and write of the attribute goes to the buffer too, so that the
    variable has one value whichever path reads it (get_real, the FMU state, the log).
    """

    def __init__(self):
        self.buffer, self.index = None, None  # "_fast_in" or "_fast_out", and the element

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        return obj.__dict__[self.buffer][self.index]

    def __set__(self, obj, value):
        obj.__dict__[self.buffer][self.index] = value


class InitialOutput(Buffered):
    """An output that reads as a parameter's value until the slave is initialised.

    A master exchanges values in initialization mode, before the slaves compute anything
    (ours, libcosim and Ecos do; Ecos sets the parameters only after fmi2EnterInitializationMode).
    An output that parameters alone determine (the generator's ``rotor_speed`` is its
    ``initial_rotor_speed``) then hands the neighbours their real start value, whenever the
    parameter was set: the rotor settles at the generator's initial speed, not at 0. Its own
    value lives in the outputs' buffer (:class:`Buffered`).
    """

    def __init__(self, parameter):
        super().__init__()
        self.parameter = parameter

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        if not obj.__dict__.get("_initialized", False):
            return getattr(obj, self.parameter)
        return obj.__dict__[self.buffer][self.index]


class _FastPath(ctypes.Structure):
    """The shim's FastPath (fmus/shim/fmi2_status_shim.c, item 8): the slave's buffers."""

    _fields_ = (("armed", ctypes.c_int32), ("n_inputs", ctypes.c_uint32),
                ("n_outputs", ctypes.c_uint32), ("input_vrs", ctypes.c_void_p),
                ("lower", ctypes.c_void_p), ("upper", ctypes.c_void_p),
                ("inputs", ctypes.c_void_p), ("output_vrs", ctypes.c_void_p),
                ("outputs", ctypes.c_void_p), ("step", ctypes.c_void_p),
                ("log_queue", ctypes.c_void_p))


class _StatusWord(ctypes.Structure):
    """The shim's Shared record (fmus/shim/fmi2_status_shim.c): the status the slave asks for
    (item 1) and the fast path's buffers (item 8)."""

    _fields_ = (("status", ctypes.c_int32), ("magic", ctypes.c_int32), ("fast", _FastPath))


def _address(buffer):
    """The address of an ``array.array``'s first element (0 when it is empty)."""
    return buffer.buffer_info()[0] if len(buffer) else 0


#: Largest finite double: the bound that stands for an open end of a range in the fast input
#: check (a comparison with it is False for +-inf and NaN, as math.isfinite would say).
_HUGE = sys.float_info.max
#: Most distinct value-reference lists whose getters get_real keeps.
_GETTERS = 64


def _getter(names):
    """A function of an object giving the tuple of its attributes ``names`` (attrgetter gives
    a bare value for one name)."""
    if len(names) == 1:
        one = operator.attrgetter(names[0])
        return lambda obj: (one(obj),)
    return operator.attrgetter(*names) if names else lambda obj: ()


def _pythonfmu_variable(v: Variable):
    variability = Fmi2Variability.fixed if v.causality == "parameter" else (
        Fmi2Variability.continuous if v.kind == "Real" else Fmi2Variability.discrete
    )
    return _KINDS[v.kind](v.name, causality=_CAUSALITY[v.causality], description=v.description,
                          variability=variability)


class VawtSlave(Fmi2Slave):
    """Base of the vawt slaves: variable table, error handling, FMU state (see module docs).

    Subclasses set :attr:`VARIABLES` (or override :meth:`variables`) and implement
    :meth:`initialize` and :meth:`advance`; they may extend :meth:`check_inputs`,
    :meth:`internal_state`, :meth:`restore_internal` and :meth:`shared_objects`.
    """

    #: The FMU's variables, in modelDescription order.
    VARIABLES: tuple = ()
    #: The shim's status word (:class:`_StatusWord`) once the shim handed over its address.
    _word = None
    #: DefaultExperiment (start, stop, step) [s].
    DEFAULT_EXPERIMENT = (0.0, 60.0, 0.1)
    author = "vawt-cosim contributors"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._status = OK
        self._refused = False  # a state refused by the last fmi2SetFMUstate (REFUSED)
        self._model_key = None  # model_key() of the installed models
        self._error = ""
        self._start_time = 0.0
        self._stop_time = None  # fmi2SetupExperiment's stopTime, if the host defines one
        self._time = 0.0
        self._initialized = False
        self._spec = tuple(self.variables())
        self._make_buffers()
        defaults = {"Real": 0.0, "Integer": 0, "String": ""}
        for v in self._spec:
            setattr(self, v.name, defaults[v.kind] if v.start is None else v.start)
            self.register_variable(_pythonfmu_variable(v))
        by_vr = {var.value_reference: var.name for var in self.vars.values()}
        if any(by_vr.get(vr) != name for vrs, names in (
                (self._fast_in_vrs, self._fast_in_names),
                (self._fast_out_vrs, self._fast_out_names))
               for vr, name in zip(vrs, names, strict=True)):
            raise RuntimeError(f"{type(self).__name__}: pythonfmu numbered the variables "
                               "otherwise than _make_buffers assumed")
        kinds = {v.name: v.kind for v in self._spec}
        self._names = {k: {vr: n for vr, n in by_vr.items() if kinds[n] == k} for k in _KINDS}
        causality = {v.name: v.causality for v in self._spec}
        self._settable_init = {vr for vr, n in by_vr.items() if causality[n] != "output"}
        self._settable_run = {vr for vr, n in by_vr.items() if causality[n] == "input"}
        self._real_inputs = [(v.name, v.unit) for v in self._spec
                             if v.causality == "input" and v.kind == "Real"]
        #: name -> (minimum, maximum, unit) checked when a Real or Integer is set
        self._ranges = {v.name: (-math.inf if v.minimum is None else v.minimum,
                                 math.inf if v.maximum is None else v.maximum, v.unit)
                        for v in self._spec if v.kind in ("Real", "Integer")}
        self._output_names = [v.name for v in self._spec
                              if v.causality == "output" and v.kind == "Real"]
        # every Real output is in the outputs' buffer unless a class attribute claims the name
        self._outputs = (operator.attrgetter("_fast_out") if self._output_names ==
                         self._fast_out_names else _getter(self._output_names))
        self._getters = {}  # tuple of value references -> attrgetter (get_real)
        #: value reference -> (index, lower, upper) of the Real inputs in the inputs' buffer,
        #: for set_real after initialisation (:meth:`_input_checks`); None until built for the
        #: installed models (:meth:`_arm`).
        self._fast_inputs = None
        #: do_step for the installed models (:meth:`_prepare_step`), None until armed
        self._fast_step = None
        #: True while every input has passed check_inputs' checks (at do_step or when set)
        self._inputs_valid = False

    @property
    def _status(self):
        """The status the host should see (OK, DISCARD or ERROR), also in the shim's word."""
        return self.__dict__["_status_value"]

    @_status.setter
    def _status(self, value):
        self.__dict__["_status_value"] = value
        if self._word is not None:
            self._word.status = value

    def _share_status(self, address):
        """Write the status into the shim's word at ``address`` (a C pointer as text) from now on,
        and hand the shim the fast path's buffers.

        The shim calls this once per instance (fmi2Instantiate, fmi2Reset), through the hidden
        :data:`STATUS_WORD_VALUE_REFERENCE` that it refuses from hosts; it then reads the status
        there after each call, instead of calling get_integer(:data:`STATUS_VALUE_REFERENCE`),
        and, while ``fast.armed`` holds :data:`FAST_PATH_MAGIC` (:meth:`_arm`), sets and gets
        the Reals of the buffers itself (item 8 of the shim's header).
        """
        word = _StatusWord.from_address(int(address, 16))
        word.status = self._status
        fast = word.fast
        fast.armed = 0
        fast.n_inputs, fast.n_outputs = len(self._fast_in), len(self._fast_out)
        fast.input_vrs, fast.output_vrs = _address(self._fast_in_vrs), _address(self._fast_out_vrs)
        fast.lower, fast.upper = _address(self._fast_lower), _address(self._fast_upper)
        fast.inputs, fast.outputs = _address(self._fast_in), _address(self._fast_out)
        fast.log_queue = id(self.log_queue)  # pythonfmu's queue of messages (Fmi2Slave.log)
        fast.step = id(self._fast_step) if self._fast_step is not None else None
        word.magic = STATUS_WORD_MAGIC
        self._word = word
        if self._fast_inputs is not None:
            fast.armed = FAST_PATH_MAGIC

    def _make_buffers(self):
        """The fast path's buffers: every Real input and output of :attr:`_spec` whose name no
        class attribute claims (other than a :class:`Buffered`) gets an element of the inputs'
        or the outputs' buffer and a :class:`Buffered` attribute on the class; the buffers'
        value references, and the inputs' lower and upper limits (set by :meth:`_arm`).

        The arrays never change size (each is pinned by a memoryview, so that resizing it is an
        error), so their addresses, handed to the shim, stay valid while the slave lives.
        """
        cls = type(self)
        # register_variable's numbering (checked in __init__ once the variables are registered)
        vrs = {v.name: vr for vr, v in enumerate(self._spec)}
        names = {}
        for which, causality in (("_fast_in", "input"), ("_fast_out", "output")):
            names[which] = [v.name for v in self._spec if v.kind == "Real"
                            and v.causality == causality
                            and isinstance(getattr(cls, v.name, Buffered()), Buffered)]
            for index, name in enumerate(names[which]):
                descriptor = getattr(cls, name, None)
                if isinstance(descriptor, Buffered) and (descriptor.buffer, descriptor.index) == (
                        which, index):
                    continue
                if descriptor is None:
                    descriptor = Buffered()
                    descriptor.name = name
                elif descriptor.buffer is not None:  # a parent's, with another layout
                    descriptor = copy.copy(descriptor)
                descriptor.buffer, descriptor.index = which, index
                setattr(cls, name, descriptor)
        self._fast_in_names, self._fast_out_names = names["_fast_in"], names["_fast_out"]
        n_in, n_out = len(self._fast_in_names), len(self._fast_out_names)
        self._fast_in = array.array("d", [0.0] * n_in)
        self._fast_out = array.array("d", [0.0] * n_out)
        self._fast_lower = array.array("d", [0.0] * n_in)
        self._fast_upper = array.array("d", [0.0] * n_in)
        self._fast_in_vrs = array.array("I", [vrs[n] for n in self._fast_in_names])
        self._fast_out_vrs = array.array("I", [vrs[n] for n in self._fast_out_names])
        assert self._fast_in_vrs.itemsize == 4  # fmi2ValueReference is unsigned int
        self._fast_pins = tuple(memoryview(b) for b in (
            self._fast_in, self._fast_out, self._fast_lower, self._fast_upper,
            self._fast_in_vrs, self._fast_out_vrs))

    def _arm(self):
        """Let the fast path accept inputs (within the limits of the installed models) once
        the slave is initialised; before, or when the limits cannot be had, it stays off and
        every set and get takes the checked path."""
        fast = self._word.fast if self._word is not None else None
        if fast is not None:
            fast.armed = 0
            fast.step = None
        self._fast_inputs = self._fast_step = None
        if not self._initialized:
            return
        try:
            checks = self._input_checks()
            step = self._prepare_step()
        except Exception:  # set_real builds them (and reports the error) when needed
            return
        for index, lower, upper in checks.values():
            self._fast_lower[index], self._fast_upper[index] = lower, upper
        self._fast_inputs, self._fast_step = checks, step
        if fast is not None:
            fast.step = id(step) if step is not None else None  # kept alive by _fast_step
            fast.armed = FAST_PATH_MAGIC

    # -- to be provided by the slaves -----------------------------------------------------------

    def variables(self):
        """The variable table (default: :attr:`VARIABLES`)."""
        return self.VARIABLES

    def initialize(self, start_time):
        """Check the parameters, build the model and publish the outputs at ``start_time``."""
        raise NotImplementedError

    def advance(self, current_time, step_size):
        """Advance over one step and publish the outputs; change nothing if it raises."""
        raise NotImplementedError

    def prepared_advance(self):
        """A function (current_time, step_size) doing what :meth:`advance` does, for the
        installed models (default: :meth:`advance` itself); built again whenever they change
        (:meth:`_arm`), so it may bind them."""
        return self.advance

    def check_inputs(self):
        """Raise :class:`VariableError` for a bad input (default: every Real input finite).

        Called by do_step unless every input was set since through set_real's fast path, which
        accepts only finite values within the declared ranges and :meth:`input_limits`: an
        override must check nothing beyond these.
        """
        for name, unit in self._real_inputs:
            check_finite(name, getattr(self, name), unit)

    def input_limits(self):
        """Bounds {name: (lower, upper)} that :meth:`check_inputs` puts on Real inputs beyond
        their declared ranges, for the installed models (default: none)."""
        return {}

    def _input_checks(self):
        """Value reference -> (index in the inputs' buffer, lower, upper) of the Real inputs in
        the buffer: the declared range within :meth:`input_limits`, open ends as
        +-:data:`_HUGE` (so that +-inf and NaN fail)."""
        limits = self.input_limits()
        checks = {}
        for index, (vr, name) in enumerate(zip(self._fast_in_vrs, self._fast_in_names,
                                               strict=True)):
            lower, upper, _ = self._ranges[name]
            extra_lower, extra_upper = limits.get(name, (-math.inf, math.inf))
            lower, upper = max(lower, extra_lower, -_HUGE), min(upper, extra_upper, _HUGE)
            checks[vr] = (index, lower, upper)
        return checks

    #: Attributes holding what the parameters build (modules, frozen model records): saved by
    #: reference in a state, rebuilt by :meth:`build_models` when a deserialised state is set.
    MODEL_ATTRIBUTES: tuple = ()
    #: Attributes holding the dynamic state beyond the registered variables (records, arrays,
    #: numbers): deep-copied when saved, and serialised.
    STATE_ATTRIBUTES: tuple = ()

    def build_models(self, parameters, state):
        """The objects of :attr:`MODEL_ATTRIBUTES` built from parameter values; changes nothing.

        Parameters
        ----------
        parameters : types.SimpleNamespace
            The parameter values (by variable name).
        state : dict
            The values of :attr:`STATE_ATTRIBUTES` that the models depend on (e.g. the rotor's
            nominal speeds), as saved.

        Returns
        -------
        dict
            Attribute name -> object, for every name of :attr:`MODEL_ATTRIBUTES`.
        """
        return {}

    def model_key(self, parameters, state):
        """What the models of :meth:`build_models` depend on, comparable with ``==``."""
        return tuple(sorted(vars(parameters).items()))

    #: :func:`input_records` of the files the installed models were built from (saved with a
    #: state, checked when a deserialised one is set: :func:`check_input_files`)
    _inputs: dict = {}

    def input_files(self, parameters):
        """The files :meth:`build_models` reads for ``parameters``: a dict of what names each
        (``"parameter turbine = 'x'"``) to its path (default: none). May raise ValueError or
        OSError for a file that cannot be read."""
        return {}

    def state_types(self, models):
        """Record classes (by class name) allowed in a deserialised state."""
        return {}

    def check_restored(self, models, internal):
        """Raise :class:`vawt_fmu_state.StateError` or :class:`VariableError` if ``internal``
        (the deserialised state records) does not fit ``models``."""

    def parameters(self):
        """The current parameter values, as :meth:`build_models` takes them."""
        return SimpleNamespace(**{v.name: getattr(self, v.name) for v in self._spec
                                  if v.causality == "parameter"})

    def install_models(self, models, key):
        """Set the attributes of :attr:`MODEL_ATTRIBUTES` (from :meth:`build_models`)."""
        for name in self.MODEL_ATTRIBUTES:
            setattr(self, name, models[name])
        self._model_key = key
        self._inputs = input_records(self.input_files(self.parameters()))

    def shared_objects(self):
        """Immutable objects referenced by the internal state that are saved by reference."""
        return tuple(getattr(self, name, None) for name in self.MODEL_ATTRIBUTES
                     if getattr(self, name, None) is not None)

    # -- error handling --------------------------------------------------------------------------

    def _fail(self, status, message):
        """Record a failure (``status`` is what the host gets) and log it as an error.

        Returns False, the do_step result.
        """
        if status == ERROR:
            if self._status != ERROR:  # the first error is the cause: later refusals quote it
                self._error = message
            self._status = ERROR
        elif self._status != ERROR:
            self._status = status
        self.log(f"{type(self).__name__} '{self.instance_name}': {message}", Fmi2Status.error)
        return False

    @staticmethod
    def _explain(exc, where):
        if isinstance(exc, VariableError) or hasattr(exc, "allowed"):
            return f"{where}: {exc}"
        return f"{where}: {type(exc).__name__}: {exc}\n{traceback.format_exc()}"

    def _access_failed(self, what, vrs, fill):
        self._fail(ERROR, f"{what}{list(vrs)} failed:\n{traceback.format_exc()}")
        return [fill] * len(vrs)

    # -- FMI entry points ------------------------------------------------------------------------

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        try:
            self._start_time = float(start_time)
            self._stop_time = None if stop_time is None else float(stop_time)
        except Exception as exc:  # never let an exception reach pythonfmu (it becomes fatal)
            self._fail(ERROR, self._explain(exc, "setup_experiment"))

    def enter_initialization_mode(self):
        pass

    def exit_initialization_mode(self):
        self._inputs_valid = False
        try:
            self.initialize(self._start_time)
            self._time = self._start_time
            self._initialized = True
            self._check_outputs("exit_initialization_mode")
        except Exception as exc:
            self._fail(ERROR, self._explain(exc, "exit_initialization_mode"))
        self._arm()

    def describe_state(self):
        """The internal state quoted when an output becomes non-finite (default: none)."""
        return ""

    def _check_outputs(self, where):
        """Raise :class:`VariableError` naming the first non-finite output, the parameters and
        inputs that led there and the state (:meth:`describe_state`)."""
        # One sum first: it is finite when every output is (NaN and inf propagate); only when
        # it is not (or finite values overflow it) are the outputs looked at one by one.
        if math.isfinite(sum(self._outputs(self))):
            return
        for name in self._output_names:
            value = getattr(self, name)
            if not math.isfinite(value):
                given = ", ".join(f"{v.name} = {shown(getattr(self, v.name))}"
                                  for v in self._spec if v.causality != "output")
                state = self.describe_state()
                raise VariableError(f"output {name}", value,
                                    f"a finite number; it became {value} in {where} with "
                                    f"{given}" + (f"; state: {state}" if state else ""))

    def do_step(self, current_time, step_size):
        # The step prepared for the installed models (:meth:`_prepare_step`), which is what the
        # status shim calls itself when its fast path is armed; else the checked step.
        step = self.__dict__.get("_fast_step")
        if step is not None:
            return step(current_time, step_size)
        return self._checked_step(current_time, step_size)

    def _checked_step(self, current_time, step_size):
        """do_step with every check spelt out: the detailed tests (_check_step, _check_outputs)
        name what is wrong. The prepared step (:meth:`_prepare_step`) comes here for anything
        but the common case."""
        status = self.__dict__["_status_value"]  # (reading the property costs 0.1 us)
        if status != OK:
            if status == ERROR:
                return self._fail(ERROR, f"do_step refused after an earlier error: {self._error}")
            self._status = OK
        try:  # (the common case takes the prepared step, which tests it without raising)
            self._check_step(current_time, step_size)
        except Exception as exc:
            where = f"do_step(t={current_time}, dt={step_size})"
            return self._fail(ERROR, self._explain(exc, where))
        try:
            self.advance(current_time, step_size)
        except Exception as exc:
            return self._step_failed(exc, current_time, step_size)
        self._time = current_time + step_size
        try:
            finite = math.isfinite(sum(self._outputs(self)))
        except Exception:  # an output that is not a number (TypeError): named below
            finite = False
        if not finite:
            return self._outputs_failed(current_time, step_size)
        return True

    def _step_failed(self, exc, current_time, step_size):
        """fmi2Discard for an exception ``exc`` in :meth:`advance` (which changed nothing)."""
        return self._fail(DISCARD, self._explain(
            exc, f"do_step(t={current_time}, dt={step_size}) failed; the state is unchanged "
                 "and a retry with a smaller step may succeed"))

    def _outputs_failed(self, current_time, step_size):
        """fmi2Error naming the first output that is not finite (or not a number)."""
        try:
            self._check_outputs(f"do_step(t={current_time}, dt={step_size})")
        except Exception as exc:  # also an output that is not a number (TypeError)
            return self._fail(ERROR, self._explain(exc, f"do_step(t={current_time}, "
                                                        f"dt={step_size})"))
        return True

    def _prepare_step(self):
        """do_step for the installed models, with what does not change between steps bound.

        The common case (status fmi2OK, initialised, every input known valid, a finite step
        > 0 that continues the last one, no exception, finite outputs) is what
        :meth:`_checked_step` does with these values: the same tests, the same
        :meth:`prepared_advance` (which its :meth:`advance` runs), the same sum of the outputs;
        anything else is handed to it, or to the same handlers of failures. Built by
        :meth:`_arm`; the status shim calls it directly in fmi2DoStep while its fast path is
        armed (item 9 of its header), without pythonfmu's dispatch (2-3 us of a 70 us step).
        None when an output is not in the outputs' buffer.
        """
        if self._output_names != self._fast_out_names:
            return None
        d, outputs = self.__dict__, self._fast_out
        advance, checked = self.prepared_advance(), self._checked_step
        isfinite, tolerance = math.isfinite, COMMUNICATION_TOLERANCE

        def step(current_time, step_size):
            time = d["_time"]
            if not (d["_status_value"] == OK and d["_initialized"] and d["_inputs_valid"]
                    and 0.0 < step_size <= _HUGE
                    and abs(current_time - time) <= tolerance * (1.0 + abs(time))):
                return checked(current_time, step_size)
            try:
                advance(current_time, step_size)
            except Exception as exc:
                return self._step_failed(exc, current_time, step_size)
            d["_time"] = current_time + step_size
            if isfinite(sum(outputs)):
                return True
            return self._outputs_failed(current_time, step_size)

        return step

    def _check_step(self, current_time, step_size):
        """Raise for a step do_step must refuse; check the inputs unless they are known valid."""
        if not self._initialized:
            raise RuntimeError("do_step called before exit_initialization_mode")
        if not (step_size > 0.0 and math.isfinite(step_size)):
            raise VariableError("step_size", step_size, "a finite step > 0 s")
        if not abs(current_time - self._time) <= COMMUNICATION_TOLERANCE * (
                1.0 + abs(self._time)):
            raise VariableError(
                "currentCommunicationPoint", current_time,
                f"the end of the last step, t = {self._time!r} s (a step continues the "
                "previous one; to go back, restore a state saved with fmi2GetFMUstate)")
        if not self._inputs_valid:  # else set_real checked every input as it was set
            self.check_inputs()
            self._inputs_valid = True

    # Fast, guarded variable access (pythonfmu's versions re-check types per call and let
    # exceptions through, which would be fatal).

    def _set(self, kind, vrs, values):
        self._inputs_valid = False
        allowed = self._settable_run if self._initialized else self._settable_init
        names = self._names[kind]
        for vr, value in zip(vrs, values, strict=True):
            if vr not in allowed:
                raise VariableError(f"value reference {vr} ({names.get(vr, 'not a ' + kind)})",
                                    value, "an input" + ("" if self._initialized else
                                                         " or a parameter"))
            name = names[vr]
            bounds = self._ranges.get(name)
            if bounds is not None and not (bounds[0] <= value <= bounds[1]
                                           and math.isfinite(value)):
                lower, upper, unit = bounds
                unit = "" if unit in ("", "1") else f" {unit}"
                raise VariableError(name, value, f"a finite number in [{lower:.6g}, {upper:.6g}]"
                                    f"{unit}")
            setattr(self, name, value)

    def get_real(self, vrs):
        try:
            key = tuple(vrs)
            getter = self._getters.get(key)
            if getter is None:
                names = self._names["Real"]
                getter = _getter([names[vr] for vr in key])
                if len(self._getters) < _GETTERS:
                    self._getters[key] = getter
            # no float() of each: every Real holds a number (set_real stores floats, a restored
            # state is checked, outputs pass _check_outputs' sum at each step), which pythonfmu
            # converts with PyFloat_AsDouble; converting here cost 0.7 us of 1.7 for 7 values
            return list(getter(self))
        except Exception:
            return self._access_failed("get_real", vrs, math.nan)

    def set_real(self, vrs, values):
        # Fast path after initialisation: Real inputs whose values pass every check of
        # check_inputs (:meth:`_input_checks`), so do_step need not check them again. Anything
        # else takes the checked path below, which names what is wrong.
        # (Behind the status shim these sets reach Python only when the shim's own fast path,
        # the same checks in C, refuses them: VawtSlave._arm.)
        checks = self._fast_inputs
        if checks is None and self._initialized:
            checks = self._fast_inputs = self._input_checks()
        if checks is not None:
            buffer = self._fast_in
            try:
                for vr, value in zip(vrs, values, strict=True):
                    index, lower, upper = checks[vr]
                    if not (type(value) is float and lower <= value <= upper):
                        break
                    buffer[index] = value
                else:
                    return
            except (KeyError, TypeError, ValueError):
                pass
        try:
            self._set("Real", vrs, [float(v) for v in values])
        except VariableError as exc:
            self._fail(ERROR, f"set_real: {exc}")
        except Exception:
            self._access_failed("set_real", vrs, None)

    def get_integer(self, vrs):
        if len(vrs) == 1 and vrs[0] == STATUS_VALUE_REFERENCE:
            if self._refused:  # read once, right after fmi2SetFMUstate
                self._refused = False
                return [REFUSED]
            return [self._status]
        try:
            names = self._names["Integer"]
            return [int(getattr(self, names[vr])) for vr in vrs]
        except Exception:
            return self._access_failed("get_integer", vrs, 0)

    def set_integer(self, vrs, values):
        try:
            self._set("Integer", vrs, [int(v) for v in values])
        except VariableError as exc:
            self._fail(ERROR, f"set_integer: {exc}")
        except Exception:
            self._access_failed("set_integer", vrs, None)

    def get_string(self, vrs):
        try:
            names = self._names["String"]
            return [str(getattr(self, names[vr])) for vr in vrs]
        except Exception:
            return self._access_failed("get_string", vrs, "")

    def set_string(self, vrs, values):
        if len(vrs) == 1 and vrs[0] == STATUS_WORD_VALUE_REFERENCE:
            try:
                self._share_status(values[0])
            except Exception:  # the shim then asks through STATUS_VALUE_REFERENCE
                self._word = None
            return
        try:
            self._set("String", vrs, [str(v) for v in values])
        except VariableError as exc:
            self._fail(ERROR, f"set_string: {exc}")
        except Exception:
            self._access_failed("set_string", vrs, None)

    def get_boolean(self, vrs):
        if not vrs:  # a host may ask for every Boolean, i.e. none
            return []
        return self._access_failed("get_boolean (this FMU has no Boolean variables)", vrs, False)

    def set_boolean(self, vrs, values):
        if vrs:
            self._access_failed("set_boolean (this FMU has no Boolean variables)", vrs, None)

    # -- FMU state ----------------------------------------------------------------------------

    def _flags(self):
        return (self._status, self._error, self._start_time, self._stop_time, self._time,
                self._initialized)

    def _get_fmu_state(self):
        try:
            memo = {id(obj): obj for obj in self.shared_objects()}
            internal = {name: getattr(self, name, None) for name in self.MODEL_ATTRIBUTES}
            internal.update(copy.deepcopy(
                {name: getattr(self, name, None) for name in self.STATE_ATTRIBUTES}, memo))
            return SavedState(type(self).__name__,
                              {v.name: getattr(self, v.name) for v in self._spec},
                              internal, self._flags(), self._model_key, inputs=self._inputs)
        except Exception as exc:
            self._fail(ERROR, self._explain(exc, "get FMU state"))
            return SavedState(type(self).__name__, invalid=f"saving it failed ({exc})")

    def _refuse(self, why):
        """Refuse a state in fmi2SetFMUstate: logged, REFUSED for the shim, nothing changed."""
        self._refused = True
        self.log(f"{type(self).__name__} '{self.instance_name}': fmi2SetFMUstate: {why}; the "
                 "instance is left as it was", Fmi2Status.error)

    def _set_fmu_state(self, state):
        try:
            if not isinstance(state, SavedState) or state.slave != type(self).__name__:
                slave = getattr(state, "slave", type(state).__name__)
                return self._refuse(f"the state is one of {slave}, not of {type(self).__name__}")
            if state.invalid:
                return self._refuse(f"the state cannot be restored: {state.invalid}")
            if state.packed is not None:
                self._unpack(state)
        except (vawt_fmu_state.StateError, VariableError) as exc:
            return self._refuse(f"the deserialised state cannot be restored: {exc}")
        except Exception as exc:
            return self._refuse(self._explain(exc, "the deserialised state cannot be restored"))
        try:
            memo = {id(obj): obj for obj in self.shared_objects()}
            memo.update({id(state.internal[name]): state.internal[name]
                         for name in self.MODEL_ATTRIBUTES
                         if state.internal.get(name) is not None})
            internal = copy.deepcopy(state.internal, memo)  # the state can be restored again
            for name, value in state.variables.items():
                setattr(self, name, value)
            for name, value in internal.items():
                setattr(self, name, value)
            self._model_key, self._inputs = state.model_key, state.inputs
            (self._status, self._error, self._start_time, self._stop_time, self._time,
             self._initialized) = state.flags
            self._inputs_valid = False
        except Exception as exc:
            self._fail(ERROR, self._explain(exc, "set FMU state"))
        self._arm()

    def _unpack(self, state):
        """Turn a deserialised state (:attr:`SavedState.packed`) into one that can be set.

        The variables and flags are checked against this FMU's; for a state saved after
        initialisation the models are rebuilt from the saved parameters (or the installed ones
        reused when they were built from the same), the records are built with the classes of
        :meth:`state_types` and checked with :meth:`check_restored`. Changes nothing of the
        instance; raises :class:`vawt_fmu_state.StateError` or :class:`VariableError`.
        """
        StateError = vawt_fmu_state.StateError  # noqa: N806
        tree = state.packed
        if not isinstance(tree, dict) or set(tree) != {"slave", "variables", "internal",
                                                       "flags", "inputs"}:
            raise StateError("the payload is not a state of a vawt FMU")
        if tree["slave"] != type(self).__name__:
            raise StateError(f"the state is one of {tree['slave']!r}, not of "
                             f"{type(self).__name__}")
        variables, internal, flags = tree["variables"], tree["internal"], tree["flags"]
        expected = {v.name: v.kind for v in self._spec}
        if not isinstance(variables, dict) or set(variables) != set(expected):
            raise StateError("the saved variables are not this FMU's (it was written by another "
                             "version of the FMU)")
        for name, kind in expected.items():
            if not isinstance(variables[name], _PYTHON_KINDS[kind]) or isinstance(
                    variables[name], bool):
                raise StateError(f"variable {name}: a {type(variables[name]).__name__}, not a "
                                 f"{kind}")
        if (not isinstance(internal, dict) or set(internal) != set(self.STATE_ATTRIBUTES)
                or not isinstance(flags, tuple) or len(flags) != 6):
            raise StateError("the saved internal state is not this FMU's (it was written by "
                             "another version of the FMU)")
        status, error, start, stop, time, initialized = flags
        number = (float, int)
        if not (status in (OK, DISCARD, ERROR) and isinstance(error, str)
                and isinstance(start, number) and isinstance(time, number)
                and (stop is None or isinstance(stop, number))
                and isinstance(initialized, bool)):
            raise StateError(f"the saved status and times {flags!r} are not this FMU's")
        inputs = tree["inputs"]
        check_input_records(inputs)
        if initialized:
            parameters = SimpleNamespace(**{v.name: variables[v.name] for v in self._spec
                                            if v.causality == "parameter"})
            key = self.model_key(parameters, internal)
            current = {name: getattr(self, name, None) for name in self.MODEL_ATTRIBUTES}
            reuse = (key == self._model_key and inputs == self._inputs
                     and all(v is not None for v in current.values()))
            # installed models built from these very files: only the files are looked at, not
            # where the parameters would find them now (which costs a parse of the turbine file)
            check_input_files(inputs, None if reuse else self.input_files, parameters)
            if reuse:
                models = current
            else:
                models = self.build_models(parameters, internal)
            restored = vawt_fmu_state.build(internal, self.state_types(models))
            self.check_restored(models, restored)
        else:
            key, models = None, {name: None for name in self.MODEL_ATTRIBUTES}
            restored = vawt_fmu_state.build(internal, {})
        state.variables, state.flags, state.model_key = dict(variables), flags, key
        state.inputs = inputs
        state.internal = {**models, **restored}
        state.packed = None

    @classmethod
    def _fmu_state_to_bytes(cls, state):
        """The payload of a serialised state (called by pythonfmu on the class; never raises:
        b"" for a state that cannot be serialised, which the shim refuses)."""
        try:
            if state.serialized is None:
                if state.invalid:
                    return b""
                state.serialized = vawt_fmu_state.encode({
                    "slave": state.slave,
                    "variables": state.variables,
                    "internal": {name: state.internal[name] for name in cls.STATE_ATTRIBUTES},
                    "flags": tuple(state.flags),
                    "inputs": state.inputs,
                })
            return state.serialized
        except Exception:
            return b""

    @classmethod
    def _fmu_state_from_bytes(cls, data):
        """A :class:`SavedState` from payload bytes (called by pythonfmu on the class; never
        raises: a payload that cannot be read gives a state that fmi2SetFMUstate refuses)."""
        state = SavedState(cls.__name__)
        try:
            state.serialized = bytes(data)
            state.packed = vawt_fmu_state.decode(state.serialized)
        except Exception as exc:
            state.invalid = f"{exc}"
        return state


class SavedState:
    """An FMU state of a Python FMU (what fmi2GetFMUstate hands out).

    Parameters
    ----------
    slave : str
        The slave class's name.
    variables : dict
        Variable name -> value.
    internal : dict
        :attr:`VawtSlave.MODEL_ATTRIBUTES` and :attr:`VawtSlave.STATE_ATTRIBUTES` -> value.
    flags : tuple
        Status, error text, start time, stop time, time, initialised.
    model_key : object
        :meth:`VawtSlave.model_key` of the models in ``internal``.
    inputs : dict
        :func:`input_records` of the files those models were built from.
    invalid : str
        Why the state cannot be restored (empty when it can).

    Attributes
    ----------
    packed : object
        The decoded payload of a deserialised state not set yet (None otherwise).
    serialized : bytes
        The payload, once serialised (kept, so that size and bytes agree).
    """

    __slots__ = ("slave", "variables", "internal", "flags", "model_key", "inputs", "invalid",
                 "packed", "serialized")

    def __init__(self, slave, variables=None, internal=None, flags=(), model_key=None,
                 invalid="", inputs=None):
        self.slave, self.variables, self.internal = slave, variables or {}, internal or {}
        self.flags, self.model_key, self.invalid = flags, model_key, invalid
        self.inputs = inputs or {}
        self.packed = self.serialized = None


# ---------------------------------------------------------------------------------------------
# The input files of a state: a deserialised state is set only if the files its models were
# built from are as they were when it was saved
# ---------------------------------------------------------------------------------------------

#: A file modified less than this before its digest was taken may change again without a new
#: modification time (file systems keep times to between 1 ns and 2 s): its size and time are
#: then never taken to mean "unchanged", it is digested again (git's "racily clean" entries).
RACY_NS = 2_000_000_000
#: (real path, size [bytes], mtime [ns], ctime [ns]) -> sha256 of a file that was not racy when
#: digested: a file is read once per process while its size and times stay the same (the
#: rotor's turbulence box: tens of MB, about 1.4 GB/s). The status-change time ctime is part of
#: the identity because no user can set it: a file edited and given its old modification time
#: back by hand (``touch -d``, ``os.utime``) has a new ctime, so it is read and compared (on
#: Windows ctime is the creation time, and such a file passes on its size and mtime).
_FILE_DIGESTS = {}
_RECORD_KEYS = {"path": str, "size": int, "mtime_ns": (int, type(None)),
                "ctime_ns": (int, type(None)), "sha256": str}


def named_files(parameter, value, files):
    """``files`` (key -> path, from a reader's ``*_files``) keyed by what names each file:
    ``"parameter turbine = 'sandia17m'"``, ``"parameter turbine = 'sandia17m', airfoils.X.file"``.
    """
    return {f"parameter {parameter} = {value!r}" + (f", {key}" if key else ""): path
            for key, path in files.items()}


def _file_record(path):
    path = os.path.realpath(path)
    before = os.stat(path)
    key = (path, before.st_size, before.st_mtime_ns, before.st_ctime_ns)
    digest = _FILE_DIGESTS.get(key)
    if digest is None:
        with open(path, "rb") as fh:
            digest = hashlib.file_digest(fh, "sha256").hexdigest()
    after = os.stat(path)
    trusted = ((after.st_size, after.st_mtime_ns, after.st_ctime_ns) == key[1:]
               and time.time_ns() - after.st_mtime_ns > RACY_NS)
    if trusted:
        _FILE_DIGESTS[key] = digest
    return {"path": path, "size": after.st_size,
            "mtime_ns": after.st_mtime_ns if trusted else None,
            "ctime_ns": after.st_ctime_ns if trusted else None, "sha256": digest}


def input_records(files):
    """What -> {path, size [bytes], mtime_ns and ctime_ns (None: not to be trusted), sha256} of
    ``files`` (what -> path, :meth:`VawtSlave.input_files`), as they are now."""
    return {what: _file_record(path) for what, path in files.items()}


def check_input_records(inputs):
    """Raise :class:`vawt_fmu_state.StateError` if ``inputs`` is not a dict of records of
    :func:`input_records`."""
    if not (isinstance(inputs, dict) and all(
            isinstance(what, str) and isinstance(record, dict) and set(record) == set(_RECORD_KEYS)
            and all(isinstance(record[k], kind) and not isinstance(record[k], bool)
                    for k, kind in _RECORD_KEYS.items())
            for what, record in inputs.items())):
        raise vawt_fmu_state.StateError("the saved input files are not this FMU's (it was "
                                        "written by another version of the FMU)")


def _change(record, path):
    """How the file at ``path`` differs from ``record`` (None: it does not)."""
    try:
        st = os.stat(path)
    except OSError as exc:
        return f"is gone ({exc.strerror})"
    same = path == record["path"] or os.path.realpath(path) == record["path"]
    if (same and record["mtime_ns"] is not None
            and (st.st_size, st.st_mtime_ns, st.st_ctime_ns)
            == (record["size"], record["mtime_ns"], record["ctime_ns"])):
        return None  # the same file, size and times: unchanged, without reading it
    try:
        now = _file_record(path)
    except OSError as exc:
        return f"cannot be read ({exc.strerror})"
    if now["sha256"] == record["sha256"]:
        return None
    return (f"has other contents: {now['size']} bytes, sha256 {now['sha256'][:16]}... now; "
            f"{record['size']} bytes, sha256 {record['sha256'][:16]}... when the state was saved")


def check_input_files(inputs, input_files, parameters):
    """Raise :class:`vawt_fmu_state.StateError` naming the first file of ``inputs`` (the
    :func:`input_records` saved with a state) that is not as it was.

    Each file is looked for where ``input_files(parameters)`` (:meth:`VawtSlave.input_files`)
    finds it now (a bundled turbine lies in each instance's own resources folder), else (or
    with ``input_files`` None) where it was. A file of the same path, size, modification
    time and status-change time is taken as unchanged (see :data:`RACY_NS`, :data:`_FILE_DIGESTS`);
    any other is read and compared by its sha256 digest.
    """
    try:
        now = {} if input_files is None else input_files(parameters)
    except (ValueError, OSError):  # a file is gone or damaged: each is looked for where it was
        now = {}
    for what, record in inputs.items():
        path = str(now.get(what, record["path"]))
        change = _change(record, path)
        if change:
            moved = ("" if os.path.realpath(path) == record["path"]
                     else f" (the state was saved with {record['path']})")
            raise vawt_fmu_state.StateError(
                f"{what}: the file {path} {change}{moved}; the state was saved with a model built "
                "from other input files: put the file back as it was when the state was saved, "
                "or start the run again from initialisation instead of restoring this state")
