"""VawtRotor: the ghost-blade BEM rotor of :mod:`vawt.rotor` as an FMI 2.0 co-simulation slave.

A thin adapter: parameters and inputs are checked and handed to :func:`vawt.rotor.build_rotor`
(at exit_initialization_mode, with the current ``wind_speed`` and ``rotor_speed`` as the nominal
values that fix the dynamic-stall constants) and :func:`vawt.rotor.step_loads` (each do_step,
with the step size); the outputs are the core's outputs at the end of the step.
"""

import struct
import warnings
from pathlib import Path

import numpy as np
from pythonfmu.enums import Fmi2Status
from vawt_fmu_support import (
    Variable,
    VariableError,
    VawtSlave,
    brief,
    bundled,
    check_choice,
    check_range,
    named_files,
)

#: Largest blade speed |Omega| R accepted [m/s]: the documented rotor-speed range is
#: |rotor_speed| <= MAX_TIP_SPEED / R, with R the turbine's outer radius: 5.0 rad/s for the
#: 130 m rotor (R = 65.0 m), 38.9 rad/s for the Sandia 17 m (R = 8.36 m).
MAX_TIP_SPEED = 325.0
#: Accepted mean wind speeds [m/s].
WIND_SPEED_RANGE = (0.0, 60.0)
#: Accepted ranges of the numeric parameters and inputs (checked when set; 0 of air_density and
#: rotor_center_height means the turbine file's value). The grid bounds keep a rotor model in
#: memory (rows x columns <= 7.2e5 elements, ~0.3 GB); air is 0.4-1.4 kg/m3 from 10 km altitude to
#: a cold sea level; the other bounds exclude what no rotor meets (a 1000 rad start azimuth,
#: 1000 revolutions of settling, a 1 km excursion, a 100 m/s surge: the platform's ranges).
RANGES = {
    "rows": (2, 500), "columns": (2, 1440),
    "inflow_time_scale": (1.0e-3, 1.0e3), "air_density": (0.0, 2.0),
    "rotor_center_height": (0.0, 1.0e3), "initial_azimuth": (-1.0e3, 1.0e3),
    "initial_settling": (0.0, 1.0e3), "wind_speed": (0.0, 60.0), "rotor_speed": (-1.0e3, 1.0e3),
    "surge_position": (-1.0e3, 1.0e3), "surge_velocity": (-100.0, 100.0),
}
#: Smallest air density accepted other than 0 [kg/m3]: Mars' surface air is 0.02 kg/m3.
MIN_AIR_DENSITY = 0.01
#: Start values of the inputs: the paper's 8 m/s case near maximum C_P (PHYSICS 8, 11).
NOMINAL_WIND_SPEED, NOMINAL_ROTOR_SPEED = 8.0, 0.7

def _range(name):
    return dict(zip(("minimum", "maximum"), RANGES[name], strict=True))


#: Values of the string options handed to :func:`vawt.rotor.build_rotor` as they are: the FMU
#: checks them against the core's tuples (vawt.rotor.ROTOR_FRAMES, BLADE_INTERPOLATIONS), and a
#: test checks that these texts name exactly the core's values, the first being its default.
ROTOR_FRAMES = ("fixed", "mean_wind")
BLADE_INTERPOLATIONS = ("magnitude_direction", "linear")

_PARAMETERS = ("turbine", "rows", "columns", "dynamic_stall", "inflow_time_scale", "air_density",
               "rotor_center_height", "turbulence_file", "initial_azimuth", "initial_settling",
               "rotor_frame", "blade_interpolation")
_INPUTS = ("wind_speed", "rotor_speed", "surge_position", "surge_velocity")
_OUTPUTS = ("thrust", "side_force", "aero_torque", "aero_power", "azimuth",
            "induced_velocity_probe", "angle_of_attack_probe", "rotor_mean_wind_speed")
_ALL = _PARAMETERS + _INPUTS
#: Writes the values of _OUTPUTS (vawt.rotor.step_loads' order) into a float64 buffer at 0
_PACK = struct.Struct(f"{len(_OUTPUTS)}d").pack_into


