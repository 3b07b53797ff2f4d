"""TUDk dynamic inflow: closed-form transfer function, the paper's worked example, exactness."""

import numpy as np
import pytest

from vawt.dynamic_inflow import (
    TAU2_RATIO,
    frequency_response,
    time_constants,
    transfer_function,
    update,
)


def test_paper_worked_example():
    # Merz (2012) section 4: R = 50 m, |V0| = 8 m/s, a = 0.2 -> tau1 = 9.3 s, tau2 = 2.4 s.
    tau1, tau2 = time_constants(50.0, np.array(8.0), np.array(0.2 * 8.0))
    # The paper quotes two significant figures: hold to half a unit of the last digit.
    assert tau1 == pytest.approx(9.3, abs=0.05)
    assert tau2 == pytest.approx(2.4, abs=0.05)


def test_time_constant_scale_and_floor():
    t1, t2 = time_constants(50.0, np.array(8.0), np.array(1.6), scale=20.0)
    base, _ = time_constants(50.0, np.array(8.0), np.array(1.6))
    assert t1 == pytest.approx(20.0 * base, rel=1e-15)  # a pure multiplier
    assert t2 == pytest.approx(TAU2_RATIO * t1, rel=1e-15)
    # a is capped at 0.5 and |V0| floored at 0.1 m/s: finite constants in zero wind.
    t1z, _ = time_constants(50.0, np.array(0.0), np.array(5.0))
    assert t1z == pytest.approx(1.1 / (1 - 0.65) * 50.0 / 0.1, rel=1e-12)


@pytest.mark.parametrize("freq", [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0])
def test_transfer_function_matches_closed_form(freq):
    # PHYSICS 7 / paper Figure 2 example: tau1 = 9.3 s, tau2 = 0.263 tau1.
    tau1 = 9.3
    tau2 = TAU2_RATIO * tau1
    # 40 steps per period: the closed form is exact for an input linear over the step, so the
    # only error is the piecewise-linear representation of the sine, O((w dt)^2) ~ 2.5e-3.
    response = frequency_response(freq, tau1, tau2, steps_per_period=40)
    h = transfer_function(freq, tau1, tau2)
    # For v_q = sin(w t), v = |H| sin(w t + phi) = Re(H) sin + Im(H) cos.
    expected = complex(h.real, h.imag)
    assert abs(response - expected) < 5e-3 * max(abs(expected), 1e-3) + 2e-4


def test_update_exact_for_linear_input_any_step():
    # The update is exact for a linear input: one step of 2 h equals two steps of h to round-off,
    # even with dt much larger than the time constants (no stability limit).
    args = dict(tau1=np.array(0.5), tau2=np.array(0.1315))
    q0, q1 = 2.0, -1.0
    one = update(np.array(0.3), np.array(-0.2), q0, q1, dt=4.0, **args)
    mid = 0.5 * (q0 + q1)
    half = update(np.array(0.3), np.array(-0.2), q0, mid, dt=2.0, **args)
    two = update(*half, mid, q1, dt=2.0, **args)
    np.testing.assert_allclose(one, two, rtol=1e-12, atol=1e-12)


def test_update_matches_fine_runge_kutta():
    # Independent check of the closed form: RK4 with 20000 substeps (error ~ (h/tau)^4 ~ 1e-19).
    tau1, tau2, dt, q0, q1 = 9.3, 0.263 * 9.3, 0.7, 1.0, -2.0

    def rhs(t, x):
        q = q0 + (q1 - q0) * t / dt
        return np.array([(q + 0.6 * tau1 * (q1 - q0) / dt - x[0]) / tau1, (x[0] - x[1]) / tau2])

    x, n = np.array([0.3, -0.5]), 20000
    h = dt / n
    for k in range(n):
        t = k * h
        k1 = rhs(t, x)
        k2 = rhs(t + h / 2, x + h / 2 * k1)
        k3 = rhs(t + h / 2, x + h / 2 * k2)
        k4 = rhs(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    got = update(np.array(0.3), np.array(-0.5), q0, q1, np.array(tau1), np.array(tau2), dt)
    np.testing.assert_allclose(got, x, rtol=1e-10)


def test_steady_input_converges_to_input():
    v_int, v = np.array(0.0), np.array(0.0)
    for _ in range(200):
        v_int, v = update(v_int, v, 1.5, 1.5, np.array(1.0), np.array(0.263), 0.5)
    assert float(v) == pytest.approx(1.5, rel=1e-12)  # gain 1 at zero frequency (H(0) = 1)


def test_tudk_ratios_are_the_filter_ratios_for_tau2_of_tudk():
    # tudk_ratios is filter_ratios with tau2 = 0.263 tau1, rearranged to save divisions: the
    # same five quantities up to rounding. Each differs by a few operations of relative error
    # 1.1e-16 (2^-53) each, so 1e-14 relative bounds them with margin.
    from vawt.dynamic_inflow import filter_ratios, tudk_ratios

    for tau1 in (1e-3, 0.05, 0.37, 2.4, 9.3, 187.0, 3.1e4):
        for dt in (1e-4, 0.01, 0.05, 1.0):
            rearranged = tudk_ratios(tau1, 1.0 / dt)
            direct = filter_ratios(tau1, TAU2_RATIO * tau1, dt)
            np.testing.assert_allclose(rearranged, direct, rtol=1e-14, atol=0.0)


def test_harmonic_mean_of_the_kernels():
    # 2 a b / (a + b) is 2 / (1/a + 1/b) rearranged: equal up to rounding (a few operations of
    # relative error 2^-53 each: 1e-15 relative bounds them).
    from vawt.rotor_kernels import harmonic_mean

    for a, b in ((0.3, 0.3), (0.01, 5.0), (2.7, 2.9), (1e-3, 1e3)):
        assert harmonic_mean(a, b) == pytest.approx(2.0 / (1.0 / a + 1.0 / b), rel=1e-15)
