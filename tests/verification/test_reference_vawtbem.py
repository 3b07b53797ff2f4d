"""Verification against the method author's own implementation (VAWT-BEM, RK4, same inputs).

The reference numbers (``tests/data/reference_vawtbem``, provenance there) come from the author's
Fortran program on uniform inflow at constant rotor speed. These tests run the same cases through
:mod:`vawt.rotor` and compare: they check agreement with an independent implementation of the same
method, not regression of this code. The remaining differences, and their sizes, are listed in
docs/validation.md ("Agreement with the author's implementation").
"""

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from as_run import DATA, turbine_toml

from vawt.io.turbines import load_turbine
from vawt.rotor import build_rotor, initial_state, step

SANDIA_SPEED = 3.52  # rad/s (33.6 rpm), as run
SANDIA_DT = 0.01  # s, as run
MERZ_WIND, MERZ_DT = 8.0, 0.02  # m/s, s, as run


def _csv(name):
    return np.genfromtxt(DATA / name, delimiter=",", names=True)


def _author_start(model, wind, omega):
    """The state the author's program starts from (VAWT-BEM ``simulateDeepwind``, first step).

    Attached flow, and V_i and the filter's v' both set to the quasi-steady induction V_iq that
    the first evaluation finds without induction (the bounded momentum balance, P 2); the
    filter's input is held there over the first step (his dV_iq/dt = 0 on it). The 25 s
    reference runs carry the transient from this start: from zero induction instead the
    4 m/s torque over the averaging window (t = 16.08 .. 25 s) is 1.0 % higher here and
    1.8 % higher in his program, against 0.03 % from this start (docs/validation.md).
    """
    state = initial_state(model)
    first, _ = step(model, state, 0.0, wind, omega)  # dt = 0: V_iq at t = 0, nothing advanced
    q = first.quasi_steady_induced_velocity
    return replace(
        state, induced_velocity=q.copy(), inflow_intermediate=q.copy(),
        quasi_steady_induced_velocity=q.copy(),
    )


def _run(model, wind, omega, dt, duration, every=None):
    """Step from the author's start; loads per step and, with ``every``, a per-step callback."""
    state = _author_start(model, wind, omega)
    n = int(round(duration / dt))
    thrust, torque = np.empty(n), np.empty(n)
    for k in range(n):
        state, out = step(model, state, dt, wind, omega)
        thrust[k], torque[k] = out.thrust, out.aero_torque
        if every is not None:
            every(state, out)
    return thrust, torque, state


def _tail_means(thrust, torque, omega, dt, revolutions, count=round):
    """Means of the last ``count(revolutions T / dt)`` samples: ``round`` for the 130 m
    reference and ``math.ceil`` for the Sandia 17 m one, as each was averaged (reproduced from
    the author's per-step output: 1047 samples reproduce the 130 m means at 0.6 rad/s to the
    printed digits, 1048 do not; 893 reproduce every Sandia mean, 892 move the 4 m/s torque
    by -0.12 % and the 20 m/s thrust by -0.09 %)."""
    n = int(count(revolutions * 2 * np.pi / omega / dt))
    return thrust[-n:].mean(), torque[-n:].mean()


@pytest.fixture(scope="module")
def sandia():
    return load_turbine("sandia17m")


# The author's power curve: 25 s per wind speed from his start (_author_start), means over the
# last 5 revolutions (README). The same here. Tolerance 1 % (issue 11 item 1): measured at most
# 0.34 % (thrust) and 0.99 % (torque, 12 m/s: there the author's own mean rises by 0.93 % from
# dt = 0.01 to 0.00125 s, this code's falls by 0.15 %); 4 m/s +0.13 % (it was +1.01 % from zero
# induction: the start-up transient, not the model; docs/validation.md).
@pytest.mark.slow
@pytest.mark.parametrize("row", range(9))
def test_sandia17m_power_curve_within_one_percent(sandia, row):
    ref = _csv("sandia17m_power_curve_33p6rpm.csv")[row]
    wind = float(ref["wind_speed_m_s"])
    model = build_rotor(sandia, nominal_wind_speed=wind, nominal_rotor_speed=SANDIA_SPEED)
    thrust, torque, _ = _run(model, wind, SANDIA_SPEED, SANDIA_DT, 25.0)
    t, q = _tail_means(thrust, torque, SANDIA_SPEED, SANDIA_DT, 5, count=math.ceil)
    assert t == pytest.approx(ref["mean_thrust_N"], rel=0.01)
    assert q == pytest.approx(ref["mean_torque_Nm"], rel=0.01)


# The same curve with dt = 0.0025 s in both programs, where the author's time-step error is
# small (at 12 m/s 0.06 % from dt = 0.0025 to 0.00125 s, against 0.87 % from 0.01 to
# 0.0025 s): the comparison of the two implementations of the model. Tolerance 1 %
# (issue 11 item 1): measured at most 0.08 % (thrust) and 0.27 % (torque, 8 m/s).
@pytest.mark.slow
@pytest.mark.parametrize("row", range(9))
def test_sandia17m_power_curve_at_small_step_within_one_percent(sandia, row):
    ref = _csv("sandia17m_power_curve_33p6rpm_dt0p0025.csv")[row]
    wind, dt = float(ref["wind_speed_m_s"]), 0.0025
    model = build_rotor(sandia, nominal_wind_speed=wind, nominal_rotor_speed=SANDIA_SPEED)
    thrust, torque, _ = _run(model, wind, SANDIA_SPEED, dt, 25.0)
    t, q = _tail_means(thrust, torque, SANDIA_SPEED, dt, 5, count=math.ceil)
    assert t == pytest.approx(ref["mean_thrust_N"], rel=0.01)
    assert q == pytest.approx(ref["mean_torque_Nm"], rel=0.01)


