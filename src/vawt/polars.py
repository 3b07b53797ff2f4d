"""Airfoil polars: deep-stall extension and interpolation in angle of attack and Reynolds number.

Pure functions over frozen data. Reading the table files is in :mod:`vawt.io.airfoils`.

All tables of one airfoil are resampled onto one uniform angle-of-attack grid from -pi to pi
with a step of 0.1 deg, so that the per-step look-up is an index computation instead of a search.
Where a table's breakpoints are multiples of 0.1 deg (the NACA tables and the author's library)
the resampling reproduces the piecewise-linear table exactly; elsewhere (Sandia 0018/50, whose
breakpoints sit at e.g. -175.08 deg) it moves a corner by at most 0.05 deg.

References
----------
K. O. Merz, "A Blade Element Momentum Method for Dynamic Analysis of Vertical Axis Wind
Turbines - Rev B", NTNU (2011), eqs. (2.7)-(2.13) [R].
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.errors import InputError
from vawt.reynolds_blend import breakpoint_tables

#: Angle-of-attack grid step of the resampled tables [rad] (0.1 deg).
ALPHA_STEP = np.pi / 1800.0
ALPHA_GRID = np.linspace(-np.pi, np.pi, 3601)


@dataclass(frozen=True)
class AirfoilTable:
    """One polar at one Reynolds number, as read from a file.

    Parameters
    ----------
    reynolds : float
        Reynolds number [-].
    alpha : numpy.ndarray
        Angle of attack [rad], strictly increasing.
    cl, cd, cm : numpy.ndarray
        Lift, drag and quarter-chord moment coefficients [-].
    unsteady : dict or None
        Dynamic-stall constants the file gives for this table (the AeroDyn v15 UA block, the
        CACTUS Leishman-Beddoes fields), SI units, keyed by the AeroDyn names (``alpha0``,
        ``C_nalpha``, ``Cn1``, ...); a value None means "the model's default". None: none given.
    """

    reynolds: float
    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    unsteady: dict | None = None


@dataclass(frozen=True)
class DeepStallExtension:
    """Parameters of the deep-stall extension of a table that stops short of +-180 deg.

    Parameters
    ----------
    tail_angle : tuple of float
        Wedge angles of the tail [rad] used on the (positive, negative) alpha side (R 2.12).
    nose_angle : tuple of float
        Wedge angles of the nose [rad] on the (positive, negative) alpha side (R 2.12).
    nose_radius : float
        Nose radius over chord [-] (R 2.12).
    node_step : float
        0 (default): the formulas are evaluated at every angle of the grid. > 0: they are
        evaluated at nodes every ``node_step`` [rad] counted from -180 and +180 deg, as the
        author's code tabulates the extension when it reads its library (5 deg, VAWT-BEM
        ``readCoefficientLibrary``: from -180 deg up to the last node more than 5 deg below the
        table, and from the first node at or above the table's end up to +180 deg), and the
        polar is linear between those nodes and the table's ends.
    """

    tail_angle: tuple[float, float]
    nose_angle: tuple[float, float]
    nose_radius: float
    node_step: float = 0.0


@dataclass(frozen=True)
class Polar:
    """All tables of one airfoil on a common angle-of-attack grid.

    Parameters
    ----------
    name : str
        Airfoil name as the turbine file refers to it.
    source : str
        File the tables came from (for messages).
    reynolds : numpy.ndarray
        Reynolds numbers of the tables [-], strictly increasing, shape (n_re,).
    coefficients : numpy.ndarray
        (C_L, C_D, C_M) on :data:`ALPHA_GRID`, shape (n_re, n_alpha, 3).
    unsteady : tuple of (dict or None)
        :attr:`AirfoilTable.unsteady` of each table as read (one per table read, in order).
    table_points : tuple of tuple
        (alpha [rad], C_L, C_D, C_M) of each table as read, for models that derive their
        constants from the table's own points.
    has_moment : bool
        False when the file has no moment column (C_M is then stored as 0).
    table_reynolds : tuple of float
        Reynolds number of each table as read [-]. :attr:`reynolds` is the look-up grid: these
        (a single table doubled), and with ``reynolds_interpolation = "breakpoints"``
        intermediate Reynolds numbers too (:func:`build_polar`).
    """

    name: str
    source: str
    reynolds: np.ndarray
    coefficients: np.ndarray
    unsteady: tuple = ()
    table_points: tuple = ()
    has_moment: bool = True
    table_reynolds: tuple = ()


def blade_aspect_ratio(element_lengths, chord) -> float:
    """Aspect ratio of one blade for C_D,max: its length squared over its planform area (R 2.7).

    AR = (sum L_i)^2 / sum(c_i L_i), the blade's own span (along the blade) squared over its
    area, as the author's code computes it (VAWT-BEM ``ar = Lblade**2/ab``). The report writes
    (R_o - R_i)^2 in the numerator, which for a troposkien blade is a tenth of this and for a
    straight blade is zero; the flat-plate drag of a blade depends on its own span, not on its
    radial extent.

    Parameters
    ----------
    element_lengths, chord : numpy.ndarray
        Element lengths L_i [m] and chords c_i [m] of one blade.

    Returns
    -------
    float
        AR [-] (> 0 for elements of positive length and chord).

    References
    ----------
    K. O. Merz, Rev B report (2011), eq. (2.7); VAWT-BEM (SINTEF-Energy-Wind), VAWTAero.f95.
    """
    lengths = np.asarray(element_lengths, dtype=float)
    area = float(np.sum(np.asarray(chord, dtype=float) * lengths))
    return float(np.sum(lengths)) ** 2 / area  # (R 2.7), L_blade^2 / sum(c L)


def max_drag_coefficient(aspect_ratio: float) -> float:
    """Drag coefficient of a flat plate normal to the flow (R 2.7).

    Parameters
    ----------
    aspect_ratio : float
        Blade aspect ratio L_blade^2 / sum(c L) [-] (:func:`blade_aspect_ratio`).

    Returns
    -------
    float
        C_D,max = 2 - 0.82 (1 - exp(-17/AR)) [-].
    """
    return 2.0 - 0.82 * (1.0 - np.exp(-17.0 / aspect_ratio))  # (R 2.7)


def deep_stall(alpha, alpha_s, cl_s, cd_s, cd_max, tail, nose, nose_radius):
    """Deep-stall coefficients beyond the last table point (R 2.8-2.13).

    Parameters
    ----------
    alpha : numpy.ndarray
        Angles of attack [rad] in (-pi, pi].
    alpha_s, cl_s, cd_s : float
        Angle [rad], lift and drag coefficients of the table end point that is matched.
    cd_max : float
        Flat-plate drag coefficient [-], :func:`max_drag_coefficient`.
    tail, nose : float
        Wedge angles of tail and nose [rad] (Lindenburg's moment model).
    nose_radius : float
        Nose radius over chord [-].

    Returns
    -------
    tuple of numpy.ndarray
        (C_L, C_D, C_M). Beyond +-90 deg the plain flat-plate terms apply, as in the author's
        code; the matching term vanishes there (it would be singular at +-180 deg).
    """
    a = np.asarray(alpha, dtype=float)
    sa, ca = np.sin(a), np.cos(a)
    sas, cas = np.sin(alpha_s), np.cos(alpha_s)
    inner = np.abs(a) <= 0.5 * np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        match_l = (cl_s - cd_max * sas * cas) * sas / cas**2 * ca**2 / sa  # (R 2.8)
    cl = 0.5 * cd_max * np.sin(2 * a) + np.where(inner, match_l, 0.0)  # (R 2.8)
    cd = cd_max * sa**2 + np.where(inner, (cd_s - cd_max * sas**2) / cas * ca, 0.0)  # (R 2.9)
    cn = cl * ca + cd * sa
    x_cp = 0.5 - 0.35 * (  # (R 2.12) Lindenburg
        tail * (0.2 + 0.08 * tail)
        + (0.3 - nose * (0.2 + 0.08 * nose)) * (1.0 - 1.8 * np.sqrt(nose_radius))
        - 0.3
    )
    cm = -cn * (x_cp - 0.16 * (1.0 - 2.0 * np.abs(a) / np.pi) - 0.25)  # (R 2.13)
    return cl, cd, cm


def resample_table(table: AirfoilTable, cd_max: float, extension: DeepStallExtension | None):
    """Put one table on :data:`ALPHA_GRID`, extending it to +-180 deg if it stops short.

    Parameters
    ----------
    table : AirfoilTable
        The table as read.
    cd_max : float
        Flat-plate drag coefficient for the extension [-].
    extension : DeepStallExtension or None
        Extension parameters; None for a table that already spans -180..180 deg.

    Returns
    -------
    numpy.ndarray
        (C_L, C_D, C_M) on the grid, shape (n_alpha, 3). Inside the table: linear interpolation
        of the table; outside: :func:`deep_stall` matched to the end point on that side, which
        makes the extended polar continuous there.
    """
    grid = ALPHA_GRID
    out = np.empty((grid.size, 3))
    for j, values in enumerate((table.cl, table.cd, table.cm)):
        out[:, j] = np.interp(grid, table.alpha, values)
    if extension is None:
        return out
    if extension.node_step > 0.0:
        return _tabulated_extension(table, cd_max, extension)
    lo, hi = grid < table.alpha[0], grid > table.alpha[-1]
    for mask, end, side in ((hi, -1, 0), (lo, 0, 1)):
        if mask.any():
            cl, cd, cm = deep_stall(
                grid[mask],
                table.alpha[end],
                table.cl[end],
                table.cd[end],
                cd_max,
                extension.tail_angle[side],
                extension.nose_angle[side],
                extension.nose_radius,
            )
            out[mask] = np.column_stack([cl, cd, cm])
    return out


def _tabulated_extension(table: AirfoilTable, cd_max: float, extension: DeepStallExtension):
    """:func:`resample_table` with the extension evaluated at nodes ``node_step`` apart."""
    alpha, values = _tabulated_nodes(table, cd_max, extension)
    out = np.empty((ALPHA_GRID.size, 3))
    for j in range(3):
        out[:, j] = np.interp(ALPHA_GRID, alpha, values[:, j])
    return out


def _tabulated_nodes(table: AirfoilTable, cd_max: float, extension: DeepStallExtension):
    """The table's points with the extension's nodes ``node_step`` apart on both sides.

    The author's node placement (VAWT-BEM ``readCoefficientLibrary``, in degrees with step
    h): N_low = int((180 + alpha_1) / h) - 1 nodes -180, -180 + h, ... and
    N_high = int((180 - alpha_n) / h) nodes ..., 180 - h, 180.

    Returns
    -------
    tuple of numpy.ndarray
        Angles of attack [rad], shape (n,), and (C_L, C_D, C_M) there, shape (n, 3).
    """
    h = np.degrees(extension.node_step)
    first, last = np.degrees(table.alpha[0]), np.degrees(table.alpha[-1])
    n_low = max(int((180.0 + first) / h) - 1, 0)
    n_high = max(int((180.0 - last) / h), 0)
    low = np.radians(-180.0 + h * np.arange(n_low))
    high = np.radians(180.0 - h * np.arange(n_high)[::-1])
    parts_alpha, parts_value = [], []
    for nodes, end, side in ((low, 0, 1), (high, -1, 0)):
        cl, cd, cm = deep_stall(
            nodes,
            table.alpha[end],
            table.cl[end],
            table.cd[end],
            cd_max,
            extension.tail_angle[side],
            extension.nose_angle[side],
            extension.nose_radius,
        )
        parts_alpha.append(nodes)
        parts_value.append(np.column_stack([cl, cd, cm]).reshape(-1, 3))
    alpha = np.concatenate([parts_alpha[0], table.alpha, parts_alpha[1]])
    values = np.vstack(
        [parts_value[0], np.column_stack([table.cl, table.cd, table.cm]), parts_value[1]]
    )
    return alpha, values


#: How the tables of neighbouring Reynolds numbers are combined (:func:`build_polar`).
REYNOLDS_INTERPOLATIONS = ("grid", "breakpoints")


def build_polar(name, source, tables, aspect_ratio, extension=None, has_moment=True,
                reynolds_interpolation="grid") -> Polar:
    """Assemble the tables of one airfoil into a :class:`Polar`.

    Parameters
    ----------
    name, source : str
        Airfoil name and file (for messages).
    tables : list of AirfoilTable
        Tables in increasing Reynolds number.
    aspect_ratio : float
        Blade aspect ratio for C_D,max (R 2.7) [-].
    extension : DeepStallExtension or None
        Deep-stall extension parameters, or None when the tables span -180..180 deg.
    has_moment : bool
        Whether the file has a moment column.
    reynolds_interpolation : {"grid", "breakpoints"}
        Between two tables: ``"grid"`` (default), linear in Re at the same angle of attack,
        i.e. bilinear on the tables resampled to :data:`ALPHA_GRID`; ``"breakpoints"``, the
        author's scheme (:func:`vawt.reynolds_blend.breakpoint_blend`), tabulated at
        intermediate Reynolds numbers (:func:`vawt.reynolds_blend.breakpoint_tables`) so that
        the look-up stays :func:`lookup_element`. The two agree where the tables share their
        breakpoints.

    Returns
    -------
    Polar
    """
    if reynolds_interpolation not in REYNOLDS_INTERPOLATIONS:
        raise InputError(source, "reynolds_interpolation", f"must be one of "
                         f"{REYNOLDS_INTERPOLATIONS}, got {reynolds_interpolation!r}")
    cd_max = max_drag_coefficient(aspect_ratio)
    reynolds = np.array([t.reynolds for t in tables], dtype=float)
    if reynolds_interpolation == "breakpoints" and reynolds.size > 1:
        nodes = [table_nodes(t, cd_max, extension) for t in tables]
        grid_reynolds, coeffs = breakpoint_tables(nodes, reynolds, ALPHA_GRID)
    else:
        grid_reynolds = reynolds
        coeffs = np.stack([resample_table(t, cd_max, extension) for t in tables])
    if reynolds.size == 1:
        # A single table: duplicate it so that the Reynolds interpolation has a bracket.
        grid_reynolds = np.array([reynolds[0], reynolds[0] * (1 + 1e-9)])
        coeffs = np.concatenate([coeffs, coeffs])
    return Polar(
        name=name, source=source, reynolds=grid_reynolds, coefficients=coeffs,
        unsteady=tuple(t.unsteady for t in tables),
        table_points=tuple((t.alpha, t.cl, t.cd, t.cm) for t in tables),
        has_moment=bool(has_moment), table_reynolds=tuple(float(r) for r in reynolds),
    )


def table_nodes(table: AirfoilTable, cd_max: float, extension: DeepStallExtension | None):
    """Breakpoints of one table over -180..180 deg, extended as :func:`resample_table` does.

    The table's own points; outside them the extension's nodes (every ``node_step``, the
    author's tabulation) or, for an extension evaluated on the grid, the points of
    :data:`ALPHA_GRID` beyond the table.

    Returns
    -------
    tuple of numpy.ndarray
        Angles of attack [rad], increasing, shape (n,), and (C_L, C_D, C_M), shape (n, 3).
    """
    if extension is not None and extension.node_step > 0.0:
        return _tabulated_nodes(table, cd_max, extension)
    on_grid = resample_table(table, cd_max, extension)
    lo, hi = ALPHA_GRID < table.alpha[0], ALPHA_GRID > table.alpha[-1]
    alpha = np.concatenate([ALPHA_GRID[lo], table.alpha, ALPHA_GRID[hi]])
    own = np.column_stack([table.cl, table.cd, table.cm])
    return alpha, np.vstack([on_grid[lo], own, on_grid[hi]])


@njit(cache=True, inline="always")
def lookup_element(coefficients, reynolds_grid, n_re, alpha, reynolds):
    """(C_L, C_D, C_M) of one section at one angle of attack and Reynolds number.

    Bilinear on :data:`ALPHA_GRID` and the Reynolds numbers of the tables; Reynolds numbers
    outside the tables use the nearest table (clamped). Compiled (numba) so that the rotor's
    per-element kernel calls it inline; :func:`lookup` is its array form.

    Parameters
    ----------
    coefficients : numpy.ndarray
        (C_L, C_D, C_M) on the grid, shape (>= n_re, n_alpha, 3) (:attr:`Polar.coefficients`).
    reynolds_grid : numpy.ndarray
        Reynolds numbers of the tables, strictly increasing in the first ``n_re`` entries.
    n_re : int
        Number of tables (>= 2; :func:`build_polar` duplicates a single table).
    alpha : float
        Angle of attack [rad] in [-pi, pi].
    reynolds : float
        Reynolds number [-].

    Returns
    -------
    tuple of float
        (C_L, C_D, C_M). A NaN input gives NaN coefficients (never an index out of range).
    """
    n_alpha = coefficients.shape[1]
    fa = (alpha + np.pi) * (1.0 / ALPHA_STEP)
    # The index is held inside the table (NaN -> 0); the weight keeps fa, so NaN propagates.
    ia = int(min(fa, n_alpha - 2.0)) if fa > 0.0 else 0
    wa = fa - ia
    # Bracket: the last table below ``reynolds``, held to [0, n_re - 2] (clamping; NaN -> 0).
    # Bisection, not a linear scan: the "breakpoints" tables of a library hold tens of Reynolds
    # numbers (53 for the NACA 0012 library), and this runs once per element and step.
    ir = 0
    top = n_re - 2
    while ir < top:
        mid = (ir + top + 1) >> 1
        if reynolds_grid[mid] < reynolds:
            ir = mid
        else:
            top = mid - 1
    re0 = reynolds_grid[ir]
    wr = min(max((reynolds - re0) / (reynolds_grid[ir + 1] - re0), 0.0), 1.0)
    c0, c1 = coefficients[ir], coefficients[ir + 1]
    lo_l = c0[ia, 0] + wa * (c0[ia + 1, 0] - c0[ia, 0])
    lo_d = c0[ia, 1] + wa * (c0[ia + 1, 1] - c0[ia, 1])
    lo_m = c0[ia, 2] + wa * (c0[ia + 1, 2] - c0[ia, 2])
    hi_l = c1[ia, 0] + wa * (c1[ia + 1, 0] - c1[ia, 0])
    hi_d = c1[ia, 1] + wa * (c1[ia + 1, 1] - c1[ia, 1])
    hi_m = c1[ia, 2] + wa * (c1[ia + 1, 2] - c1[ia, 2])
    return lo_l + wr * (hi_l - lo_l), lo_d + wr * (hi_d - lo_d), lo_m + wr * (hi_m - lo_m)


@njit(cache=True)
def _lookup_flat(coefficients, reynolds_grid, alpha, reynolds, out):
    n_re = reynolds_grid.size
    for k in range(alpha.size):
        out[0, k], out[1, k], out[2, k] = lookup_element(
            coefficients, reynolds_grid, n_re, alpha[k], reynolds[k]
        )


def lookup(polar: Polar, alpha, reynolds):
    """Coefficients at angles of attack and Reynolds numbers, bilinear, Re clamped to the tables.

    Parameters
    ----------
    polar : Polar
        The airfoil.
    alpha : numpy.ndarray
        Angle of attack [rad] in [-pi, pi].
    reynolds : numpy.ndarray
        Reynolds number [-], broadcastable to ``alpha``; values outside the tables use the
        nearest table (clamped).

    Returns
    -------
    numpy.ndarray
        (C_L, C_D, C_M) stacked on a new first axis, shape ``(3,) + alpha.shape``
        (:func:`lookup_element` at every point).
    """
    a, r = np.broadcast_arrays(np.asarray(alpha, dtype=float), np.asarray(reynolds, dtype=float))
    out = np.empty((3, a.size))
    _lookup_flat(polar.coefficients, polar.reynolds, a.ravel(), r.ravel(), out)
    return out.reshape((3,) + a.shape)
