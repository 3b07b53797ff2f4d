"""Flow curvature: the virtual incidence of a blade that flies on a circle.

A blade element moving on a circle of radius R sees a relative flow whose direction turns along
its chord: in the blade's frame the rotation adds -Omega x r, so the normal velocity changes by
Omega per unit length of chord and the local angle of attack by -Omega / |V| per metre towards
the tail. Migliore, Wolfe and Fanucci (1980) map the blade into rectilinear flow: a symmetric
section becomes a section with a virtual camber (a circular arc of radius R) at a virtual
incidence. To first order in c/R both together are what thin-airfoil theory gives for a linear
incidence distribution: the section behaves as a flat plate at the angle of attack of its
three-quarter-chord point. The element's angle of attack is computed at its quarter chord (the
reference point of the tables' moment and of the blade nodes), so the polar is entered at

    alpha_eff = alpha_c/4 - Omega (c / 2) / |V|                                   (FC 1)

which reduces to -(3/4 - x_m) c / R for a blade mounted at x_m of the chord with zero pitch in
still air (W = Omega R), the classical result. The force keeps the direction of the relative
flow at the quarter chord. Goude (2012) and turbinesFoam use the same correction.

Virtual camber is covered by (FC 1), not added to it. Migliore et al.'s map zeta = i R ln(z/R)
turns the straight blade into a camber line of slope tan(X/R) (X along the mapped chord from the
tangent point); to first order in c/R that is a parabola, and Glauert's thin-airfoil theory gives
a parabolic camber line's lift exactly as that of a flat plate at the angle of its three-quarter
chord point, which is (FC 1): the virtual incidence (the chord's angle to the flow at the
tangent point) and the virtual camber (the zero-lift angle -(c/2)/R of the mapped camber line)
together. The exact arc differs by a relative (c/R)^2 term, 0.1 % on the RM2
(tests/core/test_aero_additions.py). The virtual camber's pitching moment about c/4,
C_M = pi c / (8 R) in thin-airfoil theory, is not added: in the physical plane each part of the
chordwise loading acts normal to its local flow, which in pure rotation points at the rotor axis,
so its torque about the axis is nil; the moment about c/4 is what is needed to move the
resultant, drawn at c/4 normal to the c/4 flow, back onto those lines, and adding it while the
force stays drawn at c/4 would create a torque (about 0.015 in C_P at TSR 3 on the RM2) that a
rotor in inviscid still fluid cannot have.

References
----------
P. G. Migliore, W. P. Wolfe and J. B. Fanucci, "Flow curvature effects on Darrieus turbine blade
aerodynamics", J. Energy 4(2) (1980) 49-55.
A. Goude, "Fluid mechanics of vertical axis turbines: simulations and model development",
PhD thesis, Uppsala University (2012), section 4.4.
"""

import math

import numpy as np
from numba import njit

from vawt import numba_cache  # noqa: F401 (first: the package-wide cache stamp)
from vawt.errors import InputError

#: Named models: ``none`` (the polar at the quarter-chord angle), ``virtual_incidence`` (FC 1).
MODELS = ("none", "virtual_incidence")


def curvature_lengths(model, chord) -> np.ndarray:
    """Per-row length l_i with alpha_eff = alpha - Omega l_i / |V| [m]: c/2 or 0.

    Parameters
    ----------
    model : str
        A name of :data:`MODELS`.
    chord : numpy.ndarray
        Element chords [m], (N_r,).
    """
    if model not in MODELS:
        raise InputError("rotor", "flow_curvature", f"must be one of {list(MODELS)}, got {model!r}")
    chord = np.asarray(chord, dtype=float)
    return 0.5 * chord if model == "virtual_incidence" else np.zeros_like(chord)


@njit(cache=True, inline="always")
def effective_angle(alpha, rotor_speed, length, speed, small_velocity):
    """alpha_eff of (FC 1) wrapped to [-pi, pi] [rad].

    Parameters
    ----------
    alpha : float
        Angle of attack at the quarter chord [rad].
    rotor_speed : float
        Omega [rad/s] (signed: the blade turns about +Z).
    length : float
        c/2 of the element [m] (0: no correction).
    speed : float
        |V| at the element [m/s], floored at ``small_velocity``.
    small_velocity : float
        Velocity floor [m/s].
    """
    a = alpha - rotor_speed * length / max(speed, small_velocity)  # (FC 1)
    if a > math.pi:
        a -= 2.0 * math.pi
    elif a < -math.pi:
        a += 2.0 * math.pi
    return a
