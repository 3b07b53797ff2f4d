"""Compiled per-element loops of the rotor step (:func:`vawt.rotor.step`).

The rotor step works on every blade element and every surface element at once. Written as NumPy
array expressions it needs about 200 array operations per step, and at 20 x 36 elements the
cost of each call, not the arithmetic, sets the speed (about 0.5 ms per step). These loops do the
same work element by element, compiled with numba, calling the compiled element functions of
:mod:`vawt.polars`, :mod:`vawt.dynamic_inflow` and :func:`momentum_element` so that each equation
has one implementation. Arrays are in the layout of :mod:`vawt.rotor`: vectors (3, N_r, N_c),
per-row constants (N_r,).

References
----------
K. O. Merz, Energy Procedia 24 (2012) 44-51 [P]; Rev B report (2011) [R]; PHYSICS 2-8.
"""

import math

import numpy as np
from numba import njit

# The author's SMALLV: one velocity floor [m/s] for the inflow time constants, the momentum
# balance and the stall time constant.
from vawt.dynamic_inflow import (
    SMALL_VELOCITY,
    TAU2_RATIO,
    filter_element,
    filter_weights,
    tau1_element,
)
from vawt.polars import lookup_element


@njit(cache=True, error_model="numpy")
def downwind_inflow(v0, vi, upwind, partner):
    """Set V0 of the downwind columns to V_m = V0 + 2 V_i of their upwind partners (R 3.2).

    Parameters
    ----------
    v0 : numpy.ndarray
        Incoming velocity per surface element [m/s], (3, N_r, N_c), changed in place.
    vi : numpy.ndarray
        Induced velocity per surface element [m/s], (3, N_r, N_c).
    upwind, partner : numpy.ndarray
        Upwind columns and the downwind column mirrored from each.
    """
    for n in range(upwind.size):
        up, down = upwind[n], partner[n]
        for c in range(3):
            for i in range(v0.shape[1]):
                v0[c, i, down] = v0[c, i, up] + 2.0 * vi[c, i, up]


@njit(cache=True, error_model="numpy")
def blade_flow(v0, vi, k0, w, psi0, dpsi, rotor_speed, position, chord_axis, normal_axis,
               reynolds_factor, tau_factor, tables, table_reynolds, table_sizes, row_table):
    """Relative flow and quasi-steady coefficients at every blade element (PHYSICS 2-4).

    Blade b (azimuth psi0 + b dpsi) takes V0 + V_i interpolated between surface columns
    lo = (b + k0) mod N_c and lo + 1 with weights 1 - w and w (R 3.4), turns it into its own
    frame, subtracts its own velocity Omega (-offset, r, 0) and projects it on the airfoil axes.

    Parameters
    ----------
    v0, vi : numpy.ndarray
        Incoming and induced velocity per surface element, rotor frame [m/s], (3, N_r, N_c).
    k0 : int
        Column below blade 0.
    w : float
        Interpolation weight of the column above [-].
    psi0, dpsi : float
        Azimuth of blade 0 and the blade spacing 2 pi / N_c [rad].
    rotor_speed : float
        Omega [rad/s].
    position, chord_axis, normal_axis : numpy.ndarray
        Blade-frame centroid [m] and airfoil axes x_a, y_a, (3, N_r).
    reynolds_factor, tau_factor : numpy.ndarray
        rho c / mu [s/m] and 3.7 c [m] per row, (N_r,).
    tables, table_reynolds, table_sizes, row_table : numpy.ndarray
        Stacked :attr:`vawt.polars.Polar.coefficients` (n_polar, n_re, n_alpha, 3), their
        Reynolds numbers (n_polar, n_re), the number of tables of each polar, and the polar of
        each row.

    Returns
    -------
    tuple of numpy.ndarray
        (vx, vy, speed, alpha, C_Lq, C_D, C_M, tau), each (N_r, N_c): relative velocity along
        x_a and y_a [m/s], its magnitude [m/s], the angle of attack [rad], the coefficients at
        (alpha, Re) and the stall time constant 3.7 c / max(|V|, 0.1) [s].
    """
    rows, nc = v0.shape[1], v0.shape[2]
    vx, vy = np.empty((rows, nc)), np.empty((rows, nc))
    speed, alpha = np.empty((rows, nc)), np.empty((rows, nc))
    cl, cd = np.empty((rows, nc)), np.empty((rows, nc))
    cm, tau = np.empty((rows, nc)), np.empty((rows, nc))
    for b in range(nc):
        lo = (b + k0) % nc
        hi = (lo + 1) % nc
        psi = psi0 + b * dpsi
        cos_b, sin_b = math.cos(psi), math.sin(psi)
        for i in range(rows):
            u0 = (1.0 - w) * (v0[0, i, lo] + vi[0, i, lo]) + w * (v0[0, i, hi] + vi[0, i, hi])
            u1 = (1.0 - w) * (v0[1, i, lo] + vi[1, i, lo]) + w * (v0[1, i, hi] + vi[1, i, hi])
            u2 = (1.0 - w) * (v0[2, i, lo] + vi[2, i, lo]) + w * (v0[2, i, hi] + vi[2, i, hi])
            wx = cos_b * u0 + sin_b * u1 + rotor_speed * position[1, i]  # blade frame, minus
            wy = cos_b * u1 - sin_b * u0 - rotor_speed * position[0, i]  # the blade velocity
            x = wx * chord_axis[0, i] + wy * chord_axis[1, i] + u2 * chord_axis[2, i]
            y = wx * normal_axis[0, i] + wy * normal_axis[1, i] + u2 * normal_axis[2, i]
            v = math.hypot(x, y)
            a = math.atan2(y, x)
            t = row_table[i]
            cl[i, b], cd[i, b], cm[i, b] = lookup_element(
                tables[t], table_reynolds[t], table_sizes[t], a, v * reynolds_factor[i]
            )
            vx[i, b], vy[i, b], speed[i, b], alpha[i, b] = x, y, v, a
            tau[i, b] = tau_factor[i] / max(v, SMALL_VELOCITY)
    return vx, vy, speed, alpha, cl, cd, cm, tau


