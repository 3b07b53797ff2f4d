"""The status shim's direct fmi2DoStep (item 9 of its header).

While its fast path is armed, the shim calls the slave's prepared step itself instead of going
through pythonfmu's dispatch of do_step. These tests check that the host sees what it sees
through pythonfmu: the same outputs to the bit, the same statuses and logged messages for a
failed step, fmi2Fatal with the exception for one that escapes the slave, and pythonfmu's
fmi2LastSuccessfulTime. The reference instance has the direct call switched off (the shim's
``step`` pointer cleared, so that every fmi2DoStep goes through pythonfmu's do_step) and, where
said, the prepared step too (so that do_step takes the checked step, ``_checked_step``).
The slave objects live in this process (fmpy loads the FMU here); they are found by their
instance name.
"""

import dataclasses
import gc
import math
import sys

import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime
from fmu_harness import DISCARD, ERROR, FATAL, OK, Harness, call_status

ROTOR = {"initial_settling": 0.0, "rows": 4, "columns": 4}
OUTPUTS = ("thrust", "side_force", "aero_torque", "aero_power", "azimuth",
           "induced_velocity_probe", "angle_of_attack_probe", "rotor_mean_wind_speed")


def _slave(name):
    gc.collect()  # the slaves of freed instances (pythonfmu's variables make cycles)
    found = [o for o in gc.get_objects()
             if type(o).__name__ == "VawtRotor" and getattr(o, "instance_name", None) == name]
    assert len(found) == 1, found
    return found[0]


def _through_pythonfmu(slave, checked=False):
    """Switch the shim's direct call off (and with ``checked`` the prepared step too)."""
    slave._word.fast.step = None  # first: the shim must not call a step that goes away
    if checked:
        slave._fast_step = None


@pytest.fixture
def pair(built_fmus):
    """Two rotors: the first stepped directly by the shim, the second through pythonfmu."""
    fmus = [Harness(built_fmus["VawtRotor"], instance_name=name, logging_on=True)
            for name in ("direct", "reference")]
    for fmu in fmus:
        assert fmu.initialize(**ROTOR) == OK, fmu.errors()
    yield fmus
    for fmu in fmus:
        fmu.close()


@pytest.fixture
def calls(monkeypatch, pair):
    """Counts of do_step calls (pythonfmu's dispatch) by instance name."""
    cls = type(_slave("direct"))
    counts = {"direct": 0, "reference": 0}
    original = cls.do_step

    def counted(self, current_time, step_size):
        counts[self.instance_name] += 1
        return original(self, current_time, step_size)

    monkeypatch.setattr(cls, "do_step", counted)
    return counts


def _errors(fmu):
    """The errors logged, with the instance's name taken out."""
    name = f"'{fmu.fmu.instanceName}'"
    return [m.replace(name, "'instance'") for m in fmu.errors()]


def _inputs(k):
    return {"wind_speed": 8.0 + 0.3 * math.sin(0.4 * k), "rotor_speed": 0.7 + 0.01 * k,
            "surge_position": 0.2 * math.sin(0.5 * k), "surge_velocity": 0.1 * math.cos(0.5 * k)}


@pytest.mark.parametrize("checked", [False, True], ids=["prepared", "checked"])
def test_direct_steps_give_the_outputs_of_pythonfmus_path_bit_for_bit(pair, calls, checked):
    direct, reference = pair
    _through_pythonfmu(_slave("reference"), checked)
    for k in range(12):
        results = [(fmu.step(0.05, **_inputs(k)), fmu.get(*OUTPUTS)) for fmu in pair]
        assert results[0] == results[1]  # exact: the same core step from the same doubles
        assert results[0][0] == OK
    assert direct.time == reference.time
    # the direct instance never went through pythonfmu's dispatch; the reference always did
    assert calls == {"direct": 0, "reference": 12}


def test_a_step_that_does_not_continue_the_last_one_is_the_same_error_on_both_paths(pair, calls):
    _through_pythonfmu(_slave("reference"))
    for fmu in pair:
        assert fmu.step(0.05) == OK
        assert call_status(fmu.fmu.doStep, fmu.time + 1.0, 0.05) == ERROR
    assert _errors(pair[0]) == _errors(pair[1])
    assert any("currentCommunicationPoint" in m for m in pair[0].errors()), pair[0].errors()
    assert calls == {"direct": 0, "reference": 2}


def test_a_non_finite_output_is_the_same_error_with_the_same_message(pair, calls):
    _through_pythonfmu(_slave("reference"))
    for fmu in pair:
        slave = _slave(fmu.fmu.instanceName)
        nan = np.full_like(slave._state.induced_velocity, math.nan)
        slave._state = dataclasses.replace(slave._state, induced_velocity=nan)
        assert fmu.step(0.05) == ERROR
        assert math.isnan(fmu.get("induced_velocity_probe")[0])
    assert _errors(pair[0]) == _errors(pair[1])
    assert any("output thrust = nan" in m for m in pair[0].errors()), pair[0].errors()
    assert calls == {"direct": 0, "reference": 1}