def _merz130m(kind, tmp_path):
    if kind == "bundled":
        return load_turbine("merz2012_130m")
    # Rotor centre height does not enter uniform inflow; the bundled file's value.
    path = turbine_toml(DATA / "merz130m_geometry_as_run.txt", tmp_path / "as_run.toml", 99.63)
    return load_turbine(path)


# The author's 130 m C_P curve at 8 m/s: 100 s runs (the README: 80-100 s), means over the last
# 2 revolutions, both from the author's start. Tolerance 1 % (issue 11 item 1): measured at
# most 0.12 % (as run) and 0.18 % (bundled: chord 3.9391 m against 3.9306 m as run, 60 file
# elements resampled to 20 rows). The probe's induction factor: measured 0.33-0.56 % below
# the reference; held to 2 % (the reference prints 4-5 digits and the probe is one element,
# whose share of the 2P ripple differs with the time integration).
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["as_run", "bundled"])
def test_merz130m_cp_curve_within_one_percent(kind, tmp_path):
    turbine = _merz130m(kind, tmp_path)
    for ref in _csv("merz130m_cp_tsr_8ms.csv"):
        omega = float(ref["rotor_speed_rad_s"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # Reynolds numbers clamped, as run
            model = build_rotor(
                turbine, rows=20, columns=36, nominal_wind_speed=MERZ_WIND,
                nominal_rotor_speed=omega,
            )
        probe = []
        thrust, torque, _ = _run(
            model, MERZ_WIND, omega, MERZ_DT, 100.0,
            every=lambda s, o, probe=probe: probe.append(-s.induced_velocity[0, 9, 17] / MERZ_WIND),
        )
        t, q = _tail_means(thrust, torque, omega, MERZ_DT, 2)
        n = int(round(2 * 2 * np.pi / omega / MERZ_DT))
        assert t == pytest.approx(ref["mean_thrust_N"], rel=0.01), omega
        assert q == pytest.approx(ref["mean_torque_Nm"], rel=0.01), omega
        # Row 10, column 9 of the author = row index 9, column index 17 here (175 deg).
        assert np.mean(probe[-n:]) == pytest.approx(ref["a_probe_row10_col9"], rel=0.02), omega


def _row10_history(sandia, wind, ref):
    """Blade 1, row 10 of the author (row index 9, blade 0 here) at the reference's times."""
    model = build_rotor(sandia, nominal_wind_speed=wind, nominal_rotor_speed=SANDIA_SPEED)
    start = ref["t_s"][0] - 1e-9
    rows = []

    def keep(state, out):
        if state.time > start and len(rows) < ref.size:
            rows.append(
                (state.time, out.angle_of_attack[9, 0], state.stall_flag[9, 0],
                 state.separation[9, 0])
            )

    _run(model, wind, SANDIA_SPEED, SANDIA_DT, ref["t_s"][-1] + 1e-9, every=keep)
    h = np.array(rows)
    np.testing.assert_allclose(h[:, 0], ref["t_s"], atol=1e-9)  # the same instants
    return h


@pytest.mark.parametrize("wind", [10, 20])
def test_sandia17m_row10_angle_of_attack_and_separation(sandia, wind):
    ref = _csv(f"sandia17m_row10_blade1_{wind}ms.csv")
    h = _row10_history(sandia, wind, ref)
    # Angle of attack within 0.2 deg RMS (issue 11 item 1); measured 0.005-0.007 deg.
    assert np.sqrt(np.mean((np.degrees(h[:, 1]) - ref["aoa_deg"]) ** 2)) < 0.2
    # The flag: the author prints the flag of the previous evaluation (QSflag0), so his sequence
    # is this one delayed by one step. Measured: identical so (0 of 356 samples differ); 1 %
    # allowed, for a reversal that starts one step apart (s crossing zero right at a step).
    flag, ref_flag = h[:-1, 2], ref["qsflag"][1:]
    assert np.mean(flag != ref_flag) < 0.01
    # Separation away from sign reversals (the author jumps to s_q one or two steps after s
    # crosses zero, this code where it crosses, see docs/validation.md): RMS measured
    # 0.001-0.006, largest 0.037. Allowed: RMS 0.015 and 0.06 at most (time integration: RK4
    # there, the exact lag with s_q linear over the step here).
    near = np.zeros(ref.size, dtype=bool)
    for shift in range(-1, 3):  # from a step before a flag to two steps after it
        near |= np.roll(ref["qsflag"] != 0, shift)
    d = (h[:, 3] - ref["s"])[~near]
    assert np.sqrt(np.mean(d**2)) < 0.015 and np.abs(d).max() < 0.06
