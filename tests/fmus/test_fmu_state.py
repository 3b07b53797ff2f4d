"""Instances keep separate state; fmi2Get/SetFMUstate restore the whole internal state."""

import pytest
from fmpy import extract
from fmu_harness import OK, Harness

OUTPUTS = {
    "VawtRotor": ("thrust", "side_force", "aero_torque", "azimuth", "induced_velocity_probe",
                  "angle_of_attack_probe"),
    "SoftStallGenerator": ("rotor_speed", "generator_torque", "electrical_power"),
    "SurgePlatform": ("surge_position", "surge_velocity", "surge_acceleration"),
    "WindSource": ("wind_speed",),
}
INPUTS = {
    "VawtRotor": lambda k: {"wind_speed": 8.0 + 0.1 * (k % 4), "rotor_speed": 0.7,
                            "surge_velocity": 0.05 * (k % 3)},
    "SoftStallGenerator": lambda k: {"aero_torque": 5.0e6 + 1.0e6 * (k % 5)},
    "SurgePlatform": lambda k: {"thrust": 1.0e5 * (1 + k % 4)},
    "WindSource": lambda k: {},
}
PARAMETERS = {"WindSource": {"mode": "step", "step_time": 1.05}}


def _run(fmu, name, ks, dt=0.1):
    out = []
    for k in ks:
        assert fmu.step(dt, **INPUTS[name](k)) == OK
        out.append(fmu.get(*OUTPUTS[name]))
    return out


@pytest.mark.parametrize("name", list(OUTPUTS))
def test_step_save_step_restore_step_repeats_exactly(built_fmus, name):
    fmu = Harness(built_fmus[name])
    assert fmu.initialize(**PARAMETERS.get(name, {})) == OK
    _run(fmu, name, range(5))
    state, t = fmu.save(), fmu.time
    first = _run(fmu, name, range(5, 15))
    later = _run(fmu, name, range(15, 25))
    assert fmu.restore(state, t) == OK
    again = _run(fmu, name, range(5, 15))
    assert again == first  # bit for bit: the whole state came back
    assert fmu.restore(state, t) == OK  # and it can be restored a second time
    assert _run(fmu, name, range(5, 15)) == first
    # The state did move on in between (else the test could not fail).
    assert later != first
    fmu.fmu.freeFMUstate(state)
    fmu.close()


def test_rotor_state_restore_includes_the_stall_and_inflow_arrays(built_fmus):
    fmu = Harness(built_fmus["VawtRotor"])
    assert fmu.initialize(initial_settling=0.0) == OK  # from zero induction: the arrays move
    _run(fmu, "VawtRotor", range(10))
    state, t = fmu.save(), fmu.time
    first = _run(fmu, "VawtRotor", range(10, 20))
    # The induction (and separation) arrays move on between the save and the restore, and they
    # are not FMU variables: if only the registered variables came back (pythonfmu's own
    # get/set state), the outputs after the restore would differ from the first run.
    probe = [row[4] for row in first]
    assert abs(probe[-1] - probe[0]) > 1e-3
    assert fmu.restore(state, t) == OK
    assert _run(fmu, "VawtRotor", range(10, 20)) == first
    fmu.close()


@pytest.mark.parametrize("same_folder", [True, False], ids=["one extraction", "two extractions"])
def test_two_rotor_instances_keep_separate_state(built_fmus, same_folder):
    path = built_fmus["VawtRotor"]
    folder = extract(path)
    a = Harness(path, "a", unzip_dir=folder)
    b = Harness(path, "b", unzip_dir=folder if same_folder else extract(path))
    assert a.initialize(rotor_speed=0.6) == OK
    assert b.initialize(rotor_speed=0.8, initial_azimuth=1.0) == OK
    out_a, out_b = [], []
    for k in range(12):  # interleaved
        assert a.step(0.1, wind_speed=8.0) == OK
        assert b.step(0.1, wind_speed=10.0 + 0.1 * k) == OK
        out_a.append(a.get(*OUTPUTS["VawtRotor"]))
        out_b.append(b.get(*OUTPUTS["VawtRotor"]))
    a.close()
    b.close()
    solo = Harness(path, "solo", unzip_dir=folder)
    assert solo.initialize(rotor_speed=0.6) == OK
    alone = []
    for _ in range(12):
        assert solo.step(0.1, wind_speed=8.0) == OK
        alone.append(solo.get(*OUTPUTS["VawtRotor"]))
    solo.close()
    assert out_a == alone  # b's steps did not touch a's state
    assert out_b != out_a
