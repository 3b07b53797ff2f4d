"""Steady performance: the rotor at constant speed in uniform wind until its loads settle.

Means are taken over whole revolutions; a run stops when two consecutive revolution means of
thrust and torque agree within a relative tolerance (or after a maximum number of revolutions).
"""

from dataclasses import dataclass

import numpy as np

from vawt.rotor import LOAD_NAMES, RotorModel, initial_state, step_loads

#: Where thrust and torque sit in what :func:`vawt.rotor.step_loads` returns.
_THRUST, _TORQUE = LOAD_NAMES.index("thrust"), LOAD_NAMES.index("aero_torque")

#: Columns of the performance table, in order (SI units).
COLUMNS = ("wind_speed", "rotor_speed", "tsr", "thrust", "aero_torque", "aero_power", "cp", "ct")


@dataclass(frozen=True)
class SteadyPoint:
    """Revolution-mean loads at one operating point.

    Parameters
    ----------
    wind_speed, rotor_speed : float
        [m/s], [rad/s].
    tsr : float
        Tip-speed ratio Omega R / V [-].
    thrust, aero_torque, aero_power : float
        Means over the last revolution [N], [N m], [W].
    cp, ct : float
        Power and thrust coefficients on the projected area [-].
    revolutions : int
        Revolutions simulated.
    converged : bool
        Whether the settling criterion was met.
    """

    wind_speed: float
    rotor_speed: float
    tsr: float
    thrust: float
    aero_torque: float
    aero_power: float
    cp: float
    ct: float
    revolutions: int
    converged: bool

    def row(self):
        """Values in the order of :data:`COLUMNS`."""
        return [getattr(self, name) for name in COLUMNS]


def projected_area(model: RotorModel) -> float:
    """Projected area A = sum 2 r |dz| of the swept surface [m2] (paper footnote 5)."""
    t = model.turbine
    r_mid = 0.5 * (t.node_r[1:] + t.node_r[:-1])
    return float(np.sum(2.0 * r_mid * np.abs(np.diff(t.node_z))))


def steps_per_revolution(rotor_speed, dt):
    """Whole steps per revolution and the step that makes them exact [s]."""
    period = 2.0 * np.pi / abs(rotor_speed)
    n = max(int(round(period / dt)), 1)
    return n, period / n


def settle(
    model: RotorModel,
    wind_speed,
    rotor_speed,
    dt,
    max_revolutions=40,
    min_revolutions=3,
    tolerance=1e-3,
    stop=None,
):
    """Run at constant speed until revolution-mean thrust and torque settle.

    Parameters
    ----------
    model : RotorModel
    wind_speed : float
        Uniform wind [m/s].
    rotor_speed : float
        Omega [rad/s], != 0.
    dt : float
        Requested step [s]; adjusted to a whole number of steps per revolution.
    max_revolutions, min_revolutions : int
        Bounds on the revolutions simulated.
    tolerance : float
        Relative change of the revolution means below which the loads count as settled
        (relative to the larger of the mean and 1e-3 of the mean absolute load).
    stop : object, optional
        Read after each step (its truth value); when true the run ends there, unsettled
        (the command line's Ctrl-C flag).

    Returns
    -------
    SteadyPoint or None
        None when ``stop`` ended the run.
    """
    n, dt = steps_per_revolution(rotor_speed, dt)
    state = initial_state(model)
    previous = None
    converged = False
    for rev in range(1, max_revolutions + 1):
        loads = np.empty((n, 2))
        for k in range(n):
            state, out = step_loads(model, state, dt, wind_speed, rotor_speed)
            loads[k] = out[_THRUST], out[_TORQUE]
            if stop is not None and stop:
                return None
        mean = loads.mean(axis=0)
        scale = np.maximum(np.abs(mean), 1e-3 * np.abs(loads).mean(axis=0) + 1e-12)
        if previous is not None and rev >= min_revolutions:
            if np.all(np.abs(mean - previous) <= tolerance * scale):
                converged = True
                break
        previous = mean
    thrust, torque = (float(v) for v in mean)
    area = projected_area(model)
    rho = model.air_density
    with np.errstate(divide="ignore", invalid="ignore"):
        q = 0.5 * rho * area * wind_speed**2
        cp = torque * rotor_speed / (q * wind_speed) if wind_speed else float("nan")
        ct = thrust / q if wind_speed else float("nan")
        tsr = rotor_speed * model.outer_radius / wind_speed if wind_speed else float("inf")
    return SteadyPoint(
        wind_speed,
        rotor_speed,
        float(tsr),
        thrust,
        torque,
        torque * rotor_speed,
        float(cp),
        float(ct),
        rev,
        converged,
    )
