"""The vectorizable exp and atan2 of vawt.vector_math against the C library (math.exp, atan2)."""

import math

import numpy as np
import pytest
from numba import njit

from vawt.vector_math import atan2_element, exp_decay, exp_element, sincos_element


@njit(error_model="numpy")
def _exp_all(x, out):
    for i in range(x.size):
        out[i] = exp_element(x[i])


@njit(error_model="numpy")
def _atan2_all(y, x, out):
    for i in range(x.size):
        out[i] = atan2_element(y[i], x[i])


@njit(error_model="numpy")
def _sincos_all(x, sin_out, cos_out):
    for i in range(x.size):
        sin_out[i], cos_out[i] = sincos_element(x[i])


def _ulp_error(value, exact):
    """|value - exact| in units of the spacing of doubles at exact (the subnormal spacing below)."""
    return np.abs(value - exact) / np.spacing(np.abs(exact))


def test_exp_within_two_ulp_over_the_whole_range():
    rng = np.random.default_rng(20261221)
    x = np.concatenate([
        rng.uniform(-745.0, 709.7, 400_000),  # the whole range with a finite, nonzero result
        rng.uniform(-2.0, 2.0, 400_000),  # where the rotor's lags live (-dt/tau)
        rng.uniform(-745.0, -708.0, 50_000),  # subnormal results
        np.arange(-40, 41) * math.log(2.0) / 2.0,  # the reduction's boundaries, |r| = ln(2)/2
    ])
    out = np.empty_like(x)
    _exp_all(x, out)
    exact = np.array([math.exp(v) for v in x])
    # 2 ulp: Cephes exp.c reports a peak relative error of 2.2e-16 (1 ulp) for its reduction and
    # Pade form, and the final 1 + 2 p/(q - p) and the scaling to a subnormal each round once more.
    assert _ulp_error(out, exact).max() <= 2.0


@pytest.mark.parametrize(("x", "expected"), [
    (0.0, 1.0), (-0.0, 1.0), (709.79, math.inf), (710.0, math.inf), (1e308, math.inf),
    (math.inf, math.inf), (-745.2, 0.0), (-746.0, 0.0), (-1e308, 0.0), (-math.inf, 0.0),
    (-745.13, 5e-324),  # the smallest subnormal
])
def test_exp_special_values_as_the_c_library(x, expected):
    out = np.empty(1)
    _exp_all(np.array([x]), out)
    assert out[0] == expected


def test_exp_nan_stays_nan():
    out = np.empty(1)
    _exp_all(np.array([math.nan]), out)
    assert math.isnan(out[0])


def test_atan2_within_two_ulp_for_finite_arguments():
    rng = np.random.default_rng(7)
    n = 400_000
    y = rng.standard_normal(n) * np.exp(rng.uniform(-40.0, 40.0, n))
    x = rng.standard_normal(n) * np.exp(rng.uniform(-40.0, 40.0, n))
    # the octant and branch boundaries: |y| = |x|, t = 0.66, and near the axes
    t = rng.uniform(0.0, 1.0, n)
    y = np.concatenate([y, t, np.full(n, 0.66) + rng.uniform(-1e-9, 1e-9, n), -t, t * 1e-12])
    x = np.concatenate([x, -np.ones(n), np.ones(n), -t, -np.ones(n)])
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    exact = np.array([math.atan2(a, b) for a, b in zip(y, x, strict=True)])
    # 2 ulp: Cephes atan.c reports 2.2e-16 peak relative error (1 ulp) on [0, 1], and the octant
    # step (pi/2 - a or pi - a) rounds once more.
    assert _ulp_error(out, exact).max() <= 2.0


def test_atan2_signed_zeros_and_axes_as_the_c_library():
    values = [0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, 3.0, -3.0]
    y = np.array([a for a in values for _ in values])
    x = np.array([b for _ in values for b in values])
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    exact = np.array([math.atan2(a, b) for a, b in zip(y, x, strict=True)])
    on_axis = (y == 0.0) | (x == 0.0) | (np.abs(y) == np.abs(x))
    assert np.array_equal(out[on_axis], exact[on_axis])  # 0, +-pi/4, +-pi/2, +-3pi/4, +-pi exactly
    assert np.array_equal(np.signbit(out), np.signbit(exact))  # +-0 and +-pi as the C library
    assert _ulp_error(out, exact).max() <= 2.0  # as in the random test above


