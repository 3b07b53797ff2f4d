"""The wind the rotor sees as a whole, and whether a turbulence box covers the rotor and the run.

* :func:`rotor_mean_wind_speed`: the X component of the incoming wind averaged over the rotor's
  frontal (projected) area, the one number that says how strong the wind over the rotor is at an
  instant of a turbulent run (the ``rotor_mean_wind_speed`` output of the rotor FMU);
* :func:`box_coverage`: what a turbulence box leaves uncovered (time, height, width), with the
  amounts, for the warnings and errors of the rotor FMU.

The surface elements sampled for the mean are those that see the incoming wind V0 itself (the
upwind half, PHYSICS 10): each is weighted by its frontal area A_e |n_x|, so that the weights add
up to the projected area of the discretised rotor times sin(dpsi/2)/(dpsi/2), the midpoint rule
of the integral of |cos psi| over the upwind half.

References
----------
K. O. Merz, A Method for Analysis of VAWT Aerodynamic Loads under Turbulent Wind and Platform
Motion, Energy Procedia 24 (2012) 44-51, section 5.1 (frozen Mann turbulence sampled at the
upwind surface elements).
"""

from __future__ import annotations

import numpy as np

from vawt.wind import incoming_surface


def surface_frontal_weights(surface, sampled) -> np.ndarray:
    """Frontal area A_e |n_x| [m2] of the surface elements in the columns ``sampled`` (those
    that see V0 itself), shape (N_r, n_sampled)."""
    normal_x = surface.basis[2, 0][:, sampled]  # n = Z_s, its X component
    return surface.area * np.abs(normal_x)


def frontal_weights(model) -> np.ndarray:
    """Frontal area A_e |n_x| [m2] of every surface element that samples V0, shape
    (N_r, n_sampled), in the order of ``model.sampled_centroid``."""
    return surface_frontal_weights(model.surface, model.sampled)


def rotor_mean_wind_speed(model, time, wind_speed, surge_position=0.0) -> float:
    """Frontal-area mean of the incoming wind's X component over the rotor [m/s].

    The rotor step returns the same number for its own samples
    (``RotorOutputs.rotor_mean_wind_speed``); this samples the box anew, for use outside a step.

    Parameters
    ----------
    model : vawt.rotor.RotorModel
    time : float
        Simulation time [s].
    wind_speed : float
        Mean wind speed [m/s] (the rotor input).
    surge_position : float
        Platform surge [m]: shifts the sampling points downwind in the box.

    Returns
    -------
    float
        sum(w_e V0_x,e) / sum(w_e) over the sampled elements, w_e = A_e |n_x,e| (module
        docstring); the wind in the ground frame (the platform's surge velocity is not taken off).
        Exactly ``wind_speed`` without a turbulence box. The box is sampled and summed by
        :func:`vawt.wind.incoming_surface`, as the rotor step does it (the same number, bit for
        bit).
    """
    if model.field is None:
        return float(wind_speed)
    scratch = np.empty((3, model.rows, model.columns))
    return incoming_surface(model.field, model.sampled_centroid, model.sampled,
                            model.frontal_weights, time, wind_speed, surge_position,
                            model.rotor_center_height, scratch)


def box_coverage(box, model, duration=None):
    """What ``box`` leaves uncovered of the rotor and the run.

    Parameters
    ----------
    box : vawt.turbulence.TurbulenceBox
    model : vawt.rotor.RotorModel
        Its sampled surface elements and rotor-centre height give the heights and lateral
        positions sampled.
    duration : float, optional
        Simulated time [s] of the run; None if unknown.

    Returns
    -------
    problems : list of str
        Sampled points outside the box (the run cannot start), each with the amount.
    notes : list of str
        A box that repeats within the run, with the amount (``vawt wind generate`` already says
        when a box reaches below the ground, which costs memory only).
    """
    name = box.source or "the turbulence box"
    points = model.sampled_centroid
    z = points[2] + model.rotor_center_height
    y = points[1]
    (y_lo, y_hi), (z_lo, z_hi) = box.y_range, box.z_range
    problems, notes = [], []
    for label, lo, hi, box_lo, box_hi, unit_lo, unit_hi in (
        ("height", z.min(), z.max(), z_lo, z_hi, "below the box bottom", "above the box top"),
        ("lateral position", y.min(), y.max(), y_lo, y_hi, "beyond its -y side",
         "beyond its +y side"),
    ):
        if lo < box_lo:
            problems.append(f"{name}: the rotor samples {label} {lo:.1f} m, {box_lo - lo:.1f} m "
                            f"{unit_lo} ({box_lo:.1f} m)")
        if hi > box_hi:
            problems.append(f"{name}: the rotor samples {label} {hi:.1f} m, {hi - box_hi:.1f} m "
                            f"{unit_hi} ({box_hi:.1f} m)")
    if duration is not None and np.isfinite(box.period) and duration > box.period:
        notes.append(f"{name} repeats after {box.period:.4g} s ({box.length:.4g} m at "
                     f"{box.mean_wind_speed:g} m/s); the run lasts {duration:g} s, "
                     f"{duration - box.period:.4g} s longer: the rotor sees the same wind again")
    return problems, notes
