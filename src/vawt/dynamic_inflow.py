"""TUDk (Oye) two-lag dynamic inflow filter, integrated exactly over a step (PHYSICS 7).

    v' + tau1 dv'/dt = v_q + 0.6 tau1 dv_q/dt        (P 3)
    v  + tau2 dv /dt = v'                            (P 4)

with tau1 = 1.1 / (1 - 1.3 a) R / |V0| (P 5), a = min(|V_iq| / |V0|, 0.5) (P 6) and
tau2 = 0.263 tau1 (P 8). Both time constants are multiplied by a scale (1 dynamic, 0.05
quasi-steady, 20 constant induction; paper section 5.2).

The input v_q is taken linear over the step. With y = v' - 0.6 v_q, (P 3) becomes
tau1 dy/dt + y = 0.4 v_q, so y and then v have closed forms; the update is exact for any dt/tau
(the same approach as OpenFAST's DBEMT), never an explicit scheme.

References
----------
K. O. Merz, Energy Procedia 24 (2012) 44-51, eqs. (3)-(8); H. Snel and J. G. Schepers,
ECN-C--94-107 (1995).
"""

import numpy as np
from numba import float64 as _F8
from numba import guvectorize, njit, vectorize

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.vector_math import exp_element

#: tau2 / tau1 for r/R = 0.7 (P 7, P 8).
TAU2_RATIO = 0.263
#: Velocity floor [m/s] in the time constants, as the author's SMALLV.
SMALL_VELOCITY = 0.1


@njit(cache=True, error_model="numpy", inline="always")
def tau1_element(radius, incoming_speed, quasi_steady_speed, scale):
    """tau1 of the TUDk model at one surface element [s] (P 5-6); tau2 = 0.263 tau1 (P 8)."""
    v0 = max(incoming_speed, SMALL_VELOCITY)
    a = min(quasi_steady_speed / v0, 0.5)  # (P 6)
    return (scale * 1.1 * radius) / ((1.0 - 1.3 * a) * v0)  # (P 5), one division


_tau1 = vectorize([_F8(_F8, _F8, _F8, _F8)], cache=True)(tau1_element.py_func)


def time_constants(radius, incoming_speed, quasi_steady_speed, scale=1.0):
    """tau1 and tau2 of the TUDk model (P 5-8).

    Parameters
    ----------
    radius : float
        Outer rotor radius R [m].
    incoming_speed : numpy.ndarray
        |V0| [m/s] (floored at 0.1 m/s).
    quasi_steady_speed : numpy.ndarray
        |V_iq| [m/s].
    scale : float
        Multiplier of both time constants [-].

    Returns
    -------
    tuple of numpy.ndarray
        (tau1, tau2) [s].
    """
    tau1 = _tau1(radius, incoming_speed, quasi_steady_speed, scale)
    return tau1, TAU2_RATIO * tau1  # (P 8)


@njit(cache=True, error_model="numpy", inline="always")
def filter_ratios(tau1, tau2, dt):
    """:func:`filter_weights` before the exponentials: (r1, r2, -1 / r1, -1 / r2, g).

    The rotor's kernel computes these for every element in one vectorized pass and the
    exponentials in a second one (with them in one loop, LLVM leaves the loop scalar).
    """
    r1, r2 = tau1 / dt, tau2 / dt
    return r1, r2, -1.0 / r1, -1.0 / r2, tau1 / (tau1 - tau2)


#: tau1 / (tau1 - tau2) for tau2 = TAU2_RATIO tau1 (P 8), and 1 / TAU2_RATIO.
_TUDK_GAIN = 1.0 / (1.0 - TAU2_RATIO)
_INVERSE_TAU2_RATIO = 1.0 / TAU2_RATIO


@njit(cache=True, error_model="numpy", inline="always")
def tudk_ratios(tau1, inverse_dt):
    """:func:`filter_ratios` for tau2 = TAU2_RATIO tau1 (P 8), given 1 / dt [1/s].

    The same quantities with one division instead of five (the rotor's pass over the surface
    elements is bound by its divisions): r2 = 0.263 r1, -1/r2 = -(1/r1) / 0.263 and the
    constant g = 1 / (1 - 0.263); they differ from :func:`filter_ratios` by rounding.
    """
    r1 = tau1 * inverse_dt
    x1 = -1.0 / r1
    return r1, TAU2_RATIO * r1, x1, x1 * _INVERSE_TAU2_RATIO, _TUDK_GAIN


@njit(cache=True, error_model="numpy")
def filter_weights(tau1, tau2, dt):
    """Per-element constants of the exact update over dt: (r1, r2, e1, e2, g).

    r = tau / dt, e = exp(-dt / tau), g = tau1 / (tau1 - tau2) (see :func:`filter_element`).
    The exponentials are :func:`vawt.vector_math.exp_element` (arithmetic only, the one the
    rotor's kernel uses in its vectorized pass).
    """
    r1, r2, x1, x2, g = filter_ratios(tau1, tau2, dt)
    return r1, r2, exp_element(x1), exp_element(x2), g


