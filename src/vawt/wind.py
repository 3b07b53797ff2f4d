"""The one place where the incoming wind velocity at a point and time is obtained.

Uniform inflow along +X when no field is given; with a turbulence box the fluctuations are
sampled from it by frozen-turbulence advection (PHYSICS 10, :mod:`vawt.turbulence`) and the
time-varying ``wind_speed`` is added to the X component.
"""

import numpy as np

from vawt.turbulence import sample_stacked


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
