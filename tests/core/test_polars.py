"""Polar tables: reading, deep-stall extension, interpolation in alpha and Reynolds number."""

import numpy as np
import pytest

from vawt.io.airfoils import read_cactus, read_merz_library
from vawt.io.bundled import models_dir
from vawt.io.turbines import load_turbine
from vawt.polars import (
    ALPHA_GRID,
    AirfoilTable,
    build_polar,
    deep_stall,
    lookup,
    max_drag_coefficient,
)
from vawt.reynolds_blend import BREAKPOINT_TOLERANCE

AIRFOILS = models_dir() / "airfoils"


@pytest.fixture(scope="module")
def naca0012():
    return load_turbine("sandia17m").polars["naca0012"]


def test_lookup_reproduces_table_points():
    tables = read_cactus(AIRFOILS / "NACA_0018.dat")
    polar = build_polar("naca0018", "NACA_0018.dat", tables, aspect_ratio=10.0)
    for table in (tables[0], tables[4], tables[-1]):
        got = lookup(polar, table.alpha, np.full(table.alpha.shape, table.reynolds))
        # NACA 0018 breakpoints are whole degrees, on the 0.1 deg grid: exact up to the
        # rounding of the grid index (1e-12).
        np.testing.assert_allclose(got[0], table.cl, atol=1e-9)
        np.testing.assert_allclose(got[1], table.cd, atol=1e-9)


def test_reynolds_interpolation_is_linear_and_clamped():
    tables = read_cactus(AIRFOILS / "NACA_0018.dat")
    polar = build_polar("naca0018", "NACA_0018.dat", tables, aspect_ratio=10.0)
    a = np.radians(np.array([3.0, 8.0, 14.0]))
    lo, hi = tables[5], tables[6]
    re_mid = 0.25 * lo.reynolds + 0.75 * hi.reynolds
    expect = 0.25 * np.interp(a, lo.alpha, lo.cl) + 0.75 * np.interp(a, hi.alpha, hi.cl)
    np.testing.assert_allclose(lookup(polar, a, np.full(3, re_mid))[0], expect, atol=1e-12)
    # Beyond the last table (the 130 m rotor reaches ~8e6, tables stop at 5e6): the last table.
    above = lookup(polar, a, np.full(3, 8e6))[0]
    np.testing.assert_allclose(above, np.interp(a, tables[-1].alpha, tables[-1].cl), atol=1e-12)
    below = lookup(polar, a, np.full(3, 10.0))[0]
    np.testing.assert_allclose(below, np.interp(a, tables[0].alpha, tables[0].cl), atol=1e-12)


def test_reynolds_bracket_of_every_table_pair():
    """The bracket search (a bisection) finds each pair of the NACA 0018 file's tables.

    Each Reynolds number between two neighbouring tables, on a table, below the first and
    above the last gives the linear blend of the bracketing tables (checked against np.interp
    on the tables themselves), for every pair, so an off-by-one bracket cannot pass.
    """
    tables = read_cactus(AIRFOILS / "NACA_0018.dat")
    polar = build_polar("naca0018", "NACA_0018.dat", tables, aspect_ratio=10.0)
    a = np.radians(np.array([-12.0, 3.0, 8.0]))
    res = np.array([t.reynolds for t in tables])
    probes = np.concatenate([0.3 * res[:-1] + 0.7 * res[1:], res, [res[0] / 2, res[-1] * 2]])
    for re in probes:
        k = int(np.clip(np.searchsorted(res, re) - 1, 0, len(res) - 2))
        w = np.clip((re - res[k]) / (res[k + 1] - res[k]), 0.0, 1.0)
        expect = ((1 - w) * np.interp(a, tables[k].alpha, tables[k].cl)
                  + w * np.interp(a, tables[k + 1].alpha, tables[k + 1].cl))
        # 1e-9: the 0.1 deg grid holds the whole-degree breakpoints up to index rounding
        np.testing.assert_allclose(lookup(polar, a, np.full(3, re))[0], expect, atol=1e-9)
    assert np.isnan(lookup(polar, a, np.full(3, np.nan))[0]).all()  # NaN Re: NaN, no bad index


def test_extension_is_continuous_at_the_matching_point(naca0012):
    tables, ext = read_merz_library(AIRFOILS / "merz_AirfoilLibrary_NACA0012.dat", "naca0012")
    assert ext is not None
    step = ALPHA_GRID[1] - ALPHA_GRID[0]
    for table in tables:
        for end in (0, -1):
            a_s = table.alpha[end]
            side = 1.0 if end == -1 else -1.0
            got = lookup(naca0012, np.array([a_s, a_s + side * step]), np.full(2, table.reynolds))
            # At the matching point the extension equals the table end (R 2.8-2.9 reduce to
            # C_Ls, C_Ds there); one grid step (0.1 deg) further it moves by at most
            # |dC/dalpha| * step, with |dC/dalpha| < 5 per rad for these formulas.
            assert got[0, 0] == pytest.approx(table.cl[end], abs=1e-9)
            assert got[1, 0] == pytest.approx(table.cd[end], abs=1e-9)
            assert abs(got[0, 1] - got[0, 0]) < 5 * step
            assert abs(got[1, 1] - got[1, 0]) < 5 * step


