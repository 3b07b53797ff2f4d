"""Turbulent inflow: a frozen turbulence box and its sampling on the moving rotor.

A :class:`TurbulenceBox` holds the velocity fluctuations ``u, v, w`` [m/s] on a regular grid of
``nx * ny * nz`` points and the mean wind speed that advects it. :func:`sample` returns the
fluctuations at any array of ground-frame points and times by Taylor's frozen-turbulence hypothesis
and trilinear interpolation, wrapping periodically along the wind.

Orientation (the one HAWC2, FAST/InflowWind and TurbSim's time axis share)
--------------------------------------------------------------------------
* index ``i`` (along the wind) is the order of arrival: plane ``i`` reaches the rotor axis
  (``x = 0``) at ``t = i dx / U``. Plane 0 arrives first, as when HAWC2 reads a Mann box or
  InflowWind reads a TurbSim ``.bts`` file (time step ``i`` is ``t = i dt``). At ``t = 0`` plane
  ``i`` lies at ``x = -i dx``: the stored index runs *upwind*. A point at downwind position ``x``
  at time ``t`` sees box coordinate ``s = (U t - x) / dx``, taken modulo ``nx``, which is the
  value that was at ``x - U t`` at ``t = 0``.
* index ``j`` runs along ``+y`` (to the left looking downwind), from ``y0`` in steps ``dy``.
* index ``k`` runs up, from height ``z0`` above ground in steps ``dz``.
* ``u`` is along ``+x`` (downwind), ``v`` along ``+y``, ``w`` up.

File reading and writing live in :mod:`vawt.io.boxes`; generation in :mod:`vawt.mann`.

References
----------
G. I. Taylor, "The spectrum of turbulence", Proc. R. Soc. Lond. A 164 (1938) 476-490.
J. Mann, "Wind field simulation", Probabilistic Engineering Mechanics 13 (1998) 269-282.
T. J. Larsen, A. M. Hansen, "How 2 HAWC2, the user's manual", Risoe-R-1597, DTU Wind Energy
(turbulence box input: ``begin mann``, boxes read with increasing x).
A. S. Wise, E. E. Bachynski, "Wake meandering effects on floating wind turbines", Wind Energy 23
(2020) 1266-1285, appendix: orientation of Mann boxes in HAWC2, FAST and other aeroelastic codes.
B. J. Jonkman, "TurbSim User's Guide: Version 1.50", NREL/TP-500-46198 (2009), ``.bts`` format.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.errors import InputError

#: relative tolerance, in grid cells, for points on the lateral/vertical faces of the box:
#: coordinates computed in floating point may miss the face by a few ulps.
_EDGE_TOLERANCE_CELLS = 1e-9
#: |x - U t| / dx beyond which cell indices would overflow: treated as invalid input
_X_LIMIT_CELLS = 2.0**52


@dataclass(frozen=True, eq=False)
class TurbulenceBox:
    """Velocity fluctuations on a regular grid, advected by the mean wind (frozen turbulence).

    Parameters
    ----------
    u, v, w : numpy.ndarray
        Fluctuations [m/s] along +x (downwind), +y (left looking downwind) and +z (up), each of
        shape ``(nx, ny, nz)``; float32 or float64 (other types are converted to float64).
        Index ``i`` is the order of arrival at the rotor (module docstring).
    dx, dy, dz : float
        Grid spacings [m] along the wind, laterally and vertically.
    mean_wind_speed : float
        Advection speed U [m/s] of the frozen field (the mean wind the box was made for).
    y0 : float
        Lateral ground-frame coordinate [m] of grid index ``(., 0, .)``.
    z0 : float
        Height above ground [m] of grid index ``(., ., 0)``.
    source : str, optional
        Name of the file the box came from, used in error messages.

    Notes
    -----
    The components are copied once, at construction, into one read-only array of shape
    ``(nx + 1, ny, nz, 2, 3)``: for every grid point the three components at ``k`` and at
    ``k + 1``, with the last x-plane repeating the first (the periodic wrap). :func:`sample` then
    fetches the eight corners of a cell with four row look-ups. This costs twice the memory of
    the three components (50 MB for the 600 s, 1024 x 32 x 64 float32 box). ``u``, ``v`` and
    ``w`` are read-only views into it.
    """

    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    dx: float
    dy: float
    dz: float
    mean_wind_speed: float
    y0: float
    z0: float
    source: str = ""
    _rows: np.ndarray = field(init=False, repr=False)
    _consts: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        name = self.source or "<in-memory box>"
        arrays = [np.asarray(a) for a in (self.u, self.v, self.w)]
        shape = arrays[0].shape
        if len(shape) != 3 or any(a.shape != shape for a in arrays):
            raise InputError(
                name, "u, v, w",
                f"must be 3-D arrays of one shape (nx, ny, nz); got {[a.shape for a in arrays]}",
            )
        nx, ny, nz = shape
        if nx < 1 or ny < 2 or nz < 2:
            raise InputError(name, "shape", f"need nx >= 1, ny >= 2, nz >= 2; got {shape}")
        for key in ("dx", "dy", "dz"):
            value = float(getattr(self, key))
            if not (np.isfinite(value) and value > 0.0):
                raise InputError(name, key, f"{value} m, must be finite and > 0")
            object.__setattr__(self, key, value)
        for key in ("mean_wind_speed", "y0", "z0"):
            value = float(getattr(self, key))
            if not np.isfinite(value):
                raise InputError(name, key, f"{value}, must be finite")
            object.__setattr__(self, key, value)
        if self.mean_wind_speed < 0.0:
            raise InputError(
                name, "mean_wind_speed", f"{self.mean_wind_speed} m/s, must be >= 0"
            )
        for c, a in enumerate(arrays):
            if not np.isfinite(a).all():
                i, j, k = np.argwhere(~np.isfinite(a))[0]
                raise InputError(
                    name, f"component {'uvw'[c]}",
                    f"holds {int(np.sum(~np.isfinite(a)))} "
                    f"non-finite values, the first at index ({i}, {j}, {k})"
                )
        dtype = np.result_type(*arrays)
        if dtype not in (np.float32, np.float64):
            dtype = np.dtype(np.float64)
        packed = np.empty((nx + 1, ny, nz, 2, 3), dtype=dtype)
        for c, a in enumerate(arrays):
            packed[:nx, :, :, 0, c] = a
        packed[nx, :, :, 0] = packed[0, :, :, 0]  # periodic wrap along the wind
        packed[:, :, :-1, 1] = packed[:, :, 1:, 0]  # the point above, k + 1
        packed[:, :, -1, 1] = packed[:, :, -1, 0]  # never weighted: the top cell is nz - 2
        packed.flags.writeable = False
        object.__setattr__(self, "_rows", packed.reshape(-1, 6))
        for c, key in enumerate("uvw"):
            object.__setattr__(self, key, packed[:nx, :, :, 0, c])
        # sample(): index coordinate f = p * scale + offset for p = (x - U t, y, z)
        scale = np.array([-1.0 / self.dx, 1.0 / self.dy, 1.0 / self.dz])
        offset = np.array([0.0, -self.y0 / self.dy, -self.z0 / self.dz])
        object.__setattr__(self, "_consts", (scale, offset))

    @property
    def shape(self) -> tuple[int, int, int]:
        """Grid size ``(nx, ny, nz)``."""
        return self.u.shape

    @property
    def length(self) -> float:
        """Periodic length of the box along the wind, ``nx * dx`` [m]."""
        return self.shape[0] * self.dx

    @property
    def period(self) -> float:
        """Time [s] after which the frozen field repeats at a fixed point, ``length / U``."""
        return self.length / self.mean_wind_speed if self.mean_wind_speed > 0 else np.inf

    @property
    def y_range(self) -> tuple[float, float]:
        """Lateral extent ``(y0, y0 + (ny - 1) dy)`` [m] of the grid."""
        return self.y0, self.y0 + (self.shape[1] - 1) * self.dy

    @property
    def z_range(self) -> tuple[float, float]:
        """Height range ``(z0, z0 + (nz - 1) dz)`` [m] of the grid."""
        return self.z0, self.z0 + (self.shape[2] - 1) * self.dz


def uniform_box(nx, ny, nz, dx, dy, dz, mean_wind_speed, y0, z0) -> TurbulenceBox:
    """Build a box of zero fluctuations: sampling it anywhere inside returns exactly zero.

    Parameters
    ----------
    nx, ny, nz : int
        Grid size (``ny, nz >= 2``).
    dx, dy, dz : float
        Grid spacings [m].
    mean_wind_speed : float
        Advection speed [m/s].
    y0, z0 : float
        Lateral coordinate and height [m] of grid index ``(., 0, 0)``.

    Returns
    -------
    TurbulenceBox
        All-zero float32 components, ``source = "uniform_box"``.
    """
    zeros = np.zeros((int(nx), int(ny), int(nz)), dtype=np.float32)
    return TurbulenceBox(zeros, zeros, zeros, dx, dy, dz, mean_wind_speed, y0, z0, "uniform_box")


def _outside(box: TurbulenceBox, p: np.ndarray) -> InputError:
    """The error for points beside, above or below the box, or non-finite coordinates."""
    name = box.source or "<in-memory box>"
    parts = []
    labels = ("downwind position x - U t", "lateral position y", "height z")
    ranges = (None, box.y_range, box.z_range)
    for label, row, limits in zip(labels, p, ranges, strict=True):
        bad = ~np.isfinite(row)
        if bad.any():
            parts.append(f"{int(bad.sum())} non-finite values of {label}")
            continue
        if limits is None:
            if np.abs(row).max() >= _X_LIMIT_CELLS * box.dx:
                parts.append(f"{label} up to {np.abs(row).max():.6g} m is out of any range")
            continue
        lo, hi = limits
        tol = _EDGE_TOLERANCE_CELLS * (box.dy if label.startswith("lateral") else box.dz)
        if row.min() < lo - tol or row.max() > hi + tol:
            parts.append(
                f"{label} from {row.min():.6g} to {row.max():.6g} m is outside the box's "
                f"{lo:.6g} to {hi:.6g} m"
            )
    return InputError(
        f"turbulence box {name}", "sampling points", "; ".join(parts) + " (no extrapolation)"
    )


@njit(cache=True, error_model="numpy", inline="always")
def _inside(shape, fx, fy, fz):
    """Whether index coordinates (s, j, k) lie within the box (s: any finite cell index)."""
    nx, ny, nz = shape
    tol = _EDGE_TOLERANCE_CELLS
    return (
        -_X_LIMIT_CELLS < fx < _X_LIMIT_CELLS
        and -tol <= fy <= ny - 1 + tol
        and -tol <= fz <= nz - 1 + tol
    )


@njit(cache=True, error_model="numpy", inline="always")
def _cell(shape, fx, fy, fz):
    """The packed row of the cell's first corner and the weights (ws, wy, wz) at index
    coordinates (s, j, k) inside the box (:func:`_inside`): periodic along the wind, held to
    the last cell laterally and vertically, so that points on the top faces (and within
    rounding of them) use it."""
    nx, ny, nz = shape
    cs = math.floor(fx)
    cy = min(max(math.floor(fy), 0.0), ny - 2.0)
    cz = min(max(math.floor(fz), 0.0), nz - 2.0)
    base = (int(cs) % nx) * (ny * nz) + int(cy) * nz + int(cz)
    return base, fx - cs, fy - cy, fz - cz  # weights (1 - w, w): exact grid values at 0, 1


@njit(cache=True, error_model="numpy", inline="always")
def _interpolate(rows, shape, cell, c):
    """Component ``c`` [m/s] of the trilinear interpolation in ``cell`` (:func:`_cell`)."""
    base, ws, wy, wz = cell
    nz = shape[2]
    plane = shape[1] * nz
    # one axis at a time: z, y, x
    v00 = rows[base, c] * (1.0 - wz) + rows[base, 3 + c] * wz
    v01 = rows[base + nz, c] * (1.0 - wz) + rows[base + nz, 3 + c] * wz
    v10 = rows[base + plane, c] * (1.0 - wz) + rows[base + plane, 3 + c] * wz
    v11 = rows[base + plane + nz, c] * (1.0 - wz) + rows[base + plane + nz, 3 + c] * wz
    w0 = v00 * (1.0 - wy) + v01 * wy
    w1 = v10 * (1.0 - wy) + v11 * wy
    return w0 * (1.0 - ws) + w1 * ws


@njit(cache=True, error_model="numpy")
def _trilinear(rows, shape, scale, offset, x, y, z, out):
    """Trilinear interpolation at ground-frame points into ``out`` (3, n) [m/s]; False if any
    point lies outside the box or is not finite (``out`` is then incomplete).

    ``rows`` is the packed box of :class:`TurbulenceBox` (one row per grid point holding the
    point and the one above it, three components each); ``x`` is already ``x - U t``. The
    index coordinates are f = p * scale + offset. Compiled (numba): as NumPy array operations
    the gathers, weights and range checks cost about 40 us per rotor step.
    """
    for p in range(x.size):
        fx = x[p] * scale[0] + offset[0]  # index coordinates (s, j, k)   (frozen turbulence)
        fy = y[p] * scale[1] + offset[1]
        fz = z[p] * scale[2] + offset[2]
        if not _inside(shape, fx, fy, fz):
            return False
        cell = _cell(shape, fx, fy, fz)
        for c in range(3):
            out[c, p] = _interpolate(rows, shape, cell, c)
    return True


@njit(cache=True, error_model="numpy")
def _trilinear_columns(rows, shape, scale, offset, points, x_shift, z_shift, advected,
                       wind_speed, columns, weights, out):
    """The incoming wind at the rotor's sampled surface elements, written into their columns.

    ``points`` (3, N_r, n) are the element centroids in the rotor frame [m]; ``x_shift`` and
    ``z_shift`` [m] take them into the box's frame (surge, rotor-centre height), ``advected`` is
    U t [m]; ``columns`` (n,) are the surface columns the points belong to and ``weights``
    (N_r, n) their frontal-area weights adding up to 1. Writes the fluctuations, with
    ``wind_speed`` [m/s] added to the x component, into ``out[:, r, columns[j]]``
    (3, N_r, N_c) and returns the weighted mean of that x component [m/s], or NaN if a point
    lies outside the box or is not finite (``out`` is then incomplete). The same arithmetic as
    :func:`vawt.wind.incoming_velocity` through :func:`sample_stacked`, in one pass instead of
    that, the scatter into the columns and the mean as NumPy calls (about 20 us per 20 x 36
    rotor step).
    """
    mean = 0.0
    for r in range(points.shape[1]):
        for j in range(points.shape[2]):
            fx = ((points[0, r, j] + x_shift) - advected) * scale[0] + offset[0]  # (s, j, k)
            fy = points[1, r, j] * scale[1] + offset[1]
            fz = (points[2, r, j] + z_shift) * scale[2] + offset[2]
            if not _inside(shape, fx, fy, fz):
                return np.nan
            k, cell = columns[j], _cell(shape, fx, fy, fz)
            out[0, r, k] = _interpolate(rows, shape, cell, 0) + wind_speed
            out[1, r, k] = _interpolate(rows, shape, cell, 1)
            out[2, r, k] = _interpolate(rows, shape, cell, 2)
            mean += weights[r, j] * out[0, r, k]
    return mean


def sample_columns(box: TurbulenceBox, points, x_shift, z_shift, time, wind_speed, columns,
                   weights, out):
    """The incoming wind (fluctuations plus ``wind_speed`` along x) at rotor-frame points,
    written into the surface columns they belong to, and its weighted mean along x.

    Parameters
    ----------
    box : TurbulenceBox
    points : numpy.ndarray
        Points [m] in the rotor frame, (3, N_r, n), float64, C-contiguous.
    x_shift, z_shift : float
        Added to x (the platform's surge) and z (the rotor-centre height) [m].
    time : float
        Time [s] (the box is advected by ``box.mean_wind_speed * time``).
    wind_speed : float
        Mean wind speed [m/s], added to the x component.
    columns : numpy.ndarray
        (n,) integer surface columns of the points.
    weights : numpy.ndarray
        (N_r, n) weights of the mean, adding up to 1.
    out : numpy.ndarray
        (3, N_r, N_c) float64: ``out[:, r, columns[j]]`` is written, the other columns not.

    Returns
    -------
    float or None
        sum(w V_x) [m/s]; None if a point lies outside the box or a value is not finite, for
        the caller to take the checked path (:func:`sample_stacked`, whose error names the box
        and the range). The values are those of :func:`sample_stacked` with ``wind_speed``
        added, bit for bit.
    """
    scale, offset = box._consts
    mean = _trilinear_columns(
        box._rows, box.shape, scale, offset, points, float(x_shift), float(z_shift),
        box.mean_wind_speed * time, float(wind_speed), columns, weights, out,
    )
    return None if math.isnan(mean) else mean


def sample_stacked(box: TurbulenceBox, x, y, z, time):
    """:func:`sample` with the result stacked: (u, v, w) on a first axis of length 3."""
    xa = np.asarray(x, dtype=np.float64) - np.multiply(box.mean_wind_speed, time)
    ya = np.asarray(y, dtype=np.float64)
    za = np.asarray(z, dtype=np.float64)
    if not (xa.shape == ya.shape == za.shape):
        xa, ya, za = np.broadcast_arrays(xa, ya, za)
    shape = xa.shape
    uvw = np.empty((3,) + shape)
    xf, yf, zf = (np.ascontiguousarray(a).reshape(-1) for a in (xa, ya, za))
    scale, offset = box._consts
    if not _trilinear(box._rows, box.shape, scale, offset, xf, yf, zf, uvw.reshape(3, -1)):
        raise _outside(box, np.array((xf, yf, zf)))
    return uvw


def sample(box: TurbulenceBox, x, y, z, time):
    """Velocity fluctuations at ground-frame points, by frozen-turbulence advection.

    A point at downwind position ``x`` at time ``t`` sees what was at ``x - U t`` at ``t = 0``;
    in box index coordinates ``s = (U t - x) / dx`` taken modulo ``nx`` (plane 0 reaches
    ``x = 0`` at ``t = 0``; see the module docstring). Trilinear interpolation between the eight
    surrounding grid points, periodic along the wind, bounded laterally and vertically, in
    float64 whatever the box's precision; grid values are returned exactly at grid points.

    Parameters
    ----------
    box : TurbulenceBox
        The field.
    x : array_like
        Downwind position [m] relative to the rotor axis at rest (rotor-frame x plus
        ``surge_position``).
    y : array_like
        Lateral position [m], +y to the left looking downwind (the box's ``y0`` frame).
    z : array_like
        Height above ground [m].
    time : array_like
        Time [s]. ``x, y, z, time`` broadcast against each other.

    Returns
    -------
    u, v, w : numpy.ndarray
        Fluctuations [m/s] (float64) of the broadcast shape.

    Raises
    ------
    InputError
        If any point lies beside (y), above or below (z) the grid, or any coordinate is not
        finite; the message names the box's file and the offending range.

    References
    ----------
    G. I. Taylor (1938); HAWC2 user's manual (Mann box advected with the mean wind, read with
    increasing x).
    """
    uvw = sample_stacked(box, x, y, z, time)
    return uvw[0], uvw[1], uvw[2]

