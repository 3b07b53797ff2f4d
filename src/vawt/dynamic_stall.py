"""Dynamic stall models, chosen by name through :data:`MODELS` (PHYSICS 5).

Each model offers the same contract (:class:`StallModel`):

- ``parameters(polars, rows_airfoil, reynolds_nominal, chord)`` -> frozen parameters per row,
- ``update(params, s, flag, memory, alpha, speed, cl_q, cd_q, cm_q, tau, dt)``
  -> (s, flag, memory, C_L, C_D, C_M),
- ``memory``: the number of further state channels per blade element,

over the state arrays that the rotor's state record holds: the separation s (N_r, N_c), an
int8 flag (N_r, N_c) and the model's memory (memory, N_r, N_c), stored by channel; all zero
at the start (attached flow, and for ``beddoes_leishman`` "not started"). The inputs are the
angle of attack, the relative speed and the static coefficients at the end of the step, the
Oye time constant 3.7 c / |V| and the step; the outputs are the coefficients the loads use.

``oye`` is the modified Oye model of the method's author, with the Kirchhoff relation on the lift
only (drag and moment stay static); ``beddoes_leishman`` is the Beddoes-Leishman model in the
González variant of OpenFAST (:mod:`vawt.beddoes_leishman`), dynamic in lift, drag and moment;
``none`` is quasi-steady.

References
----------
K. O. Merz, Rev B report [R], section 2.2, eqs. (2.14)-(2.21); M. O. L. Hansen, Aerodynamics of
Wind Turbines, 2nd ed. (2008), p. 96.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import float64 as _F8
from numba import guvectorize, int8, njit, vectorize

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.beddoes_leishman import (
    MEMORY_SIZE,
    beddoes_leishman_parameters,
    beddoes_leishman_update,
)
from vawt.polars import ALPHA_GRID, Polar, lookup
from vawt.vector_math import exp_element

#: Attached-flow slope search range about alpha_z [rad]: 2 to 10 deg, as the author's code.
_SLOPE_RANGE = (np.radians(2.0), np.radians(10.0))
#: Below this slope [1/rad] a section is treated as having no attached flow (e.g. a cylinder).
_MIN_SLOPE = 1e-3 * 180 / np.pi


@dataclass(frozen=True)
class OyeParameters:
    """Per-row constants of the Oye model, fixed at start-up (R 2.21).

    Parameters
    ----------
    alpha_zero : numpy.ndarray
        Zero-lift angle alpha_z [rad], shape (N_r, 1).
    slope : numpy.ndarray
        Attached-flow slope (dC_L/dalpha)_a above and below alpha_z [1/rad], shape (2, N_r, 1).
    alpha_fs : numpy.ndarray
        Angles of full separation above and below alpha_z [rad], shape (2, N_r, 1) (R 2.18).
    """

    alpha_zero: np.ndarray
    slope: np.ndarray
    alpha_fs: np.ndarray


def _kirchhoff_lift(slope, alpha, alpha_zero, s):
    """C_L = 1/4 (dC_L/da)_a (alpha - alpha_z) (1 + sqrt(1 - |s|))^2 (R 2.14)."""
    return 0.25 * slope * (alpha - alpha_zero) * (1.0 + math.sqrt(1.0 - abs(s))) ** 2


def _quasi_steady_separation(cl_q, alpha, alpha_zero, slope, alpha_fs_pos, alpha_fs_neg):
    """Invert the Kirchhoff relation for s_q in [-1, 1] (R 2.19).

    s_q = sign(alpha - alpha_z) (1 - (2 sqrt(C_Lq / ((dC_L/da)_a (alpha - alpha_z))) - 1)^2),
    with the ratio held in [1/4, 1] (so |s_q| in [0, 1]) and s_q = +-1 beyond alpha_FS.
    """
    if alpha > alpha_fs_pos:
        return 1.0
    if alpha < alpha_fs_neg:
        return -1.0
    d = alpha - alpha_zero
    # cl_q / (slope d) without a division by zero: at d = 0 the ratio is 1 (attached); the
    # 1e-12 changes the ratio by < 1e-10 relative for |d| > 1e-2 rad.
    tiny = 1e-12
    ratio = min(max((cl_q * d + tiny) / (slope * d * d + tiny), 0.25), 1.0)
    s_q = 1.0 - (2.0 * math.sqrt(ratio) - 1.0) ** 2  # (R 2.19)
    return s_q if d > 0.0 else (-s_q if d < 0.0 else 0.0 * s_q)


# One definition of each equation: compiled (numba) for the per-element loops of the rotor, and
# as NumPy ufuncs (any shape, broadcasting) for everything else.
kirchhoff_lift_element = njit(cache=True, error_model="numpy")(_kirchhoff_lift)
quasi_steady_separation_element = njit(cache=True, error_model="numpy")(
    _quasi_steady_separation
)
kirchhoff_lift = vectorize([_F8(_F8, _F8, _F8, _F8)], cache=True)(_kirchhoff_lift)
quasi_steady_separation = vectorize([_F8(_F8, _F8, _F8, _F8, _F8, _F8)], cache=True)(
    _quasi_steady_separation
)


def _row_parameters(polar: Polar, reynolds: float):
    """alpha_z, slopes and alpha_FS of one section at one Reynolds number (R 2.15-2.18)."""
    grid = ALPHA_GRID
    cl = lookup(polar, grid, np.full(grid.shape, reynolds))[0]
    near = np.abs(grid) < np.radians(20.0)
    g, c = grid[near], cl[near]
    crossing = np.flatnonzero((c[:-1] <= 0) & (c[1:] > 0))
    if crossing.size:
        k = crossing[np.argmin(np.abs(g[crossing]))]
        alpha_z = g[k] - c[k] * (g[k + 1] - g[k]) / (c[k + 1] - c[k])
    else:
        alpha_z = 0.0
    slopes, fs = [], []
    for sign in (1.0, -1.0):
        d = sign * (grid - alpha_z)
        band = (d >= _SLOPE_RANGE[0]) & (d <= _SLOPE_RANGE[1])
        slope = max(float(np.max(cl[band] / (grid[band] - alpha_z))), 1e-6)  # (R 2.15)
        slopes.append(slope)
        if slope < _MIN_SLOPE:
            fs.append(alpha_z)  # no attached flow: always fully separated
            continue
        # First angle beyond 10 deg where C_Lq falls to the fully separated Kirchhoff value
        # 1/4 slope (alpha - alpha_z) (R 2.18).
        gap = sign * (0.25 * slope * (grid - alpha_z) - cl)
        side = (d >= np.radians(10.0)) & (d <= np.pi / 2)
        idx = np.flatnonzero(side & (gap >= 0))
        fs.append(grid[idx[0] if sign > 0 else idx[-1]] if idx.size else alpha_z + sign * np.pi / 2)
    return alpha_z, slopes, fs


def oye_parameters(polars, row_airfoil, reynolds_nominal, chord=None) -> OyeParameters:
    """Per-row Oye constants from each row's polar at its nominal Reynolds number (R 2.21).

    Parameters
    ----------
    polars : dict of str to Polar
        The airfoils.
    row_airfoil : tuple of str
        Airfoil name per row.
    reynolds_nominal : numpy.ndarray
        Nominal Reynolds number per row, from V = sqrt((r Omega)^2 + V_inf^2) (R 2.21).
    chord : numpy.ndarray, optional
        Chord per row [m] (not used: the time constant comes with each step).

    Returns
    -------
    OyeParameters
    """
    rows = [
        _row_parameters(polars[a], re) for a, re in zip(row_airfoil, reynolds_nominal, strict=True)
    ]
    alpha_zero = np.array([r[0] for r in rows])[:, None]
    slope = np.array([r[1] for r in rows]).T[:, :, None]
    alpha_fs = np.array([r[2] for r in rows]).T[:, :, None]
    return OyeParameters(alpha_zero=alpha_zero, slope=slope, alpha_fs=alpha_fs)


@njit(cache=True, error_model="numpy", inline="always")
def _lag(s, q0, q1, tau, h):
    """s after h [s] of tau ds/dt + s = s_q with s_q linear from q0 to q1 (R 2.20), exactly.

    s(h) = q1 + (s - q0) e - (tau / h) (q1 - q0) (1 - e), e = exp(-h / tau); for q0 = q1 the
    plain exponential lag.
    """
    if h <= 0.0:
        return s
    e = exp_element(-h / tau)  # arithmetic only: the rotor's loop over the blades vectorizes
    return q1 + (s - q0) * e - (tau / h) * (q1 - q0) * (1.0 - e)


@njit(cache=True, error_model="numpy", inline="always")
def oye_lag_element(s, alpha, cl_q, tau, dt, alpha_zero, slope_pos, slope_neg, fs_pos, fs_neg,
                    s_q_start):
    """The first part of :func:`oye_element`: s_q and the lag of s over the step (R 2.19-2.20).

    Without the sign reversal, whose branches keep a loop scalar: the rotor's kernel runs this
    part over all elements in a vectorized pass and :func:`oye_finish_element` in a second one.

    Returns
    -------
    tuple of float
        (s after the lag, s_q at the end of the step, s_q at the start of the step).
    """
    d = alpha - alpha_zero
    slope = slope_pos if d > 0.0 else slope_neg
    s_q = quasi_steady_separation_element(cl_q, alpha, alpha_zero, slope, fs_pos, fs_neg)
    q0 = s_q if math.isnan(s_q_start) else s_q_start
    return _lag(s, q0, s_q, tau, dt), s_q, q0  # (R 2.20), s_q linear over the step


@njit(cache=True, error_model="numpy", inline="always")
def oye_finish_element(s_start, s, s_q, q0, flag, alpha, cl_q, tau, dt, alpha_zero, slope_pos,
                       slope_neg, fs_pos, fs_neg):
    """The second part of :func:`oye_element`: the sign reversal and the lift (R 2.2.3, 2.14).

    ``s_start`` is s at the start of the step, ``s``, ``s_q`` and ``q0`` are what
    :func:`oye_lag_element` returned.

    Returns
    -------
    tuple
        (s, flag, C_L) at the end of the step.
    """
    d = alpha - alpha_zero
    slope = slope_pos if d > 0.0 else slope_neg
    # (R 2.2.3) sign reversal: flag (= sign of s) while alpha - alpha_z and s have opposite
    # signs; once they agree again the flag clears, and if s got there by crossing zero (the
    # flag is then minus the new sign of s) it jumps to s_q.
    sign_s = 1 if s > 0.0 else (-1 if s < 0.0 else 0)
    relation = (1 if d > 0.0 else (-1 if d < 0.0 else 0)) * sign_s
    if relation > 0:
        if flag == -sign_s:
            # The jump happens where s crossed zero, at the fraction theta of the step (linear
            # between its two ends; at the start if it did not cross in this step), and the
            # lag runs on from s_q there: jumping at the end of the step would misplace every
            # jump by up to dt, a first-order error.
            theta = s_start / (s_start - s) if s_start * s < 0.0 else 0.0
            q_theta = q0 + theta * (s_q - q0)
            s = _lag(q_theta, q_theta, s_q, tau, (1.0 - theta) * dt)
        flag = 0
    elif relation < 0:
        flag = sign_s
    if flag != 0 or abs(alpha) > 0.5 * np.pi or cl_q * alpha < 0.0:
        return s, flag, cl_q  # deep stall, a reversal, or lift against alpha: quasi-steady
    if alpha <= fs_pos and alpha >= fs_neg:
        return s, flag, kirchhoff_lift_element(slope, alpha, alpha_zero, s)  # (R 2.14)
    return s, flag, cl_q * (1.0 + math.sqrt(1.0 - abs(s))) ** 2  # beyond alpha_FS: boost


@njit(cache=True, error_model="numpy", inline="always")
def oye_element(s, flag, alpha, cl_q, tau, dt, alpha_zero, slope_pos, slope_neg, fs_pos, fs_neg,
                s_q_start):
    """One blade element of :func:`oye_advance` (R 2.2); the per-row constants unpacked.

    ``s_q_start`` is s_q at the start of the step (NaN: unknown, s_q held at its end value).
    :func:`oye_lag_element`, then :func:`oye_finish_element`.

    Returns
    -------
    tuple
        (s, flag, C_L, s_q) at the end of the step.
    """
    s_lag, s_q, q0 = oye_lag_element(s, alpha, cl_q, tau, dt, alpha_zero, slope_pos, slope_neg,
                                     fs_pos, fs_neg, s_q_start)
    s_end, flag, cl = oye_finish_element(s, s_lag, s_q, q0, flag, alpha, cl_q, tau, dt,
                                         alpha_zero, slope_pos, slope_neg, fs_pos, fs_neg)
    return s_end, flag, cl, s_q


@guvectorize(
    [(_F8, int8, _F8, _F8, _F8, _F8, _F8, _F8, _F8, _F8, _F8, _F8, _F8[:], int8[:], _F8[:],
      _F8[:])],
    "(),(),(),(),(),(),(),(),(),(),(),()->(),(),(),()",
    cache=True,
)
def _oye_ufunc(s, flag, alpha, cl_q, tau, dt, az, slope_pos, slope_neg, fs_pos, fs_neg, q0,
               s_out, flag_out, cl_out, q_out):
    s_out[0], flag_out[0], cl_out[0], q_out[0] = oye_element(
        s, flag, alpha, cl_q, tau, dt, az, slope_pos, slope_neg, fs_pos, fs_neg, q0
    )


def oye_advance(p: OyeParameters, s, flag, s_q_start, alpha, cl_q, tau, dt):
    """:func:`oye_update` with s_q linear over the step from ``s_q_start``; also returns s_q.

    Parameters
    ----------
    p : OyeParameters
    s, flag : numpy.ndarray
        As :func:`oye_update`.
    s_q_start : numpy.ndarray
        s_q at the start of the step (the s_q this function returned for the last step) [-];
        NaN where unknown (then s_q is held at its end value).
    alpha, cl_q, tau, dt
        As :func:`oye_update`.

    Returns
    -------
    tuple of numpy.ndarray
        (s, flag, C_L, s_q) at the end of the step.

    Notes
    -----
    Second order in dt for smooth input (the lag is exact for s_q linear over the step, and a
    jump of the sign reversal is placed where s crosses zero); with s_q held at its end value
    (:func:`oye_update`) s leads by about dt / 2, an error of first order.
    """
    return _oye_ufunc(
        s, flag, alpha, cl_q, tau, dt, p.alpha_zero, p.slope[0], p.slope[1], p.alpha_fs[0],
        p.alpha_fs[1], s_q_start,
    )


def oye_update(p: OyeParameters, s, flag, alpha, cl_q, tau, dt):
    """Advance the modified Oye model over dt and return the dynamic lift (R 2.2).

    Parameters
    ----------
    p : OyeParameters
        Per-row constants.
    s : numpy.ndarray
        Separation parameter at the start of the step [-], in [-1, 1].
    flag : numpy.ndarray
        Sign-reversal flag (int8): 0 normal; -1 / +1 while alpha and s have opposite signs.
    alpha : numpy.ndarray
        Angle of attack at the end of the step [rad].
    cl_q : numpy.ndarray
        Quasi-steady lift coefficient at ``alpha`` [-].
    tau : numpy.ndarray
        Time constant 3.7 c / |V| [s].
    dt : float
        Step [s].

    Returns
    -------
    tuple of numpy.ndarray
        (s, flag, C_L) at the end of the step.

    Notes
    -----
    The lag is integrated exactly for s_q held at its end value over the step (R 2.20)
    (:func:`oye_advance` takes s_q linear over the step). Sign reversal
    (R 2.2.3): while alpha and s have opposite signs the lift follows the quasi-steady curve;
    when s has crossed zero it jumps to s_q and the lag resumes. The flag decided in this step
    selects the lift of this step (the author's code uses the previous step's flag), which keeps
    the lift continuous through the switches: a reversal starts near alpha_z, where both curves
    give C_L = 0, and the jump to s_q lands on the Kirchhoff curve through C_Lq. Element by
    element, :func:`oye_element` (compiled), broadcast over all blades and elements.
    """
    return oye_advance(p, s, flag, np.nan, alpha, cl_q, tau, dt)[:3]


def _oye_contract(p, s, flag, memory, alpha, speed, cl_q, cd_q, cm_q, tau, dt):
    """:func:`oye_update` in the :data:`MODELS` contract: dynamic lift, static drag and moment."""
    s, flag, cl = oye_update(p, s, flag, alpha, cl_q, tau, dt)
    return s, flag, memory, cl, cd_q, cm_q


def none_parameters(polars, row_airfoil, reynolds_nominal, chord=None):
    """Quasi-steady model: no parameters."""
    return None


def none_update(p, s, flag, memory, alpha, speed, cl_q, cd_q, cm_q, tau, dt):
    """Quasi-steady coefficients; the state stays zero."""
    return s, flag, memory, cl_q, cd_q, cm_q


def none_advance(p, s, flag, s_q_start, alpha, cl_q, tau, dt):
    """Quasi-steady lift; the state stays zero (and so does s_q)."""
    return s, flag, cl_q, s


@dataclass(frozen=True)
class StallModel:
    """A dynamic-stall model: parameters at start-up, an update per step (module docs).

    Parameters
    ----------
    parameters, update : callable
        As the module documentation describes.
    memory : int
        Further state channels per blade element (the first axis of the memory array).
    advance : callable, optional
        The lift update with the model's quasi-steady input at the start of the step,
        ``advance(params, s, flag, s_q_start, alpha, cl_q, tau, dt) -> (s, flag, C_L, s_q)``,
        which the rotor uses for a step of second order (drag and moment quasi-steady); without
        it the rotor calls ``update``.
    """

    parameters: object
    update: object
    memory: int = 0
    advance: object = None


#: Dynamic-stall models by name.
MODELS = {
    "oye": StallModel(oye_parameters, _oye_contract, advance=oye_advance),
    "beddoes_leishman": StallModel(
        beddoes_leishman_parameters, beddoes_leishman_update, MEMORY_SIZE
    ),
    "none": StallModel(none_parameters, none_update, advance=none_advance),
}