def test_deep_stall_formulas_limits():
    cd_max = max_drag_coefficient(8.0)
    assert cd_max == pytest.approx(2 - 0.82 * (1 - np.exp(-17 / 8)))  # (R 2.7)
    a_s = np.radians(20.0)
    cl, cd, _ = deep_stall(np.array([a_s, np.pi / 2, np.pi]), a_s, 0.8, 0.3, cd_max, 0.1, 0.1, 0.1)
    assert cl[0] == pytest.approx(0.8) and cd[0] == pytest.approx(0.3)
    assert cl[1] == pytest.approx(0.0, abs=1e-12)  # flat plate normal to the flow: no lift
    assert cd[1] == pytest.approx(cd_max)  # ... and the full drag
    assert np.isfinite(cl).all() and np.isfinite(cd).all()


def _naca0012_exact_extension():
    """The NACA 0012 library with the extension evaluated at every grid angle (node_step 0)."""
    from dataclasses import replace

    from vawt.polars import blade_aspect_ratio

    sandia = load_turbine("sandia17m")
    tables, extension = read_merz_library(
        AIRFOILS / "merz_AirfoilLibrary_NACA0012.dat", "naca0012"
    )
    ar = blade_aspect_ratio(sandia.element_lengths, sandia.chord)
    return build_polar("naca0012", "lib", tables, ar, replace(extension, node_step=0.0))


def test_symmetric_section_gives_odd_lift(naca0012):
    # The author's NACA 0012 lift tables are odd; with the extension evaluated at every grid
    # angle the whole -180..180 deg lift curve must be odd (to round-off of the grid index, 1e-9).
    exact = _naca0012_exact_extension()
    a = ALPHA_GRID[ALPHA_GRID > 0]
    for re in (1e5, 5e5, 2e6, 5e6):
        pos = lookup(exact, a, np.full(a.shape, re))
        neg = lookup(exact, -a, np.full(a.shape, re))
        np.testing.assert_allclose(pos[0], -neg[0], atol=1e-9)
    # As the author's code tabulates it (the bundled file: nodes every 5 deg from +-180 deg,
    # N_low = int((180 + alpha_1)/5) - 1 below, so for tables ending at +-20 / +-24 deg the
    # nodes are ..., -30 | -20..20 | 25, ... and ..., -35 | -24..24 | 30, ...), the lift is odd
    # inside the tables and from 30 deg on, where both sides are linear between 5 deg nodes,
    # and not between (the author's placement is not symmetric there).
    both = a[(a <= np.radians(20.0)) | (a >= np.radians(35.0))]
    for re in (1e5, 5e5, 2e6, 5e6):
        pos = lookup(naca0012, both, np.full(both.shape, re))
        neg = lookup(naca0012, -both, np.full(both.shape, re))
        np.testing.assert_allclose(pos[0], -neg[0], atol=1e-9)
    gap = np.radians(22.5)
    pos = lookup(naca0012, np.array([gap]), np.array([5e5]))[0]
    neg = lookup(naca0012, np.array([-gap]), np.array([5e5]))[0]
    assert abs(pos[0] + neg[0]) > 1e-3  # the asymmetric stretch is really there
    # Drag is even where the published drag is (Re <= 7e5; the 1.76e6 table is not: it lists
    # C_D 0.0077 at +4 deg and 0.0066 at -4 deg, and that is kept as published).
    pos = lookup(exact, a, np.full(a.shape, 5e5))
    neg = lookup(exact, -a, np.full(a.shape, 5e5))
    np.testing.assert_allclose(pos[1], neg[1], atol=1e-9)


def test_tabulated_extension_goes_through_the_formulas_at_its_nodes(naca0012):
    # At the author's 5 deg nodes the tabulated extension equals the formulas (R 2.8-2.9).
    exact = _naca0012_exact_extension()
    nodes = np.radians(np.array([-175.0, -90.0, -45.0, 30.0, 60.0, 120.0]))
    re = np.full(nodes.shape, 5e5)
    np.testing.assert_allclose(lookup(naca0012, nodes, re), lookup(exact, nodes, re), atol=1e-9)


def test_cactus_tables_cover_the_circle():
    for name in ("NACA_0015.dat", "NACA_0018.dat", "NACA_0021.dat", "Sandia_001850.dat"):
        tables = read_cactus(AIRFOILS / name)
        assert len(tables) >= 7
        for t in tables:
            assert t.alpha[0] <= -np.pi + 1e-9 and t.alpha[-1] >= np.pi - 1e-9


