"""The status shim's fast path of fmi2SetReal and fmi2GetReal (item 8 of its header).

After initialisation the shim writes accepted inputs straight into the slave's buffer and reads
buffered variables from it. These tests check what a host sees on that path against what the
checked path guarantees: the limits are the model's (not only the declared ranges), a refused
value is the same fmi2Error with the same message, and the buffer is the variable everywhere
(get of an input, FMU state restore, the physics).
"""

import pytest
from fmu_harness import ERROR, OK, Harness, call_status

#: VawtRotor's tip-speed bound for the 130 m rotor: MAX_TIP_SPEED / R = 325 / 65 rad/s (R is
#: 65.0 m to 4 digits, so the factors 0.99 and 1.01 below are clearly inside and outside).
TIP_LIMIT_130M = 325.0 / 65.0


@pytest.fixture
def rotor(built_fmus):
    fmu = Harness(built_fmus["VawtRotor"], logging_on=True)
    assert fmu.initialize(initial_settling=0.0, rows=4, columns=4) == OK, fmu.errors()
    yield fmu
    fmu.close()


@pytest.fixture
def generator(built_fmus):
    fmu = Harness(built_fmus["SoftStallGenerator"], logging_on=True)
    assert fmu.initialize() == OK, fmu.errors()
    yield fmu
    fmu.close()


def test_an_input_reads_back_as_set_in_step_complete(generator):
    assert generator.set(aero_torque=1.25e6) == OK
    assert generator.get("aero_torque") == [1.25e6]  # exact: the same double, copied


def test_a_restored_state_restores_the_buffered_inputs_and_outputs(generator):
    assert generator.step(0.1, aero_torque=2.0e6) == OK
    saved_time = generator.time
    state = generator.save()
    before = generator.get("aero_torque", "rotor_speed", "generator_torque")
    assert generator.step(0.1, aero_torque=-3.0e6) == OK
    assert generator.get("aero_torque", "rotor_speed") != before[:2]
    assert generator.restore(state, saved_time) == OK
    # exact: the restored variables are the saved doubles
    assert generator.get("aero_torque", "rotor_speed", "generator_torque") == before


def test_a_speed_within_the_declared_range_but_beyond_the_tip_speed_limit_fails_the_step(rotor):
    # The declared range of rotor_speed is [-1000, 1000] rad/s; the model's limit is tighter.
    # The fast path must not take such a value: the checked path accepts it at fmi2SetReal (as
    # before the fast path) and do_step's input check refuses it.
    assert rotor.set(rotor_speed=TIP_LIMIT_130M * 0.99) == OK
    assert rotor.set(rotor_speed=TIP_LIMIT_130M * 1.01) == OK
    assert call_status(rotor.fmu.doStep, rotor.time, 0.01) == ERROR
    assert any("rotor_speed" in m and "MAX_TIP_SPEED" in m for m in rotor.errors()), rotor.errors()


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0])
def test_a_wind_speed_that_is_not_finite_or_out_of_range_is_refused_with_its_name(rotor, value):
    assert rotor.set(wind_speed=value) == ERROR
    assert any("wind_speed" in m for m in rotor.errors()), rotor.errors()


def test_inputs_set_on_the_fast_path_drive_the_step(built_fmus):
    # two instances, one stepped with a higher wind: their thrusts must differ, and an instance
    # given the same inputs as another must give the same thrust (exactly: same doubles in)
    runs = []
    for wind in (8.0, 8.0, 9.0):
        fmu = Harness(built_fmus["VawtRotor"])
        assert fmu.initialize(initial_settling=0.0, rows=4, columns=4) == OK, fmu.errors()
        assert fmu.step(0.05, wind_speed=wind, rotor_speed=0.7) == OK, fmu.errors()
        assert fmu.get("wind_speed") == [wind]
        runs.append(fmu.get("thrust")[0])
        fmu.close()
    assert runs[0] == runs[1]
    assert runs[2] != runs[0]
