"""Constants of the Beddoes-Leishman model per blade row (:mod:`vawt.beddoes_leishman`).

From the airfoil file where it has them (the AeroDyn v15 UA block, the CACTUS Leishman-Beddoes
fields, both in :attr:`vawt.polars.Polar.unsteady`), else the OpenFAST defaults
(:data:`DEFAULTS`), else derived from the static polar by the rule of OpenFAST's AirfoilInfo
(:func:`derived_parameters`); fixed at start-up at each row's nominal Reynolds number.

References
----------
OpenFAST, modules/aerodyn/src/AirfoilInfo.f90 (ReadAFfile defaults, CalculateUACoeffs),
Apache-2.0 (read, not copied); R. Damiani and G. Hayman, The Unsteady Aerodynamics Module for
FAST 8, NREL/TP-5000-66347 (2019).
"""

import math
from dataclasses import dataclass

import numpy as np

from vawt.errors import InputError
from vawt.polars import ALPHA_GRID, lookup

#: Speed of sound [m/s] for the Mach number M = |V| / a (ISA sea level, the value of the
#: OpenFAST UA driver case ua_redfreq).
SPEED_OF_SOUND = 340.29
#: Names of the per-row parameters, in the column order of :attr:`BeddoesLeishmanParameters.values`.
PARAMETER_NAMES = (
    "alpha0", "C_nalpha", "T_f0", "T_V0", "T_p", "T_VL", "b1", "b2", "b5", "A1", "A2", "A5",
    "Cn1", "Cn2", "St_sh", "Cd0", "Cm0", "x_cp_bar", "UACutout", "UACutout_delta", "filtCutOff",
    "chord", "speed_of_sound",
)
(_ALPHA0, _CNA, _TF0, _TV0, _TP, _TVL, _B1, _B2, _B5, _A1, _A2, _A5, _CN1, _CN2, _STSH, _CD0,
 _CM0, _XCP, _CUT, _CUTD, _FILT, _CHORD, _SOUND) = range(len(PARAMETER_NAMES))
# Derived columns after the named ones (reciprocals and products, so that the per-element
# step needs few divisions).
(_INV_C, _INV_SOUND, _INV_TP, _INV_TF0, _INV_TV0, _INV_TVL, _INV_STSH, _INV_CNA, _AB,
 _A5B5) = range(len(PARAMETER_NAMES), len(PARAMETER_NAMES) + 10)
_N_VALUES = len(PARAMETER_NAMES) + 10

#: Defaults of the parameters a file may leave out (OpenFAST AirfoilInfo defaults, angles in
#: rad); alpha0, C_nalpha, Cn1, Cn2, Cd0 and Cm0 are derived from the polar instead
#: (:func:`derived_parameters`).
DEFAULTS = {
    "T_f0": 3.0, "T_V0": 6.0, "T_p": 1.7, "T_VL": 11.0, "b1": 0.14, "b2": 0.53, "b5": 5.0,
    "A1": 0.3, "A2": 0.7, "A5": 1.0, "St_sh": 0.19, "x_cp_bar": 0.2,
    "UACutout": math.radians(45.0), "UACutout_delta": math.radians(5.0), "filtCutOff": 0.5,
}
#: Fewest table points within the attached range for deriving alpha0 and C_nalpha.
MIN_ATTACHED_POINTS = 4


@dataclass(frozen=True)
class BeddoesLeishmanParameters:
    """Per-row constants of the Beddoes-Leishman model, fixed at start-up (as R 2.21 for Oye).

    Parameters
    ----------
    values : numpy.ndarray
        Shape (N_r, len(PARAMETER_NAMES) + 10): the constants named by :data:`PARAMETER_NAMES`
        (angles [rad], time constants in semi-chords [-], chord [m], speed of sound [m/s]),
        then reciprocals and products of them used by the step.
    tables : numpy.ndarray
        Static (C_L, C_D, C_M) of each row's section at its nominal Reynolds number on
        :data:`vawt.polars.ALPHA_GRID`, shape (N_r, n_alpha, 3).
    """

    values: np.ndarray
    tables: np.ndarray

    def value(self, name):
        """One constant for every row, shape (N_r,)."""
        return self.values[:, PARAMETER_NAMES.index(name)]


# --------------------------------------------------------------------------- parameters


