"""Bad parameters and inputs: fmi2Error (fmi2Discard where a retry can succeed), a log message
naming the variable, the value and the allowed range, and a host process that keeps running.

The harness instantiates with logging off: messages of status warning and worse must reach the
host anyway (the status shim forwards them).
"""

import math
import re
from pathlib import Path

import pytest
from fmu_harness import DISCARD, ERROR, OK, Harness

import vawt_fmus
from vawt_fmus.build import build_one


def _rotor(built_fmus, **params):
    fmu = Harness(built_fmus["VawtRotor"])
    return fmu, fmu.initialize(**params)


def _one_error(fmu, *fragments):
    errors = fmu.errors()
    assert errors, fmu.messages
    for fragment in fragments:
        assert fragment in errors[0], (fragment, errors[0])
    return errors[0]


@pytest.mark.parametrize(("name", "value", "fragments"), [
    # refused by fmi2SetReal: the variable's own range
    ("wind_speed", math.nan, ("set_real", "wind_speed = nan", "a finite number in [0, 60] m/s")),
    ("surge_velocity", math.inf, ("set_real", "surge_velocity = inf", "[-100, 100] m/s")),
    ("surge_position", -math.inf, ("set_real", "surge_position = -inf", "[-1000, 1000] m")),
    ("wind_speed", 70.0, ("set_real", "wind_speed = 70.0", "[0, 60] m/s")),
    # refused by fmi2DoStep: a range that depends on the turbine
    ("rotor_speed", 7.0, ("do_step", "rotor_speed = 7.0", "[-5.00024, 5.00024] rad/s",
                          "MAX_TIP_SPEED")),
    ("rotor_speed", -5.1, ("do_step", "rotor_speed = -5.1", "[-5.00024, 5.00024] rad/s")),
])
def test_rotor_bad_input_in_a_step_is_an_error(built_fmus, name, value, fragments):
    fmu, status = _rotor(built_fmus)
    assert status == OK
    assert fmu.step(0.1, **{name: value}) == ERROR
    _one_error(fmu, *fragments)
    # fmi2Error is final: a good input does not revive the instance.
    assert fmu.step(0.1, **{name: 0.5}) == ERROR
    assert "not allowed in state 'error'" in fmu.errors()[-1]
    fmu.close()


@pytest.mark.parametrize(("params", "fragments"), [
    ({"turbine": "nope"}, ("turbine = 'nope'", "merz2012_130m, rm2, sandia17m, sandia34m")),
    ({"turbine": "missing/turbine.toml"}, ("turbine = 'missing/turbine.toml'", "no such")),
    ({"turbulence_file": "/no/such/box.json"}, ("turbulence_file = '/no/such/box.json'",
                                                "no such file")),
    ({"rows": 1}, ("set_integer", "rows = 1", "[2, 500]")),
    ({"rows": 2**31 - 1}, ("set_integer", "rows = 2147483647", "[2, 500]")),
    ({"initial_azimuth": 1e308}, ("set_real", "initial_azimuth = 1e+308", "[-1000, 1000] rad")),
    ({"turbulence_file": "x" * 10000}, ("turbulence_file = 'xxx", "(10000 characters)",
                                        "not a usable path")),
    ({"columns": 35}, ("columns = 35", "even multiple of the number of blades (2)")),
    ({"dynamic_stall": "bl"}, ("dynamic_stall = 'bl'", "'none', 'oye'")),
    ({"inflow_time_scale": 0.0}, ("inflow_time_scale = 0.0", "[0.001, 1000]")),
    ({"air_density": math.nan}, ("air_density = nan", "finite")),
    ({"air_density": 1e308}, ("air_density = 1e+308", "[0, 2] kg/m3")),
    ({"air_density": 1e-308}, ("air_density = 1e-308", "0 (the turbine file's value) or "
                                                       "[0.01, 2] kg/m3")),
    ({"rotor_speed": 6.0}, ("rotor_speed = 6.0", "[-5.00024, 5.00024] rad/s")),
])
def test_rotor_bad_parameter_fails_initialisation(built_fmus, params, fragments):
    fmu, status = _rotor(built_fmus, **params)
    assert status == ERROR  # from fmi2ExitInitializationMode itself
    _one_error(fmu, *fragments)
    assert fmu.step(0.1) == ERROR
    fmu.close()


def test_garbage_turbulence_file_names_the_file(built_fmus, tmp_path):
    bad = tmp_path / "box.bts"
    bad.write_bytes(b"not a TurbSim file")
    fmu, status = _rotor(built_fmus, turbine="sandia17m", turbulence_file=str(bad))
    assert status == ERROR
    _one_error(fmu, f"turbulence_file = '{bad}'", "box.bts")
    fmu.close()