class VawtRotor(VawtSlave):
    """Aerodynamic rotor of a floating Darrieus VAWT (ghost-blade BEM, Merz 2012)."""

    description = ("Darrieus VAWT rotor: ghost-blade blade-element momentum model with TUDk "
                   "dynamic inflow and Oye dynamic stall (Merz 2012), on a surging platform")
    DEFAULT_EXPERIMENT = (0.0, 60.0, 0.1)
    VARIABLES = (
        Variable("turbine", "parameter", "Bundled turbine name (merz2012_130m, sandia17m, "
                 "sandia34m) or the path of a turbine TOML file", kind="String",
                 start="merz2012_130m"),
        Variable("rows", "parameter", "Rows N_r of the swept surface (blade elements along the "
                 "span), >= 2", kind="Integer", start=20,
                 **_range("rows")),
        Variable("columns", "parameter", "Columns N_c of the swept surface (azimuthal "
                 "streamtubes), an even multiple of the number of blades", kind="Integer",
                 start=36,
                 **_range("columns")),
        Variable("dynamic_stall", "parameter", "Dynamic-stall model: oye (modified Oye), "
                 "beddoes_leishman (Beddoes-Leishman, OpenFAST's Gonzalez variant) or none "
                 "(quasi-steady)", kind="String", start="oye"),
        Variable("inflow_time_scale", "parameter", "Multiplier of the TUDk inflow time constants, "
                 "> 0 (1 dynamic, 0.05 quasi-steady, 20 constant induction)", unit="1",
                 start=1.0,
                 **_range("inflow_time_scale")),
        Variable("air_density", "parameter", "Air density; 0: the turbine file's value",
                 unit="kg/m3", start=0.0,
                 **_range("air_density")),
        Variable("rotor_center_height", "parameter", "Rotor centre height above ground, for "
                 "sampling the turbulence box; 0: the turbine file's value", unit="m",
                 start=0.0,
                 **_range("rotor_center_height")),
        Variable("turbulence_file", "parameter", "Turbulence box (HAWC2 box.json or its folder, "
                 "or TurbSim .bts); empty: uniform inflow", kind="String", start=""),
        Variable("initial_azimuth", "parameter", "Azimuth of real blade 1 at the start, from +X "
                 "(downwind) about +Z", unit="rad", start=0.0,
                 **_range("initial_azimuth")),
        Variable("initial_settling", "parameter", "Revolutions run before the start at the "
                 "initial wind and rotor speed (uniform wind, quasi-steady induction) so that the "
                 "run begins from the periodic equilibrium; 0: start from zero induction",
                 unit="1", start=3.0,
                 **_range("initial_settling")),
        Variable("rotor_frame", "parameter", "Orientation of the rotor frame: fixed (X stays "
                 "along the mean wind, the default) or mean_wind (X turned at every step to the "
                 "rotor-mean direction of the incoming wind, as the author's code does; the same "
                 "as fixed in uniform wind)", kind="String", start=ROTOR_FRAMES[0]),
        Variable("blade_interpolation", "parameter", "How a blade takes the wind and the "
                 "induction from the two surface columns it lies between: magnitude_direction "
                 "(magnitude and direction interpolated separately, the author's code, the "
                 "default) or linear (component by component)", kind="String",
                 start=BLADE_INTERPOLATIONS[0]),
        Variable("wind_speed", "input", "Mean wind speed at the rotor along +X (downwind), in "
                 "[0, 60] m/s", unit="m/s", start=NOMINAL_WIND_SPEED,
                 **_range("wind_speed")),
        Variable("rotor_speed", "input", "Rotor speed about +Z; |rotor_speed| * R <= 325 m/s "
                 "(5.0 rad/s for the 130 m rotor)", unit="rad/s", start=NOMINAL_ROTOR_SPEED,
                 **_range("rotor_speed")),
        Variable("surge_position", "input", "Platform surge along +X from rest", unit="m",
                 start=0.0,
                 **_range("surge_position")),
        Variable("surge_velocity", "input", "Platform surge velocity along +X", unit="m/s",
                 start=0.0,
                 **_range("surge_velocity")),
        Variable("thrust", "output", "Rotor force along +X (real blades)", unit="N",
                 initial_dependencies=_ALL),
        Variable("side_force", "output", "Rotor force along +Y (real blades)", unit="N",
                 initial_dependencies=_ALL),
        Variable("aero_torque", "output", "Aerodynamic torque about +Z (drives the rotor when "
                 "> 0)", unit="N.m", initial_dependencies=_ALL),
        Variable("aero_power", "output", "aero_torque * rotor_speed", unit="W",
                 initial_dependencies=_ALL),
        Variable("azimuth", "output", "Azimuth of real blade 1 from +X about +Z, in [0, 2 pi)",
                 unit="rad", initial_dependencies=("initial_azimuth",)),
        Variable("induced_velocity_probe", "output", "X component of the induced velocity at the "
                 "probe element (upwind, next to the equator and the midplane)", unit="m/s",
                 initial_dependencies=_ALL),
        Variable("angle_of_attack_probe", "output", "Angle of attack at the probe element",
                 unit="rad", initial_dependencies=_ALL),
        Variable("rotor_mean_wind_speed", "output", "X component of the incoming wind averaged "
                 "over the rotor's frontal area (upwind surface elements, weights A_e |n_x|); "
                 "wind_speed in uniform inflow", unit="m/s", initial_dependencies=_ALL),
    )
    DOC_EQUATIONS = """
<p>The rotor is the ghost-blade blade-element momentum model of Merz (2012), implemented in
<code>vawt.rotor</code>: the swept surface is divided into <i>N<sub>r</sub></i> rows and
<i>N<sub>c</sub></i> columns; <i>N<sub>c</sub></i> blades (of which <i>N<sub>b</sub></i> are real)
sample the flow at the surface elements; the momentum balance on each element gives the
quasi-steady induction (P 2), filtered by the TUDk two-lag model (P 3-8), and the blade lift
follows the dynamic-stall model chosen by <code>dynamic_stall</code> (the modified Oye model on
the lift, or Beddoes-Leishman on lift, drag and moment). Each step of size <i>h</i> advances the
azimuth by <i>&Omega; h</i> and returns the loads at the end of the step.</p>
<p>The platform motion enters as blade velocity (the relative wind is reduced by
<code>surge_velocity</code>) and, with a turbulence box, as a shift of the sampling point by
<code>surge_position</code> (frozen turbulence advected at the mean wind speed).</p>
<p>Outputs after a step depend on the inputs of that step only through the state: no direct
feedthrough (ModelStructure/Outputs dependencies="").</p>
<p><code>rotor_frame</code> = <code>mean_wind</code> turns the rotor frame's X at every step to the
rotor-mean direction of the incoming wind (with its swept surface and induction), as the
author's code does; <code>fixed</code> (the default) keeps X along the mean wind, since the wake
needs about <i>R</i>/<i>V</i> to follow a change of direction. In uniform wind along X both give
the same. <code>blade_interpolation</code> chooses how a blade between two surface columns takes
the wind and the induction: <code>magnitude_direction</code> (the default, the author's code)
interpolates magnitude and direction separately, which keeps the size of a vector that turns
with azimuth; <code>linear</code> interpolates the components. An unknown value of either is
fmi2Error at fmi2ExitInitializationMode, naming the parameter and the allowed values.</p>
"""
    DOC_REFERENCES = (
        "J. G. Leishman and T. S. Beddoes, A semi-empirical model for dynamic stall, J. American "
        "Helicopter Society 34(3) (1989) 3-17; R. Damiani and G. Hayman, The Unsteady "
        "Aerodynamics Module for FAST 8, NREL/TP-5000-66347 (2019).",
        "K. O. Merz, A Method for Analysis of VAWT Aerodynamic Loads under Turbulent Wind and "
        "Platform Motion, Energy Procedia 24 (2012) 44-51, doi:10.1016/j.egypro.2012.06.085.",
        "H. Snel and J. G. Schepers, Joint investigation of dynamic inflow effects and "
        "implementation of an engineering method, ECN-C--94-107 (1995).",
        "M. O. L. Hansen, Aerodynamics of Wind Turbines, 2nd ed., Earthscan (2008).",
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if (self._fast_in_names, self._fast_out_names) != (list(_INPUTS), list(_OUTPUTS)):
            raise RuntimeError("VawtRotor: the buffers' order is not _INPUTS, _OUTPUTS")
        self._core = None
        self._model = None
        self._state = None
        self._nominal = None
        self._warned = set()

    def _collect_warnings(self, caught):
        for w in caught:
            text = str(w.message)
            if text not in self._warned:
                self._warned.add(text)
                self.log(f"VawtRotor '{self.instance_name}': {text}", Fmi2Status.warning)

    def _load_turbine(self, turbine):
        files = bundled(self.resources, "vawt.io.turbines")
        paths = bundled(self.resources, "vawt.io.bundled")
        try:
            return files.load_turbine(turbine)
        except (ValueError, OSError) as exc:
            names = sorted(p.stem for p in (paths.models_dir() / "turbines").glob("*.toml"))
            raise VariableError("turbine", turbine, f"a bundled turbine name "
                                f"({', '.join(names)}) or a valid turbine file "
                                f"({brief(exc)})") from None

    def _load_field(self, turbulence_file):
        if not turbulence_file:
            return None
        allowed = ("an existing HAWC2 box.json (or a folder holding one) or TurbSim .bts file, "
                   "or empty for uniform inflow")
        try:
            exists = Path(turbulence_file).exists()
        except (OSError, ValueError) as exc:  # a name too long, a NUL character
            raise VariableError("turbulence_file", turbulence_file,
                                f"{allowed}; not a usable path ({type(exc).__name__})") from None
        if not exists:
            raise VariableError("turbulence_file", turbulence_file, allowed + "; no such file")
        boxes = bundled(self.resources, "vawt.io.boxes")
        try:
            return boxes.load_box(turbulence_file)
        except (ValueError, OSError) as exc:
            raise VariableError("turbulence_file", turbulence_file,
                                f"{allowed} ({brief(exc)})") from None

    @staticmethod
    def _check_rotor_speed(value, radius):
        limit = MAX_TIP_SPEED / radius
        if not -limit <= value <= limit:  # also False for NaN
            check_range("rotor_speed", value, -limit, limit, "rad/s",
                        f"|rotor_speed| * R <= MAX_TIP_SPEED = {MAX_TIP_SPEED:g} m/s, "
                        f"R = {radius:.6g} m")

    def check_inputs(self):
        super().check_inputs()
        check_range("wind_speed", self.wind_speed, *WIND_SPEED_RANGE, "m/s")
        self._check_rotor_speed(self.rotor_speed, self._model.outer_radius)

    def input_limits(self):
        # what check_inputs checks, for set_real's fast path (VawtSlave._input_checks)
        limit = MAX_TIP_SPEED / self._model.outer_radius
        return {"wind_speed": WIND_SPEED_RANGE, "rotor_speed": (-limit, limit)}

    MODEL_ATTRIBUTES = ("_core", "_model")
    #: _nominal: the wind and rotor speed at initialisation, which fix the stall constants.
    STATE_ATTRIBUTES = ("_state", "_nominal")

    def build_models(self, parameters, state):
        p = parameters
        rotor = bundled(self.resources, "vawt.rotor")
        if tuple(rotor.LOAD_NAMES) != _OUTPUTS:  # _publish and prepared_advance rely on it
            raise RuntimeError(f"the bundled vawt.rotor returns {rotor.LOAD_NAMES}, this FMU "
                               f"publishes {_OUTPUTS}")
        stall = bundled(self.resources, "vawt.dynamic_stall")
        # the ranges of RANGES were checked when the values were set
        check_choice("dynamic_stall", p.dynamic_stall, sorted(stall.MODELS))
        check_choice("rotor_frame", p.rotor_frame, rotor.ROTOR_FRAMES)
        check_choice("blade_interpolation", p.blade_interpolation, rotor.BLADE_INTERPOLATIONS)
        if 0.0 < p.air_density < MIN_AIR_DENSITY:
            raise VariableError("air_density", p.air_density,
                                f"0 (the turbine file's value) or [{MIN_AIR_DENSITY:g}, "
                                f"{RANGES['air_density'][1]:g}] kg/m3")
        wind_speed, rotor_speed = state["_nominal"]
        turbine = self._load_turbine(p.turbine)
        self._check_rotor_speed(rotor_speed, turbine.outer_radius)
        field = self._load_field(p.turbulence_file)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                model = rotor.build_rotor(
                    turbine, rows=p.rows, columns=p.columns,
                    dynamic_stall=p.dynamic_stall, inflow_time_scale=p.inflow_time_scale,
                    air_density=p.air_density if p.air_density > 0 else None,
                    rotor_center_height=(p.rotor_center_height
                                         if p.rotor_center_height > 0 else None),
                    field=field, nominal_wind_speed=wind_speed,
                    nominal_rotor_speed=rotor_speed, rotor_frame=p.rotor_frame,
                    blade_interpolation=p.blade_interpolation,
                )
            except ValueError as exc:  # the core's InputError names the field and the range
                field_name = getattr(exc, "field", "rotor")
                raise VariableError(field_name, getattr(p, field_name, "?"),
                                    getattr(exc, "allowed", str(exc))) from None
        self._collect_warnings(caught)
        return {"_core": rotor, "_model": model}

    def model_key(self, parameters, state):
        return super().model_key(parameters, state) + (tuple(state["_nominal"]),)

    def input_files(self, parameters):
        # the turbine file with its airfoil tables, and the turbulence box's files
        p = parameters
        files = named_files("turbine", p.turbine,
                            bundled(self.resources, "vawt.io.turbines").turbine_files(p.turbine))
        if p.turbulence_file:
            boxes = bundled(self.resources, "vawt.io.boxes")
            files |= named_files("turbulence_file", p.turbulence_file,
                                 boxes.box_files(p.turbulence_file))
        return files

    def state_types(self, models):
        # RotorState, and the record classes of vawt.rotor_records should the state come to
        # hold some of them (read by name from the bundled sources, never from the bytes)
        records = bundled(self.resources, "vawt.rotor_records")
        types = {name: cls for name, cls in vars(records).items()
                 if isinstance(cls, type) and issubclass(cls, tuple) and hasattr(cls, "_fields")}
        return {**types, "RotorState": models["_core"].RotorState}

    def check_restored(self, models, internal):
        """The saved arrays must have the shapes and dtypes of this model's state."""
        template = models["_core"].initial_state(models["_model"])
        saved = internal["_state"]
        for name, value in vars(template).items():
            given = getattr(saved, name)
            if isinstance(value, np.ndarray) and (
                    not isinstance(given, np.ndarray) or given.shape != value.shape
                    or given.dtype != value.dtype):
                raise VariableError(f"state field {name}", getattr(given, "shape", given),
                                    f"an array of shape {value.shape} and dtype {value.dtype}")

    def initialize(self, start_time):
        self._nominal = (self.wind_speed, self.rotor_speed)
        parameters = self.parameters()
        models = self.build_models(parameters, {"_nominal": self._nominal})
        rotor, model = models["_core"], models["_model"]
        rotor_wind = bundled(self.resources, "vawt.rotor_wind")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            self._check_box(rotor_wind, model.field, model, start_time)
            state = rotor.settled_state(model, self.wind_speed, self.rotor_speed,
                                        revolutions=self.initial_settling,
                                        azimuth=self.initial_azimuth, time=start_time)
            # Outputs at the start: the loads of the initial state (a step of zero length).
            _, loads = rotor.step_loads(model, state, 0.0, self.wind_speed, self.rotor_speed,
                                        self.surge_position, self.surge_velocity)
        self._collect_warnings(caught)
        self.install_models(models, self.model_key(parameters, {"_nominal": self._nominal}))
        self._state = state
        self._publish(loads)

    def _check_box(self, rotor_wind, field, model, start_time):
        """Stop on a box that does not cover the rotor; warn of one that repeats within the run
        or reaches below the ground (vawt.rotor_wind.box_coverage), saying by how much."""
        if field is None:
            return
        duration = None if self._stop_time is None else self._stop_time - start_time
        problems, notes = rotor_wind.box_coverage(field, model, duration)
        if problems:
            raise VariableError("turbulence_file", self.turbulence_file,
                                "a box that covers every point the rotor samples; "
                                + "; ".join(problems))
        for note in notes:
            warnings.warn(note, stacklevel=2)

    def _publish(self, loads):
        # step_loads' values (vawt.rotor.LOAD_NAMES) into the outputs' buffer
        # (VawtSlave._make_buffers), which holds them in the same order (_OUTPUTS)
        _PACK(self._fast_out, 0, *loads)

    def advance(self, current_time, step_size):
        self.prepared_advance()(current_time, step_size)

    def prepared_advance(self):
        # No warnings are captured here: the core warns only while the rotor is built (Reynolds
        # numbers outside the tables, logged by initialize); catching them every step cost 4 us
        # of a 100 us step. A non-finite output is an fmi2Error (VawtSlave._check_outputs).
        # The inputs' buffer holds wind_speed, rotor_speed, surge_position, surge_velocity
        # (_INPUTS), the order of rotor.step's arguments. The core, the model and the buffers
        # are bound (rebuilt by VawtSlave._arm whenever the models change); the state is read
        # from and written to the instance's attribute _state, which the FMU state saves.
        # (Positional arguments and element writes: *inputs and one write of a new array cost
        # 0.5 us more per step.)
        # The core's step_loads returns the outputs in the buffer's order (_OUTPUTS), written
        # in one struct.pack_into (0.25 us; eight element writes from a record's attributes
        # cost 0.65 us).
        step, model, attributes = self._core.step_loads, self._model, self.__dict__
        inputs, outputs, pack = self._fast_in, self._fast_out, _PACK

        def advance(current_time, step_size):
            state, loads = step(model, attributes["_state"], step_size, inputs[0], inputs[1],
                                inputs[2], inputs[3])
            attributes["_state"] = state
            pack(outputs, 0, *loads)

        return advance