def _attached_range(alpha, cn, start):
    """Indices bounding the linear part of C_n about ``start`` (AirfoilInfo alphaUpper/Lower).

    Walking away from the angle of least drag, the range ends where the slope of C_n falls
    below 0.9 of the largest slope met so far (the threshold of CalculateUACoeffs).
    """
    slope = np.diff(cn) / np.diff(alpha)
    hi = start
    best = slope[min(start, slope.size - 1)]
    while hi < slope.size - 1:
        if slope[hi] > best:
            best = slope[hi]
        elif slope[hi] < 0.9 * best:
            break
        hi += 1
    lo = start
    best = slope[max(start - 1, 0)]
    while lo > 0:
        if slope[lo - 1] > best:
            best = slope[lo - 1]
        elif slope[lo - 1] < 0.9 * best:
            break
        lo -= 1
    return lo, hi


def _attached_line(a, cn, i0, source, where):
    """C_nalpha and alpha0: the least-squares line through C_n on the attached range."""
    lo, hi = _attached_range(a, cn, i0)
    margin = 0.2 * (a[hi] - a[lo])
    inner = (a >= a[lo] + margin - 1e-12) & (a <= a[hi] - margin + 1e-12)
    if inner.sum() < 2:
        inner = np.zeros(a.shape, bool)
        inner[lo:hi + 1] = True
    if hi - lo < MIN_ATTACHED_POINTS - 1:
        raise InputError(
            source, where,
            f"the beddoes_leishman model needs a UA block (alpha0, C_nalpha), or at least "
            f"{MIN_ATTACHED_POINTS} table points on the linear part of the normal-force curve "
            f"to derive them; the table has {hi - lo + 1}",
        )
    slope, intercept = np.polyfit(a[inner], cn[inner], 1)
    if not slope > 0:
        raise InputError(source, where, "the beddoes_leishman model needs a rising normal-force "
                         f"curve about zero lift; the fitted slope is {slope:.3g} per rad")
    return float(slope), float(-intercept / slope), lo, hi


def derived_parameters(alpha, cl, cd, cm, source, where, given=None):
    """The constants a file leaves out, from the static polar (documented rule).

    The rule of OpenFAST's AirfoilInfo (CalculateUACoeffs), on the table's own points within
    |alpha| <= 20 deg: Cd0 is the least drag; C_n = C_L cos(alpha) + (C_D - Cd0) sin(alpha);
    the attached range runs from the angle of least drag up and down until the slope of C_n
    falls below 0.9 of the largest slope so far; C_nalpha and alpha0 are the least-squares
    line through C_n on the inner 60 % of that range; Cn1 (Cn2) is C_n where the Kirchhoff
    separation point (2 sqrt(C_n / (C_nalpha (alpha - alpha0))) - 1)^2 first falls to 0.7
    above (below) the range; Cm0 = C_M(alpha0). Values in ``given`` are kept and used.

    Parameters
    ----------
    alpha, cl, cd, cm : numpy.ndarray
        One table as read [rad], [-].
    source, where : str
        File and table, for the error message.
    given : dict, optional
        Constants the file gives (None values count as missing).

    Returns
    -------
    dict
        alpha0, C_nalpha, Cn1, Cn2, Cd0, Cm0 (angles in rad).
    """
    out = {k: v for k, v in (given or {}).items() if v is not None}
    near = np.abs(alpha) <= np.radians(20.0)
    if near.sum() < MIN_ATTACHED_POINTS:
        raise InputError(
            source, where,
            f"the beddoes_leishman model needs a UA block, or at least {MIN_ATTACHED_POINTS} "
            f"table points within +-20 deg to derive its constants; the table has "
            f"{int(near.sum())}",
        )
    a, l, d, m = alpha[near], cl[near], cd[near], cm[near]
    i0 = int(np.argmin(d))
    out.setdefault("Cd0", float(d[i0]))
    cn = l * np.cos(a) + (d - out["Cd0"]) * np.sin(a)
    lo, hi = 0, a.size - 1
    if "alpha0" not in out or "C_nalpha" not in out:
        slope, alpha0, lo, hi = _attached_line(a, cn, i0, source, where)
        out.setdefault("C_nalpha", slope)
        out.setdefault("alpha0", alpha0)
    elif "Cn1" not in out or "Cn2" not in out:
        lo, hi = _attached_range(a, cn, i0)
    out.setdefault("Cm0", float(np.interp(out["alpha0"], a, m)))
    if "Cn1" not in out or "Cn2" not in out:
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.clip(cn / (out["C_nalpha"] * (a - out["alpha0"])), 0.0, None)
        f = np.minimum((2.0 * np.sqrt(ratio) - 1.0) ** 2, 1.0)
        for name, idx in (("Cn1", np.arange(hi, a.size)), ("Cn2", np.arange(lo, -1, -1))):
            below = idx[f[idx] <= 0.7]
            k = below[0] if below.size else idx[-1]
            out.setdefault(name, float(cn[k]))
    return out