@pytest.mark.parametrize(("params", "fragments"), [
    ({"law": "pitch"}, ("law = 'pitch'", "'deepwind_5mw', 'quadratic_knee'")),
    ({"inertia": -1.0}, ("inertia = -1.0", "[1e-06, 1e+12] kg.m2")),
    ({"torque_coefficient": 0.0}, ("torque_coefficient = 0.0", "[1e-12, 1e+12]")),
    ({"knee_speed": math.inf}, ("knee_speed = inf", "[1e-06, 1000] rad/s")),
    ({"ramp_slope": 1.0e6}, ("ramp_slope: 1000000.0 is below 2 torque_coefficient knee_speed",)),
    ({"initial_rotor_speed": 1e308}, ("initial_rotor_speed = 1e+308", "[-1000, 1000] rad/s")),
    ({"initial_rotor_speed": math.nan}, ("initial_rotor_speed = nan", "finite")),
])
def test_generator_bad_parameter(built_fmus, params, fragments):
    fmu = Harness(built_fmus["SoftStallGenerator"])
    assert fmu.initialize(**params) == ERROR
    _one_error(fmu, *fragments)
    fmu.close()


def test_generator_nan_torque_is_an_error(built_fmus):
    fmu = Harness(built_fmus["SoftStallGenerator"])
    assert fmu.initialize() == OK
    assert fmu.step(0.1, aero_torque=math.nan) == ERROR
    _one_error(fmu, "aero_torque = nan", "finite")
    fmu.close()


def test_exception_in_a_step_is_a_discard_with_traceback_and_a_retry_succeeds(built_fmus):
    # The published DeepWind fit drives a reversed rotor away in finite time (test_drivetrain):
    # one long step raises inside the core; a shorter step from the same state is fine.
    fmu = Harness(built_fmus["SoftStallGenerator"])
    assert fmu.initialize(law="deepwind_5mw", initial_rotor_speed=0.1) == OK
    before = fmu.get("rotor_speed")
    assert fmu.step(1000.0, aero_torque=-3.0e7) == DISCARD
    message = _one_error(fmu, "OverflowError", "diverges", "retry with a smaller step")
    assert "Traceback (most recent call last)" in message
    assert fmu.get("rotor_speed") == before  # the state is unchanged
    # FMI 2.0: after fmi2Discard ("step failed") fmi2DoStep is not allowed ...
    assert fmu.step(0.5, aero_torque=-3.0e7) == ERROR
    assert any("fmi2SetReal is not allowed in state 'step failed'" in m for m in fmu.errors())
    fmu.close()
    # ... a retry restores a state saved before the step
    fmu = Harness(built_fmus["SoftStallGenerator"])
    assert fmu.initialize(law="deepwind_5mw", initial_rotor_speed=0.1) == OK
    state = fmu.save()
    assert fmu.step(1000.0, aero_torque=-3.0e7) == DISCARD
    assert fmu.restore(state, 0.0) == OK
    assert fmu.step(0.5, aero_torque=-3.0e7) == OK  # fmi2Discard is not final
    assert fmu.get("rotor_speed")[0] < before[0]
    fmu.close()


@pytest.mark.parametrize(("params", "fragments"), [
    ({"mass": 0.0}, ("mass = 0.0", "[1, 1e+10] kg")),
    ({"mass": 1e-308}, ("mass = 1e-308", "[1, 1e+10] kg")),
    ({"mass": 1e308}, ("mass = 1e+308", "[1, 1e+10] kg")),
    ({"stiffness": -1.0}, ("stiffness = -1.0", "[0, 1e+14] N/m")),
    ({"stiffness": 1e308}, ("stiffness = 1e+308", "[0, 1e+14] N/m")),
    ({"natural_frequency": 1e308}, ("natural_frequency = 1e+308", "[0, 10] Hz")),
    ({"initial_velocity": -1e308}, ("initial_velocity = -1e+308", "[-100, 100] m/s")),
    ({"damping_ratio": -0.1}, ("damping_ratio = -0.1", "[0, 10]")),
    ({"natural_frequency": -1.0}, ("natural_frequency = -1.0", "[0, 10] Hz")),
    ({"initial_position": math.inf}, ("initial_position = inf", "finite")),
])
def test_platform_bad_parameter(built_fmus, params, fragments):
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize(**params) == ERROR
    _one_error(fmu, *fragments)
    fmu.close()


def test_platform_nan_thrust_is_an_error(built_fmus):
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize() == OK
    assert fmu.step(0.1, thrust=math.nan) == ERROR
    _one_error(fmu, "thrust = nan", "finite")
    fmu.close()