class _Broken:
    """A rotor state whose every field raises ``error`` (the core reads state.time first)."""

    def __init__(self, error):
        self.error = error

    def __getattr__(self, name):
        raise self.error


def test_an_exception_in_the_physics_is_a_discard_with_its_traceback_logged(pair, calls):
    direct, _ = pair
    slave = _slave("direct")
    state = slave._state
    slave._state = _Broken(ValueError("a broken state"))
    assert direct.step(0.05) == DISCARD
    (message,) = direct.errors()
    assert "ValueError: a broken state" in message
    assert "the state is unchanged and a retry with a smaller step may succeed" in message
    assert "Traceback (most recent call last)" in message
    assert slave._state.error.args == ("a broken state",)  # nothing was replaced
    slave._state = state
    assert calls["direct"] == 0


class _Escaping(BaseException):
    """Not an Exception: the slave lets it through, as pythonfmu's path would."""


def test_an_exception_escaping_the_slave_is_fatal_with_its_repr(pair, calls):
    direct, _ = pair
    slave = _slave("direct")
    state = slave._state
    slave._state = _Broken(_Escaping("out of the slave"))
    assert call_status(direct.fmu.doStep, direct.time, 0.05) == FATAL
    slave._state = state
    assert any(m.startswith("Fatal py exception encountered: [doStep]")
               and "_Escaping('out of the slave')" in m for m in direct.errors()), \
        direct.errors()
    # fmi2Fatal: only fmi2FreeInstance is allowed now
    assert call_status(direct.fmu.doStep, direct.time, 0.05) == ERROR
    assert calls["direct"] == 0


def test_last_successful_time_is_pythonfmus_on_both_paths(pair):
    _through_pythonfmu(_slave("reference"))
    for fmu in pair:
        assert fmu.step(0.05) == OK
        assert fmu.step(0.05) == OK
        assert fmu.fmu.getRealStatus(fmi2LastSuccessfulTime) == fmu.time
        slave = _slave(fmu.fmu.instanceName)
        state = slave._state
        slave._state = _Broken(ValueError("a broken state"))
        start = fmu.time
        assert fmu.step(0.05) == DISCARD
        slave._state = state
        # pythonfmu: the start of a discarded step
        assert fmu.fmu.getRealStatus(fmi2LastSuccessfulTime) == start


def test_a_reset_instance_steps_as_one_that_never_ran(built_fmus, monkeypatch):
    # fmi2Reset disarms the shim's fast path before pythonfmu replaces the slave (whose
    # buffers and prepared step go with it); initialised again with other parameters, the
    # instance must arm on the new slave and give, through the direct step, the outputs of an
    # instance that never ran, to the bit. A stale buffer or step would give the old rotor's.
    other = {"initial_settling": 0.0, "rows": 6, "columns": 8,
             "dynamic_stall": "beddoes_leishman"}
    reused, fresh = (Harness(built_fmus["VawtRotor"], instance_name=name, logging_on=True)
                     for name in ("reused", "fresh"))
    assert reused.initialize(**ROTOR) == OK
    for _ in range(5):
        assert reused.step(0.05, wind_speed=9.0) == OK
    before = _slave("reused")
    # the support module as the FMU loaded it (from its resources)
    magic = sys.modules[type(before).__mro__[1].__module__].FAST_PATH_MAGIC
    assert call_status(reused.fmu.reset) == OK
    assert before._word.fast.armed != magic  # disarmed by the reset
    del before
    reused.time = 0.0
    assert reused.initialize(**other) == OK, reused.errors()
    assert fresh.initialize(**other) == OK, fresh.errors()
    slave = _slave("reused")
    assert slave._word.fast.armed == magic
    assert slave._word.fast.step == id(slave._fast_step)
    entered = []
    cls = type(slave)
    original = cls.do_step
    monkeypatch.setattr(cls, "do_step", lambda self, *a: entered.append(1) or original(self, *a))
    for k in range(10):
        inputs = {"wind_speed": 8.0 + 0.1 * k, "surge_velocity": 0.01 * k}
        assert reused.step(0.05, **inputs) == OK and fresh.step(0.05, **inputs) == OK
        assert reused.get(*OUTPUTS) == fresh.get(*OUTPUTS)
    assert entered == []  # both stepped by the shim directly, not through pythonfmu
    assert reused.errors() == [] and fresh.errors() == []
    for fmu in (reused, fresh):
        fmu.close()
