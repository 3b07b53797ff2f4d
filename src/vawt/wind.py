"""The one place where the incoming wind velocity at a point and time is obtained.

Uniform inflow along +X when no field is given; with a turbulence box the fluctuations are
sampled from it by frozen-turbulence advection (PHYSICS 10, :mod:`vawt.turbulence`) and the
time-varying ``wind_speed`` is added to the X component.
"""

import numpy as np

from vawt.turbulence import sample_columns, sample_stacked


def incoming_velocity(field, points, time, wind_speed, surge_position, center_height):
    """Incoming wind velocity at points of the rotor frame.

    Parameters
    ----------
    field : vawt.turbulence.TurbulenceBox or None
        Turbulence box, or None for uniform inflow.
    points : numpy.ndarray
        Points in the rotor frame [m], shape (3, ...): X downwind, Y lateral, Z up from the
        rotor centre.
    time : float
        Simulation time [s].
    wind_speed : float
        Mean wind speed at the rotor [m/s], added to the X component.
    surge_position : float
        Platform surge [m]: the rotor frame origin sits this far downwind of its rest position.
    center_height : float
        Rotor centre height above ground [m].

    Returns
    -------
    numpy.ndarray
        Velocity (V_x, V_y, V_z) [m/s], same shape as ``points``.
    """
    if field is None:
        out = np.zeros(points.shape)
        out[0] = wind_speed
        return out
    out = sample_stacked(
        field, points[0] + surge_position, points[1], points[2] + center_height, time
    )
    out[0] += wind_speed
    return out


def incoming_surface(field, points, columns, weights, time, wind_speed, surge_position,
                     center_height, out):
    """:func:`incoming_velocity` at the rotor's sampled surface elements with a turbulence box,
    written into their columns, and the weighted mean of its X component.

    Parameters
    ----------
    field : vawt.turbulence.TurbulenceBox
    points : numpy.ndarray
        Element centroids in the rotor frame [m], (3, N_r, n), C-contiguous.
    columns : numpy.ndarray
        (n,) surface columns of the points.
    weights : numpy.ndarray
        (N_r, n) weights adding up to 1 (:func:`vawt.rotor_wind.frontal_weights`, normalised).
    time, wind_speed, surge_position, center_height : float
        As :func:`incoming_velocity`.
    out : numpy.ndarray
        (3, N_r, N_c) [m/s]: the columns ``columns`` are written.

    Returns
    -------
    float
        sum(w V_x) [m/s] over the points, summed row by row in the order of ``points``. The
        velocities are those of :func:`incoming_velocity`, bit for bit.

    Raises
    ------
    InputError
        As :func:`incoming_velocity`, for points outside the box.
    """
    mean = sample_columns(field, points, surge_position, center_height, time, wind_speed,
                          columns, weights, out)
    if mean is None:  # outside the box, or not finite: the checked path (raises for the former)
        sampled = incoming_velocity(field, points, time, wind_speed, surge_position,
                                    center_height)
        out[:, :, columns] = sampled
        mean = float(np.ravel(sampled[0]) @ np.ravel(weights))
    return mean