@njit(cache=True, error_model="numpy")
def momentum_element(basis, f0, f1, f2, v0, vi, i, j, factor):
    """Quasi-steady induction at surface element (i, j) with the bounds of PHYSICS 6 (P 2).

    In surface axes (X_s, Y_s, Z_s = n): V_iq = -F / (2 rho A_e |n . (V0 + V_i)|) N_b / N_c,
    the normal velocity floored at 0.1 m/s (P 2), then each component held to
    V_iq,j / V0_s,j in [-0.5, 0] with |V0_s,j| floored at 0.1 m/s (R 3.1).

    Parameters
    ----------
    basis : numpy.ndarray
        Surface axes in the rotor frame (3 axes, 3 components, N_r, N_c).
    f0, f1, f2 : float
        Blade force assigned to the element, rotor frame [N].
    v0, vi : numpy.ndarray
        Incoming and induced velocity per surface element, rotor frame [m/s], (3, N_r, N_c).
    i, j : int
        Row and column.
    factor : float
        (N_b / N_c) / (2 rho A_e) of the row [m/kg].

    Returns
    -------
    tuple of float
        V_iq in the rotor frame [m/s].
    """
    normal = basis[2, 0, i, j] * vi[0, i, j] + basis[2, 1, i, j] * vi[1, i, j]
    normal += basis[2, 2, i, j] * vi[2, i, j]
    v0_n = basis[2, 0, i, j] * v0[0, i, j] + basis[2, 1, i, j] * v0[1, i, j]
    v0_n += basis[2, 2, i, j] * v0[2, i, j]
    denom = max(abs(v0_n + normal), SMALL_VELOCITY)
    out0 = out1 = out2 = 0.0
    for a in range(3):
        e0, e1, e2 = basis[a, 0, i, j], basis[a, 1, i, j], basis[a, 2, i, j]
        f_s = e0 * f0 + e1 * f1 + e2 * f2
        v0_s = e0 * v0[0, i, j] + e1 * v0[1, i, j] + e2 * v0[2, i, j]
        vq_s = -f_s * (factor / denom)  # (P 2)
        comp = math.copysign(max(abs(v0_s), SMALL_VELOCITY), v0_s)
        vq_s = min(max(vq_s / comp, -0.5), 0.0) * comp  # V_iq,j / V0_s,j in [-0.5, 0] (R 3.1)
        out0 += e0 * vq_s
        out1 += e1 * vq_s
        out2 += e2 * vq_s
    return out0, out1, out2


@njit(cache=True, error_model="numpy")
def quasi_steady_induction(basis, force_surface, v0, vi, factor):
    """:func:`momentum_element` at every surface element; ``factor`` per row, (N_r,)."""
    rows, nc = v0.shape[1], v0.shape[2]
    vq = np.empty((3, rows, nc))
    for i in range(rows):
        for j in range(nc):
            vq[0, i, j], vq[1, i, j], vq[2, i, j] = momentum_element(
                basis, force_surface[0, i, j], force_surface[1, i, j], force_surface[2, i, j],
                v0, vi, i, j, factor[i],
            )
    return vq