def test_wind_source_bad_parameters(built_fmus, tmp_path):
    fmu = Harness(built_fmus["WindSource"])
    assert fmu.initialize(mode="gust") == ERROR
    _one_error(fmu, "mode = 'gust'", "'constant', 'step', 'csv'")
    fmu.close()
    missing = str(tmp_path / "none.csv")
    fmu = Harness(built_fmus["WindSource"])
    assert fmu.initialize(mode="csv", csv_file=missing) == ERROR
    _one_error(fmu, f"csv_file = '{missing}'", "no such file")
    fmu.close()
    bad = tmp_path / "bad.csv"
    bad.write_text("time,wind_speed\n0,8\n1,fast\n")
    fmu = Harness(built_fmus["WindSource"])
    assert fmu.initialize(mode="csv", csv_file=str(bad)) == ERROR
    _one_error(fmu, "line 3, column wind_speed", "must be a number, got 'fast'")
    fmu.close()


@pytest.mark.parametrize("dt", [0.0, -0.1, math.nan])
def test_bad_step_size_is_an_error(built_fmus, dt):
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize() == OK
    assert fmu.step(dt) == ERROR
    _one_error(fmu, "step_size", "> 0 s")
    fmu.close()


def test_setting_an_output_or_a_parameter_after_initialisation_is_an_error(built_fmus):
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize() == OK
    # fmi2SetReal refuses it, and the instance is in the error state.
    assert fmu.set(surge_position=1.0) == ERROR
    assert fmu.step(0.1) == ERROR
    _one_error(fmu, "set_real", "(surge_position)", "an input")
    fmu.close()
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize() == OK
    assert fmu.set(mass=1.0) == ERROR
    assert fmu.step(0.1) == ERROR
    _one_error(fmu, "(mass)", "an input")
    fmu.close()


def test_a_host_cannot_set_the_shims_status_word(built_fmus):
    # The value reference through which the shim hands the slave its status word's address:
    # refused from a host (it would make the slave write wherever the host points).
    source = (Path(vawt_fmus.__file__).parent / "shim" / "fmi2_status_shim.c").read_text()
    word_vr = int(re.search(r"#define SHIM_WORD_VR (\d+)u", source).group(1))
    fmu = Harness(built_fmus["SurgePlatform"])
    assert fmu.initialize() == OK
    assert fmu._status(fmu.fmu.setString, [word_vr], ["0x10"]) == ERROR
    _one_error(fmu, "fmi2SetString", f"value reference {word_vr}")
    fmu.close()


def test_an_error_after_good_steps_reaches_the_host_through_the_status_word(built_fmus):
    # Steps whose inputs took set_real's fast path, then one bad input: still fmi2Error at
    # fmi2SetReal (read by the shim from the status word), and the error is sticky.
    fmu, status = _rotor(built_fmus)
    assert status == OK
    for k in range(3):
        assert fmu.step(0.1, wind_speed=8.0 + k, rotor_speed=0.7) == OK
    assert fmu.set(surge_velocity=math.nan) == ERROR
    assert fmu.step(0.1) == ERROR
    _one_error(fmu, "set_real", "surge_velocity = nan")
    fmu.close()


def test_restoring_a_state_saved_before_an_error_recovers(built_fmus):
    fmu, status = _rotor(built_fmus)
    assert status == OK and fmu.step(0.1) == OK
    state, t = fmu.save(), fmu.time
    good = (fmu.step(0.1), fmu.get("thrust"))
    assert fmu.restore(state, t) == OK
    assert fmu.step(0.1, wind_speed=math.nan) == ERROR
    assert fmu.restore(state, t) == OK  # FMI 2.0: restart from a state stored before the error
    assert (fmu.step(0.1, wind_speed=8.0), fmu.get("thrust")) == good
    fmu.close()


def test_without_the_shim_errors_surface_as_discard_at_the_next_step(built_fmus, tmp_path):
    # pythonfmu alone cannot return fmi2Error, nor fail fmi2ExitInitializationMode, and passes
    # messages only with logging on: the documented fallback of an FMU built with --no-shim.
    path = build_one("SurgePlatform", tmp_path, shim=None)
    fmu = Harness(path, logging_on=True)
    assert fmu.initialize(mass=-1.0) == OK
    assert fmu.step(0.1) == DISCARD
    _one_error(fmu, "mass = -1.0", "[1, 1e+10] kg")
    # every later refusal quotes the first error once, not the refusal before it (a message
    # that grew by one quote per call was a memory leak of a host that keeps stepping)
    assert fmu.step(0.1) == DISCARD and fmu.step(0.1) == DISCARD
    refusals = [m for m in fmu.errors() if "refused after an earlier error" in m]
    assert len(refusals) >= 2
    assert all(m.count("refused after an earlier error") == 1 and "mass = -1.0" in m
               for m in refusals)
    fmu.close()
    quiet = Harness(path, logging_on=False)
    assert quiet.initialize(mass=-1.0) == OK
    assert quiet.step(0.1) == DISCARD
    assert quiet.errors() == []  # what the shim fixes
    quiet.close()