@njit(cache=True, error_model="numpy", inline="always")
def filter_element(v_int, v, vq_start, vq_end, r1, r2, e1, e2, g):
    """One component of :func:`update`, given :func:`filter_weights`; returns (v', v)."""
    # With q0 = vq_start, q1 = vq_end and y = v' - 0.6 v_q, tau1 y' + y = 0.4 v_q(t) gives
    #   y(t) = 0.4 v_q(t) - 0.4 (q1 - q0) r1 + C e^(-t/tau1),  C = v'_0 - q0 + 0.4 (q1 - q0) r1;
    # then v' = A + B t + C e^(-t/tau1) with A = q0 - 0.4 (q1 - q0) r1, B = (q1 - q0)/dt, and
    # tau2 v' + v = v' gives v(t) = A + B (t - tau2) + D e^(-t/tau1) + E e^(-t/tau2),
    # D = C tau1/(tau1 - tau2), E = v_0 - A + B tau2 - D.
    dq = vq_end - vq_start
    c = v_int - vq_start + 0.4 * r1 * dq
    a0 = vq_start - 0.4 * r1 * dq
    v_int_end = vq_end - 0.4 * r1 * dq + c * e1
    v_end = a0 * (1.0 - e2) + dq * (1.0 - r2 * (1.0 - e2)) + c * (g * (e1 - e2)) + v * e2
    return v_int_end, v_end


@guvectorize(
    [(_F8, _F8, _F8, _F8, _F8, _F8, _F8, _F8[:], _F8[:])],
    "(),(),(),(),(),(),()->(),()",
    cache=True,
)
def _update_ufunc(v_int, v, vq_start, vq_end, tau1, tau2, dt, v_int_out, v_out):
    r1, r2, e1, e2, g = filter_weights(tau1, tau2, dt)
    v_int_out[0], v_out[0] = filter_element(v_int, v, vq_start, vq_end, r1, r2, e1, e2, g)


def update(v_int, v, vq_start, vq_end, tau1, tau2, dt):
    """Advance the two-lag filter over dt for v_q linear from ``vq_start`` to ``vq_end``.

    Parameters
    ----------
    v_int : numpy.ndarray
        Intermediate state v' at the start of the step [m/s].
    v : numpy.ndarray
        Output (induced velocity) v at the start of the step [m/s].
    vq_start, vq_end : numpy.ndarray
        Quasi-steady input at the start and the end of the step [m/s].
    tau1, tau2 : numpy.ndarray
        Time constants [s], held over the step, tau2 != tau1 (tau2 = 0.263 tau1).
    dt : float
        Step [s].

    Returns
    -------
    tuple of numpy.ndarray
        (v', v) at the end of the step, element by element (:func:`filter_element`).
    """
    return _update_ufunc(v_int, v, vq_start, vq_end, tau1, tau2, dt)


def transfer_function(frequency, tau1, tau2):
    """Closed-form transfer v / v_q for a sinusoidal input (paper Figure 2).

    Parameters
    ----------
    frequency : numpy.ndarray
        Frequency [Hz].
    tau1, tau2 : float
        Time constants [s].

    Returns
    -------
    numpy.ndarray
        H(i w) = (1 + 0.6 i w tau1) / ((1 + i w tau1)(1 + i w tau2)), complex.
    """
    jw = 2j * np.pi * np.asarray(frequency)
    return (1 + 0.6 * jw * tau1) / ((1 + jw * tau1) * (1 + jw * tau2))


def frequency_response(frequency, tau1, tau2, steps_per_period=40, periods=None):
    """Simulated v / v_q of :func:`update` for v_q = sin(2 pi f t) (paper Figure 2, simulated).

    The filter is stepped with ``steps_per_period`` steps per period from rest until the
    transient (several tau1) has died out; the last four periods are fitted by least squares
    with a sin + b cos.

    Parameters
    ----------
    frequency : float
        Frequency [Hz] (> 0).
    tau1, tau2 : float
        Time constants [s].
    steps_per_period : int
        Steps per period; the piecewise-linear input then differs from the sine by
        O((2 pi / steps_per_period)^2).
    periods : int, optional
        Periods simulated; default enough for 8 tau1 plus six periods, at least 12.

    Returns
    -------
    complex
        a + i b, which equals H(i w) for an exact filter (v = Re(H) sin + Im(H) cos).
    """
    dt = 1.0 / (frequency * steps_per_period)
    if periods is None:
        periods = int(max(12, 8 * tau1 * frequency + 6))
    n = steps_per_period * periods
    t = dt * np.arange(n + 1)
    vq = np.sin(2 * np.pi * frequency * t)
    v_int, v = np.array(0.0), np.array(0.0)
    out = np.zeros(n + 1)
    for k in range(n):
        v_int, v = update(v_int, v, vq[k], vq[k + 1], tau1, tau2, dt)
        out[k + 1] = v
    tail = slice(n + 1 - 4 * steps_per_period, n + 1)
    w = 2 * np.pi * frequency * t[tail]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([np.sin(w), np.cos(w)]), out[tail], rcond=None)
    return complex(a, b)
