"""Dynamic stall models, chosen by name through :data:`MODELS` (PHYSICS 5).

Each model offers the same contract:

- ``parameters(polars, rows_airfoil, reynolds_nominal)`` -> frozen parameters per row,
- ``update(params, s, flag, alpha, cl_q, tau, dt)`` -> (s, flag, C_L),

over the state arrays (separation s, sign-reversal flag) that the rotor's state record holds
(attached flow, s = 0 and flag 0, at the start).

``oye`` is the modified Oye model of the method's author, with the Kirchhoff relation on the lift
only; ``none`` is quasi-steady. A Beddoes-Leishman type model (Hansen, Gaunaa & Madsen,
Riso-R-1354, 2004) can be added to :data:`MODELS` with the same contract.

References
----------
K. O. Merz, Rev B report [R], section 2.2, eqs. (2.14)-(2.21); M. O. L. Hansen, Aerodynamics of
Wind Turbines, 2nd ed. (2008), p. 96.
"""

from dataclasses import dataclass

import numpy as np

from vawt.polars import ALPHA_GRID, Polar, lookup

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


def kirchhoff_lift(slope, alpha, alpha_zero, s):
    """C_L = 1/4 (dC_L/da)_a (alpha - alpha_z) (1 + sqrt(1 - |s|))^2 (R 2.14)."""
    return 0.25 * slope * (alpha - alpha_zero) * (1.0 + np.sqrt(1.0 - np.abs(s))) ** 2


def quasi_steady_separation(cl_q, alpha, alpha_zero, slope, alpha_fs_pos, alpha_fs_neg):
    """Invert the Kirchhoff relation for s_q in [-1, 1] (R 2.19).

    s_q = sign(alpha - alpha_z) (1 - (2 sqrt(C_Lq / ((dC_L/da)_a (alpha - alpha_z))) - 1)^2),
    with the ratio held in [1/4, 1] (so |s_q| in [0, 1]) and s_q = +-1 beyond alpha_FS.
    """
    d = alpha - alpha_zero
    # cl_q / (slope d) without a division by zero: at d = 0 the ratio is 1 (attached); the
    # 1e-12 changes the ratio by < 1e-10 relative for |d| > 1e-2 rad.
    tiny = 1e-12
    ratio = np.minimum(np.maximum((cl_q * d + tiny) / (slope * d * d + tiny), 0.25), 1.0)
    s_q = np.sign(d) * (1.0 - (2.0 * np.sqrt(ratio) - 1.0) ** 2)  # (R 2.19)
    s_q = np.where(alpha > alpha_fs_pos, 1.0, s_q)
    return np.where(alpha < alpha_fs_neg, -1.0, s_q)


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


def oye_parameters(polars, row_airfoil, reynolds_nominal) -> OyeParameters:
    """Per-row Oye constants from each row's polar at its nominal Reynolds number (R 2.21).

    Parameters
    ----------
    polars : dict of str to Polar
        The airfoils.
    row_airfoil : tuple of str
        Airfoil name per row.
    reynolds_nominal : numpy.ndarray
        Nominal Reynolds number per row, from V = sqrt((r Omega)^2 + V_inf^2) (R 2.21).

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
    The lag is integrated exactly for s_q held over the step (R 2.20). Sign reversal
    (R 2.2.3): while alpha and s have opposite signs the lift follows the quasi-steady curve;
    when s has crossed zero it jumps to s_q and the lag resumes. The flag decided in this step
    selects the lift of this step (the author's code uses the previous step's flag), which keeps
    the lift continuous through the switches: a reversal starts near alpha_z, where both curves
    give C_L = 0, and the jump to s_q lands on the Kirchhoff curve through C_Lq.
    """
    d = alpha - p.alpha_zero
    above = d > 0
    slope = np.where(above, p.slope[0], p.slope[1])
    s_q = quasi_steady_separation(cl_q, alpha, p.alpha_zero, slope, p.alpha_fs[0], p.alpha_fs[1])
    s = s_q + (s - s_q) * np.exp(-dt / tau)  # (R 2.20)
    # (R 2.2.3) sign reversal: flag (= sign of s) while alpha - alpha_z and s have opposite
    # signs; once they agree again the flag clears, and if s got there by crossing zero (the
    # flag is then minus the new sign of s) it jumps to s_q.
    sign_s = np.sign(s)
    relation = np.sign(d) * sign_s
    agree = relation > 0
    rounded = agree & (flag == -sign_s)
    flag = np.where(relation < 0, sign_s, np.where(agree, 0.0, flag)).astype(np.int8)
    s = np.where(rounded, s_q, s)
    inside = (alpha <= p.alpha_fs[0]) & (alpha >= p.alpha_fs[1])
    boost = (1.0 + np.sqrt(1.0 - np.abs(s))) ** 2
    cl = np.where(inside, 0.25 * slope * d, cl_q) * boost  # (R 2.14); beyond alpha_FS: C_Lq boost
    deep = (np.abs(alpha) > 0.5 * np.pi) | (cl_q * alpha < 0) | (flag != 0)
    return s, flag, np.where(deep, cl_q, cl)


def none_parameters(polars, row_airfoil, reynolds_nominal):
    """Quasi-steady model: no parameters."""
    return None


def none_update(p, s, flag, alpha, cl_q, tau, dt):
    """Quasi-steady lift; the state stays zero."""
    return s, flag, cl_q


@dataclass(frozen=True)
class StallModel:
    """A dynamic-stall model: parameters at start-up, an update per step."""

    parameters: object
    update: object


#: Dynamic-stall models by name.
MODELS = {
    "oye": StallModel(oye_parameters, oye_update),
    "none": StallModel(none_parameters, none_update),
}