def _table_parameters(polar, k):
    """The UA constants of table k of a polar: the file's, completed by the rule and defaults."""
    given = dict(polar.unsteady[k] or {}) if polar.unsteady else {}
    alpha, cl, cd, cm = polar.table_points[k]
    where = f"table {k + 1} (Re {polar.table_reynolds[k]:.3g})"
    out = derived_parameters(alpha, cl, cd, cm, polar.source, where, given)
    for n, v in DEFAULTS.items():
        if out.get(n) is None:
            out[n] = v
    return out


def beddoes_leishman_parameters(polars, row_airfoil, reynolds_nominal, chord=None,
                                speed_of_sound=SPEED_OF_SOUND) -> BeddoesLeishmanParameters:
    """Per-row B-L constants from each row's polar at its nominal Reynolds number.

    The UA block (AeroDyn v15 files) or the Leishman-Beddoes fields (CACTUS files) of the
    tables give the constants where they hold them; the others take the OpenFAST defaults
    (:data:`DEFAULTS`) or follow from the static polar (:func:`derived_parameters`). Between
    tables the constants and the static coefficients are interpolated linearly in the
    Reynolds number (clamped to the tables), like the coefficients themselves.

    Parameters
    ----------
    polars : dict of str to Polar
        The airfoils.
    row_airfoil : tuple of str
        Airfoil name per row.
    reynolds_nominal : numpy.ndarray
        Nominal Reynolds number per row [-].
    chord : numpy.ndarray
        Chord per row [m].
    speed_of_sound : float
        a [m/s] for the Mach number.

    Returns
    -------
    BeddoesLeishmanParameters

    Raises
    ------
    InputError
        A polar without a moment column, or without a UA block and with too few points to
        derive the constants.
    """
    if chord is None:
        raise InputError("beddoes_leishman", "chord", "the model needs the chord of each row")
    if not speed_of_sound > 0:
        raise InputError("beddoes_leishman", "speed_of_sound", f"must be > 0, got {speed_of_sound}")
    chord = np.broadcast_to(np.asarray(chord, dtype=float), (len(row_airfoil),))
    cache = {}
    values = np.empty((len(row_airfoil), _N_VALUES))
    tables = np.empty((len(row_airfoil), ALPHA_GRID.size, 3))
    for i, (name, re) in enumerate(zip(row_airfoil, reynolds_nominal, strict=True)):
        polar = polars[name]
        if not getattr(polar, "has_moment", True):
            raise InputError(
                polar.source, "tables",
                "the beddoes_leishman model needs a pitching-moment (Cm) column; the file has "
                "alpha, Cl and Cd only",
            )
        n_tab = len(polar.table_points)
        re_tab = np.asarray(polar.table_reynolds, dtype=float)
        # the one or two tables that bracket re (clamped), as for the coefficients
        hi = int(np.clip(np.searchsorted(re_tab, re), 0, n_tab - 1))
        used = sorted({max(hi - 1, 0), hi})
        for k in used:
            if (name, k) not in cache:
                cache[name, k] = _table_parameters(polar, k)
        for j, n in enumerate(PARAMETER_NAMES[:_CHORD]):
            values[i, j] = np.interp(re, re_tab[used], [cache[name, k][n] for k in used])
        values[i, _CHORD] = chord[i]
        values[i, _SOUND] = speed_of_sound
        v = values[i]
        v[_INV_C], v[_INV_SOUND] = 1.0 / v[_CHORD], 1.0 / v[_SOUND]
        v[_INV_TP], v[_INV_TF0], v[_INV_TV0] = 1.0 / v[_TP], 1.0 / v[_TF0], 1.0 / v[_TV0]
        v[_INV_TVL], v[_INV_STSH] = 1.0 / v[_TVL], 1.0 / v[_STSH]
        v[_INV_CNA] = 1.0 / v[_CNA] if v[_CNA] > 0 else np.inf  # refused below
        v[_AB], v[_A5B5] = v[_A1] * v[_B1] + v[_A2] * v[_B2], v[_A5] * v[_B5]
        tables[i] = lookup(polar, ALPHA_GRID, np.full(ALPHA_GRID.shape, re)).T
    if np.any(values[:, _CNA] <= 0):
        bad = int(np.argmax(values[:, _CNA] <= 0))
        raise InputError(polars[row_airfoil[bad]].source, "C_nalpha",
                         f"must be > 0 for the beddoes_leishman model, got {values[bad, _CNA]}")
    return BeddoesLeishmanParameters(values=values, tables=tables)