def _two_tables(alpha_hi_deg, cl_hi):
    """Two full-circle tables (no extension): Re 1e5 with C_L 1.0 at 10 deg, Re 2e5 with
    ``cl_hi`` at ``alpha_hi_deg``; C_L 0 at -180, 0 and 180 deg, C_D 0.01, C_M 0."""
    def table(re, a, cl):
        alpha = np.radians([-180.0, 0.0, a, 180.0])
        return AirfoilTable(re, alpha, np.array([0.0, 0.0, cl, 0.0]), np.full(4, 0.01),
                            np.zeros(4))
    return [table(1e5, 10.0, 1.0), table(2e5, alpha_hi_deg, cl_hi)]


def test_breakpoint_interpolation_against_hand_computed_values():
    # The author's scheme (VAWT-BEM interpolateCoefficients): each table's own bracket, its end
    # angles and coefficients linear in Re, then linear in alpha. Tables with corners at 10 deg
    # (Re 1e5, C_L 1.0) and 12 deg (Re 2e5, C_L 1.8); at Re 1.5e5 (w = 0.5):
    tables = _two_tables(12.0, 1.8)
    polar = build_polar("t", "t", tables, 10.0, reynolds_interpolation="breakpoints")
    grid = build_polar("t", "t", tables, 10.0)
    a = np.radians(np.array([6.0, 6.05, 9.9, 10.0, 10.1, 11.0]))
    got = lookup(polar, a, np.full(a.shape, 1.5e5))[0]
    below = 10.0 / 11.0 * 1.4  # the limit at 10 deg from below
    above = 0.5 + (10.0 - 5.0) / 91.0 * 0.4  # and from above
    expect = [
        # brackets [0, 10] and [0, 12]: alpha_l = 0, alpha_u = 11, C_u = 1.4
        6.0 / 11.0 * 1.4,
        6.05 / 11.0 * 1.4,
        9.9 / 11.0 * 1.4,
        # at 10 deg, a corner of one table only, the scheme jumps from ``below`` to ``above``;
        # tabulated, the mean of the two (a ramp over the 0.1 deg steps either side)
        0.5 * (below + above),
        # from 10 deg: brackets [10, 180] and [0, 12]: alpha_l = 5, C_l = 0.5, alpha_u = 96,
        # C_u = 0.9
        0.5 + (10.1 - 5.0) / 91.0 * 0.4,
        0.5 + (11.0 - 5.0) / 91.0 * 0.4,
    ]
    # Re 1.5e5 is one of the tabulated Reynolds numbers and the angles are grid angles or lie
    # inside 0.1 deg cells where the blend is linear: exact up to rounding.
    np.testing.assert_allclose(got, expect, atol=1e-12)
    # The bilinear scheme differs there: at 11 deg (0.99412 + 1.65) / 2.
    bilinear = lookup(grid, a[-1:], np.full(1, 1.5e5))[0]
    np.testing.assert_allclose(bilinear, [0.5 * (1.0 - 1.0 / 170.0 + 11.0 / 12.0 * 1.8)])
    # At Re 1.25e5 (w = 0.25; between tabulated Reynolds numbers): alpha_u = 10.5, C_u = 1.2,
    # within BREAKPOINT_TOLERANCE (the tabulation's bound).
    at = lookup(polar, a[:1], np.full(1, 1.25e5))[0]
    np.testing.assert_allclose(at, [6.0 / 10.5 * 1.2], atol=BREAKPOINT_TOLERANCE)
    # The tables themselves are unchanged, and so are the Reynolds numbers as read.
    for t in tables:
        np.testing.assert_allclose(lookup(polar, a, np.full(a.shape, t.reynolds))[0],
                                   np.interp(a, t.alpha, t.cl), atol=1e-12)
    assert polar.table_reynolds == (1e5, 2e5) and polar.reynolds.size > 2


def test_breakpoint_interpolation_is_bilinear_where_the_breakpoints_are_shared():
    tables = _two_tables(10.0, 1.6)  # both corners at 10 deg
    polar = build_polar("t", "t", tables, 10.0, reynolds_interpolation="breakpoints")
    grid = build_polar("t", "t", tables, 10.0)
    np.testing.assert_array_equal(polar.reynolds, grid.reynolds)  # nothing to tabulate
    np.testing.assert_allclose(polar.coefficients, grid.coefficients, atol=1e-12)


def test_reynolds_interpolation_must_be_known():
    with pytest.raises(ValueError, match="'grid', 'breakpoints'"):
        build_polar("t", "t", _two_tables(12.0, 1.8), 10.0, reynolds_interpolation="index")