@njit(cache=True, error_model="numpy")
def loads_and_inflow(vx, vy, speed, cl, cd, cm, k0, w, psi0, dpsi, position, chord_axis,
                     normal_axis, span_z, force_factor, moment_factor, real_every, basis,
                     momentum_factor, v0, vi, v_int, vq_start, radius, scale, dt):
    """Blade forces, rotor loads, and the induction update of every surface element.

    Parameters
    ----------
    vx, vy, speed, cl, cd, cm : numpy.ndarray
        From :func:`blade_flow`, with the dynamic lift C_L in place of C_Lq, (N_r, N_c).
    k0, w, psi0, dpsi : int, float, float, float
        As :func:`blade_flow`.
    position, chord_axis, normal_axis : numpy.ndarray
        As :func:`blade_flow`, (3, N_r).
    span_z, force_factor, moment_factor : numpy.ndarray
        Z part of the span axis z_a [-], 1/2 rho c L [kg/m2], 1/2 rho c^2 L [kg/m] per row.
    real_every : int
        N_c / N_b: blades 0, N_c / N_b, ... are the real ones.
    basis, momentum_factor : numpy.ndarray
        Surface axes (3, 3, N_r, N_c) and (N_b / N_c) / (2 rho A_e) per row [m/kg].
    v0, vi, v_int, vq_start : numpy.ndarray
        V0, V_i, the TUDk intermediate v' and the previous V_iq per surface element [m/s].
    radius, scale : float
        Outer radius R [m] and the multiplier of the TUDk time constants [-].
    dt : float
        Step [s]; at 0 V_i and v' are returned unchanged.

    Returns
    -------
    tuple
        (force (3, N_r, N_c) [N] on every blade element in the rotor frame, thrust [N],
        side force [N], aero torque [N m] of the real blades, V_iq, v', V_i (3, N_r, N_c)).
    """
    rows, nc = vx.shape
    force = np.empty((3, rows, nc))
    thrust = side = torque = 0.0
    for b in range(nc):
        psi = psi0 + b * dpsi
        cos_b, sin_b = math.cos(psi), math.sin(psi)
        real = b % real_every == 0
        for i in range(rows):
            q = force_factor[i] * speed[i, b]
            fxa = q * (cd[i, b] * vx[i, b] - cl[i, b] * vy[i, b])  # |V|^2 (C_D cos a - C_L sin a)
            fya = q * (cl[i, b] * vx[i, b] + cd[i, b] * vy[i, b])  # |V|^2 (C_L cos a + C_D sin a)
            f0 = fxa * chord_axis[0, i] + fya * normal_axis[0, i]  # in the blade's own frame
            f1 = fxa * chord_axis[1, i] + fya * normal_axis[1, i]
            f2 = fxa * chord_axis[2, i] + fya * normal_axis[2, i]
            force[0, i, b] = cos_b * f0 - sin_b * f1
            force[1, i, b] = sin_b * f0 + cos_b * f1
            force[2, i, b] = f2
            if real:
                thrust += force[0, i, b]
                side += force[1, i, b]
                # (p x F)_z in the blade frame plus the pitching moment's Z part (the moment
                # acts about the span axis z_a, -M L z_a as the author's code).
                torque += (
                    position[0, i] * f1
                    - position[1, i] * f0
                    - moment_factor[i] * (speed[i, b] ** 2 * cm[i, b]) * span_z[i]
                )
    vq = np.empty((3, rows, nc))
    if dt > 0.0:
        v_int_new, vi_new = np.empty_like(v_int), np.empty_like(vi)  # every element written
    else:
        v_int_new, vi_new = v_int.copy(), vi.copy()  # no time passes: unchanged
    for j in range(nc):
        # Surface element j takes 1 - w of the blade just past it and w of the one before (R 3.4).
        ahead, behind = (j - k0) % nc, (j - k0 - 1) % nc
        for i in range(rows):
            f0 = (1.0 - w) * force[0, i, ahead] + w * force[0, i, behind]
            f1 = (1.0 - w) * force[1, i, ahead] + w * force[1, i, behind]
            f2 = (1.0 - w) * force[2, i, ahead] + w * force[2, i, behind]
            q0, q1, q2 = momentum_element(basis, f0, f1, f2, v0, vi, i, j, momentum_factor[i])
            vq[0, i, j], vq[1, i, j], vq[2, i, j] = q0, q1, q2
            if dt > 0.0:
                v0_sq = v0[0, i, j] ** 2 + v0[1, i, j] ** 2 + v0[2, i, j] ** 2
                vq_speed = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
                tau1 = tau1_element(radius, math.sqrt(v0_sq), vq_speed, scale)
                r1, r2, e1, e2, g = filter_weights(tau1, TAU2_RATIO * tau1, dt)  # (P 8)
                for c, q in ((0, q0), (1, q1), (2, q2)):
                    v_int_new[c, i, j], vi_new[c, i, j] = filter_element(
                        v_int[c, i, j], vi[c, i, j], vq_start[c, i, j], q, r1, r2, e1, e2, g
                    )
    return force, thrust, side, torque, vq, v_int_new, vi_new