def test_atan2_nan_and_infinite_arguments():
    y = np.array([math.nan, 1.0, math.inf, -math.inf, math.inf, 1.0])
    x = np.array([1.0, math.nan, 1.0, -2.0, math.inf, -math.inf])
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    assert np.isnan(out[[0, 1, 4]]).all()  # NaN in, NaN out; both infinite: NaN (documented)
    one_infinite = [math.atan2(a, b) for a, b in zip(y[[2, 3, 5]], x[[2, 3, 5]], strict=True)]
    assert np.array_equal(out[[2, 3, 5]], one_infinite)  # +-pi/2 and pi as the C library


def _sincos(x):
    sin_out, cos_out = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, sin_out, cos_out)
    return sin_out, cos_out


def test_sincos_within_two_ulp_and_one_rounding_of_one():
    rng = np.random.default_rng(20261222)
    x = np.concatenate([
        rng.uniform(-math.pi / 4.0, math.pi / 4.0, 200_000),  # no reduction
        rng.uniform(-4.0, 4.0, 200_000),  # the angles of attack and alpha_f
        rng.uniform(-1e6, 1e6, 100_000),
        rng.uniform(-5e8, 5e8, 50_000),  # to 2^29: the reduction's products stay exact
        np.arange(-40, 41) * math.pi / 4.0,  # the octants' boundaries
    ])
    sin_x, cos_x = _sincos(x)
    sin_c, cos_c = np.sin(x), np.cos(x)
    # 2.3e-16 absolute: the Cephes polynomials are within 1 ulp on |z| <= pi/4 (sin.c reports
    # 2.2e-16 peak relative error) and the result rounds once more; near a zero of sin or cos
    # (x near k pi/2, k != 0) the relative error grows, as the three-part pi/4 leaves an
    # absolute error of the reduced angle of about 1e-31 k.
    assert max(np.abs(sin_x - sin_c).max(), np.abs(cos_x - cos_c).max()) <= 2.3e-16
    # 2 ulp where the value is not near a zero (the same bound relative to the value)
    big_s, big_c = np.abs(sin_c) > 1e-3, np.abs(cos_c) > 1e-3
    assert _ulp_error(sin_x[big_s], sin_c[big_s]).max() <= 2.0
    assert _ulp_error(cos_x[big_c], cos_c[big_c]).max() <= 2.0
    small = np.abs(x) <= math.pi / 4.0  # no reduction: 2 ulp of the value everywhere
    assert _ulp_error(sin_x[small], sin_c[small]).max() <= 2.0


def test_sincos_special_values():
    x = np.array([0.0, -0.0, 1e-300, -5e-324, math.inf, -math.inf, math.nan])
    sin_x, cos_x = _sincos(x)
    assert np.array_equal(sin_x[:4], x[:4]) and np.array_equal(np.signbit(sin_x[:4]),
                                                               np.signbit(x[:4]))  # +-0 kept
    assert np.array_equal(cos_x[:4], np.ones(4))
    assert np.isnan(sin_x[4:]).all() and np.isnan(cos_x[4:]).all()  # as numpy: inf, NaN -> NaN


@njit(error_model="numpy")
def _both_exps(x, decay, element):
    for k in range(x.size):
        decay[k] = exp_decay(x[k])
        element[k] = exp_element(x[k])


def test_exp_decay_is_exp_element_where_the_result_is_normal():
    """exp_decay (one scale factor) against exp_element (two), which tests/core/test_vector_math
    holds to the C library: the same double wherever e^x is a normal number, 0 below, inf above,
    NaN through. Exact equality: for a normal result both scalings are exact multiplications by
    powers of two of the same e_r."""
    rng = np.random.default_rng(2612)
    x = np.concatenate([
        rng.uniform(-708.3964185322641, 709.0, 200_000), rng.uniform(-60.0, 0.0, 200_000),
        np.arange(-40, 41) * math.log(2.0) / 2.0, [-708.3964185322641, 0.0, -0.0, 709.0],
    ])
    decay, element = np.empty_like(x), np.empty_like(x)
    _both_exps(x, decay, element)
    np.testing.assert_array_equal(decay, element)
    special = np.array([-708.4, -745.0, -math.inf, 709.01, math.inf, math.nan])
    decay, element = np.empty(6), np.empty(6)
    _both_exps(special, decay, element)
    assert list(decay[:5]) == [0.0, 0.0, 0.0, math.inf, math.inf] and math.isnan(decay[5])
    assert 0.0 < element[0] < 2.3e-308  # where they differ: exp_element's subnormal
