"""The author's interpolation of airfoil tables between two Reynolds numbers.

VAWT-BEM (K. O. Merz, SINTEF-Energy-Wind; ``interpolateCoefficients``) blends two tables of
neighbouring Reynolds numbers through their breakpoints: each table's own bracket of the angle
of attack, the brackets' end angles and coefficients linear in Re, then the coefficient linear
in the angle between the blended ends. Where the tables share their breakpoints this is the
bilinear interpolation of :func:`vawt.polars.lookup`; elsewhere it differs. Used by
:func:`vawt.polars.build_polar` with ``reynolds_interpolation = "breakpoints"``; pure functions
of arrays (the tables' breakpoints: :func:`vawt.polars.table_nodes`).

References
----------
K. O. Merz, VAWT-BEM (2011, MIT licence), VAWTAero.f95, ``interpolateCoefficients`` and
``bisectSearch``.
"""

import numpy as np

#: Largest difference in C_L, C_D or C_M [-] allowed, at the midpoint of an interval of
#: intermediate Reynolds numbers, between the blend and the linear look-up between the
#: interval's ends (:func:`breakpoint_tables`). A fifth of the rounding of the lift
#: coefficients the tables print (0.005 at two decimals); on the Sandia 17 m (NACA 0012
#: library: 53 instead of 7 Reynolds numbers) 1e-4 (291) moves the revolution means by less
#: than 0.002 %.
BREAKPOINT_TOLERANCE = 1e-3


def _bracket(nodes, alpha, side="right"):
    """Index i of nodes[i] <= alpha < nodes[i + 1] (``side="right"``, VAWT-BEM
    ``bisectSearch``) or nodes[i] < alpha <= nodes[i + 1] (``"left"``), held to [0, n - 2].
    An angle within 1e-9 rad of a node counts as at the node: the grid and the tables'
    breakpoints are the same multiples of 0.1 deg up to rounding."""
    if side == "right":
        i = np.searchsorted(nodes, alpha + 1e-9, side="right") - 1
    else:
        i = np.searchsorted(nodes, alpha - 1e-9, side="left") - 1
    return np.clip(i, 0, nodes.size - 2)


def breakpoint_blend(lower, upper, weight, alpha, side="right"):
    """The author's interpolation between two tables at a Reynolds-number weight.

    Each table's bracket [a_i, a_i+1] of alpha is found in that table alone; the two brackets'
    end angles and coefficients are interpolated linearly in Re, and the coefficient is linear
    in alpha between the two interpolated end points (VAWT-BEM ``interpolateCoefficients``):
    alpha_l = (1 - w) a_i + w b_j, C_l = (1 - w) C_a,i + w C_b,j (the same for the upper
    ends), C = C_l + (alpha - alpha_l) / (alpha_u - alpha_l) (C_u - C_l). Where the tables
    share their breakpoints this is bilinear; elsewhere it differs, and it can jump where
    only one table has a breakpoint.

    Parameters
    ----------
    lower, upper : tuple of numpy.ndarray
        :func:`vawt.polars.table_nodes` of the tables below and above.
    weight : float
        w = (Re - Re_lower) / (Re_upper - Re_lower) [-], in [0, 1].
    alpha : numpy.ndarray
        Angles of attack [rad].
    side : {"right", "left"}
        At a breakpoint, the bracket that starts there (the author's) or the one that ends
        there: the right and the left limit where the blend jumps.

    Returns
    -------
    numpy.ndarray
        (C_L, C_D, C_M), shape (alpha.size, 3).
    """
    (a, ca), (b, cb) = lower, upper
    i, j = _bracket(a, alpha, side), _bracket(b, alpha, side)
    w = float(weight)
    alpha_l = (1.0 - w) * a[i] + w * b[j]
    alpha_u = (1.0 - w) * a[i + 1] + w * b[j + 1]
    c_l = (1.0 - w) * ca[i] + w * cb[j]
    c_u = (1.0 - w) * ca[i + 1] + w * cb[j + 1]
    t = (alpha - alpha_l) / (alpha_u - alpha_l)
    return c_l + t[:, None] * (c_u - c_l)


def _on_grid(lower, upper, weight, alpha):
    """:func:`breakpoint_blend` for a tabulation: at a jump the mean of its two limits, so
    that the tabulated jump is a ramp over the grid steps on both sides of the breakpoint
    (which keeps a blend of odd tables odd); elsewhere the two sides are equal."""
    return 0.5 * (breakpoint_blend(lower, upper, weight, alpha)
                  + breakpoint_blend(lower, upper, weight, alpha, side="left"))


def breakpoint_tables(nodes, reynolds, alpha, tolerance=BREAKPOINT_TOLERANCE):
    """:func:`breakpoint_blend` tabulated at angles ``alpha`` and intermediate Reynolds numbers.

    At a jump (a breakpoint of one table only) the tabulated value is the mean of the two
    limits; the linear look-up then turns the jump into a ramp one grid step either side.

    Between two tables the blend is a smooth (rational) function of Re at each angle. An
    interval of Re is halved while the blend at its midpoint differs by more than ``tolerance``
    from the mean of its ends (the linear look-up there), at most ten times.

    Parameters
    ----------
    nodes : list of tuple
        :func:`vawt.polars.table_nodes` of each table, in increasing Re.
    reynolds : numpy.ndarray
        Re of each table [-], strictly increasing.
    alpha : numpy.ndarray
        Angles of attack of the tabulation [rad] (:data:`vawt.polars.ALPHA_GRID`).
    tolerance : float
        Largest allowed difference in any coefficient [-].

    Returns
    -------
    tuple of numpy.ndarray
        Reynolds numbers [-], shape (n,), including the tables' own, and (C_L, C_D, C_M) at
        ``alpha`` there, shape (n, alpha.size, 3).
    """
    grid_re, grid = [reynolds[0]], [_on_grid(nodes[0], nodes[1], 0.0, alpha)]
    for k in range(len(nodes) - 1):
        pair, span = (nodes[k], nodes[k + 1]), reynolds[k + 1] - reynolds[k]
        # stack of intervals (w0, c0, w1, c1), the lowest on top
        todo = [(0.0, grid[-1], 1.0, _on_grid(*pair, 1.0, alpha), 0)]
        while todo:
            w0, c0, w1, c1, depth = todo.pop()
            wm = 0.5 * (w0 + w1)
            cm = _on_grid(*pair, wm, alpha)
            if depth < 10 and np.abs(cm - 0.5 * (c0 + c1)).max() > tolerance:
                todo.append((wm, cm, w1, c1, depth + 1))
                todo.append((w0, c0, wm, cm, depth + 1))
            else:
                grid_re.append(reynolds[k] + w1 * span)
                grid.append(c1)
    return np.array(grid_re), np.stack(grid)
