"""High induction: the turbulent-wake-state correction of the momentum balance (P 2).

Momentum theory gives C_T = 4 a (1 - a), which peaks at a = 1/2 and is known to fall short of
measured thrust from a of about 0.3-0.4 on, where the wake becomes turbulent (Glauert 1926). In
the time-domain form of the balance, V_iq = -F / (2 rho A |V0 + f_g V_i|) (P 2 with the factor
f_g on the induced part of the normal velocity), Spera's straight-line fit
C_T = 4 (a_c^2 + (1 - 2 a_c) a) for a > a_c follows from f_g = (a_c / a) (2 - a_c / a), with
f_g = 1 at and below a_c (Hansen 2008): the correction is continuous in value and slope at a_c,
and leaves the balance unchanged below it. a_c = 0.2 as Spera and Hansen give it.

References
----------
D. A. Spera (ed.), Wind Turbine Technology, ASME Press (1994), ch. 5 (the C_T-a fit).
M. O. L. Hansen, Aerodynamics of Wind Turbines, 2nd ed., Earthscan (2008), eqs. (6.38)-(6.40)
and the unsteady BEM of ch. 10 (the factor f_g in the quasi-steady induction).
H. Glauert, "The analysis of experimental results in the windmill brake and vortex ring states
of an airscrew", ARC R&M 1026 (1926).
"""

import math

from numba import njit

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.errors import InputError

#: Named models and their critical induction factor a_c (inf: no correction).
MODELS = {"none": math.inf, "spera": 0.2}


def critical_induction(model) -> float:
    """a_c of the named model (inf for ``none``)."""
    if model not in MODELS:
        raise InputError("rotor", "high_induction", f"must be one of {list(MODELS)}, got {model!r}")
    return MODELS[model]


@njit(cache=True, inline="always")
def normal_velocity_factor(induction, critical):
    """f_g on the induced normal velocity in |V0 + f_g V_i| (Hansen 2008, ch. 10).

    Parameters
    ----------
    induction : float
        Axial induction factor a = -(n . V_i) / (n . V0) [-].
    critical : float
        a_c [-]; inf switches the correction off.

    Returns
    -------
    float
        1 for a <= a_c, (a_c / a) (2 - a_c / a) above (Spera's C_T fit).
    """
    if induction <= critical:
        return 1.0
    ratio = critical / induction
    return ratio * (2.0 - ratio)


@njit(cache=True, inline="always")
def corrected_normal_velocity(induced, incoming, critical, small_velocity):
    """f_g (n . V_i) for the balance |n . V0 + f_g n . V_i| (P 2 with Hansen's factor).

    The same as :func:`normal_velocity_factor` at a = -(n . V_i) / (n . V0), written without a
    branch (min and max only): the rotor step calls it at every surface element.
    With a_c / a = a_c (n . V0)^2 / (-(n . V_i)(n . V0)) held to 1 at and below a_c (and for
    a <= 0), f_g = (a_c / a) (2 - a_c / a) is 1 there, as it must be.

    Parameters
    ----------
    induced, incoming : float
        n . V_i and n . V0 [m/s]; |n . V0| is floored at ``small_velocity``.
    critical : float
        a_c [-] (inf: returns ``induced``).
    small_velocity : float
        Velocity floor [m/s].
    """
    v0 = math.copysign(max(abs(incoming), small_velocity), incoming)
    # a_c / a, held to 1 (a <= a_c, including a <= 0 where the max picks the tiny floor)
    ratio = min(critical * v0 * v0 / max(-induced * v0, 1e-300), 1.0)
    return induced * ratio * (2.0 - ratio)


def thrust_coefficient(induction, critical):
    """Steady C_T(a) of the corrected balance: 4 a (1 - f_g a) [-] (Spera's fit above a_c)."""
    return 4.0 * induction * (1.0 - normal_velocity_factor(induction, critical) * induction)
