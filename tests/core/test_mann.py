"""Mann boxes from hipersim: sizing, zero mean, TI within the single-seed scatter, the von Karman
u spectrum in the resolved band, reproducibility. Small boxes: about a second each."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import gamma as gamma_function

from vawt.mann import (
    TI_SCALINGS,
    BoxGrid,
    generate_mann_box,
    generation_memory_bytes,
    size_box_for_rotor,
    von_karman_u_spectrum,
)

L = 36.5  # [m] the paper's isotropic length scale
U = 8.0
TI = 0.2
#: 2304 m x 140 m x 140 m: about 60 L along the wind and 4 L across
GRID = BoxGrid(512, 32, 32, 4.5, 4.5, 4.5, y0=-69.75, z0=30.25)


@pytest.fixture(scope="module")
def made():
    return generate_mann_box(GRID, U, TI, length_scale=L, gamma=0.0, seed=1)


# ----------------------------------------------------------------------------- closed forms
def test_von_karman_spectrum_integrates_to_the_isotropic_variance():
    """integral over all k1 of F_1 = 0.688 alphaepsilon L^(2/3) (Mann 1994, sigma_iso^2)."""
    ae = 0.37
    exact = 2 * (9 / 55) * ae * L ** (2 / 3) * (math.sqrt(math.pi) * gamma_function(1 / 3)
                                               / (2 * gamma_function(5 / 6)))
    numeric, _ = quad(lambda k: von_karman_u_spectrum(k, ae, L), 0.0, np.inf)
    assert 2 * numeric == pytest.approx(exact, rel=1e-7)  # quad's error estimate is ~1e-9
    assert exact / (ae * L ** (2 / 3)) == pytest.approx(0.688, abs=5e-4)  # Mann's rounded 0.688


# ----------------------------------------------------------------------------- sizing
def test_default_sizing_of_the_paper_case():
    grid = size_box_for_rotor(130.0, 159.0, 100.0, 8.0, 600.0)
    assert (grid.nx, grid.ny, grid.nz) == (1024, 32, 64)
    assert grid.length == pytest.approx(4800.0)  # exactly U T: periodic, nothing seen twice
    assert 3.0 < grid.dx <= 6.0 and 4.0 <= grid.dy <= 5.0 and 4.0 <= grid.dz <= 5.0
    assert grid.y0 <= -65.0 - 5.0 + 1e-9 and grid.y0 + grid.width >= 70.0 - 1e-9
    assert grid.z0 <= 100.0 - 79.5 - 5.0 and grid.z0 + grid.height >= 100.0 + 79.5 + 5.0
    assert grid.z0 + grid.height / 2 == pytest.approx(100.0)  # centred, as HAWC2 centres a box
    assert generation_memory_bytes(grid) < 1 * 2**30  # measured 440 MB resident


@pytest.mark.parametrize("U_, T_, w, h", [(8.0, 600.0, 130.0, 159.0), (11.4, 3600.0, 20.0, 30.0),
                                          (3.0, 10.0, 200.0, 10.0)])
def test_sizing_rules(U_, T_, w, h):
    grid = size_box_for_rotor(w, h, 60.0, U_, T_, margin=3.0)
    for n in (grid.nx, grid.ny, grid.nz):
        assert n & (n - 1) == 0  # powers of two
    assert grid.length >= U_ * T_ * (1 - 1e-12)
    assert grid.width >= w + 6.0 - 1e-9 and grid.height >= h + 6.0 - 1e-9


def test_sizing_with_fixed_spacings():
    grid = size_box_for_rotor(130.0, 159.0, 100.0, 8.0, 600.0, dx=2.0, dy=3.0, dz=3.0)
    assert (grid.dx, grid.dy, grid.dz) == (2.0, 3.0, 3.0)
    assert (grid.nx, grid.ny, grid.nz) == (4096, 64, 64)
    with pytest.raises(ValueError, match="dy"):
        size_box_for_rotor(130.0, 159.0, 100.0, 8.0, 600.0, dy=-1.0)
    with pytest.raises(ValueError, match="duration"):
        size_box_for_rotor(130.0, 159.0, 100.0, 8.0, 0.0)


# ----------------------------------------------------------------------------- statistics
def test_zero_mean_and_grid(made):
    box = made.box
    assert box.shape == (512, 32, 32) and box.u.dtype == np.float32
    assert (box.dx, box.y0, box.z0, box.mean_wind_speed) == (4.5, -69.75, 30.25, U)
    for name in "uvw":
        # removed exactly; float32 sum of 0.5 M values of std 1.6 leaves about 1e-7 m/s
        assert abs(np.mean(getattr(box, name), dtype=np.float64)) < 1e-5


def test_turbulence_intensity_within_single_seed_scatter(made):
    """std(u)/U over the box is TI up to the scatter of one seed.

    Expected scatter: the box holds about 2304/(2 * 27 m) = 43 independent lengths along the wind
    and (140/(2 * 13.6 m))^2 = 26 across (u integral scales 0.747 L longitudinal, half that
    transverse), N = 1100 samples, so sd(std)/std = 1/sqrt(2 N) = 2.1 %, sd(TI) = 0.0043.
    Measured over seeds 1-20: mean 0.2018, sd 0.0036, range 0.1958-0.2097 (seed 1: 0.2011); the
    +0.9 % bias is the high-frequency compensation's. Bound: 0.015, about 4 sd.
    """
    ti = float(np.std(made.box.u, dtype=np.float64)) / U
    assert ti == pytest.approx(made.metadata["turbulence_intensity_box"], rel=1e-12)
    assert abs(ti - TI) < 0.015
    # isotropic: the same variance; seeds 1-10 gave v 0.1973 +- 0.0021, w 0.1997 +- 0.0028
    for name in "vw":
        assert abs(float(np.std(getattr(made.box, name), dtype=np.float64)) / U - TI) < 0.015


def test_alphaepsilon_of_the_paper_case(made):
    """The Mann level for TI 0.2, L 36.5 m is above the infinite-domain 0.338 = 2.56/(0.688 L^2/3)
    because the box resolves only k1 in [2 pi / 2304 m, pi / 4.5 m]: hipersim's scale_TI."""
    infinite = (TI * U) ** 2 / (0.688 * L ** (2 / 3))
    assert infinite == pytest.approx(0.338, abs=1e-3)
    assert infinite < made.metadata["alphaepsilon"] < 1.2 * infinite  # 0.378 here


def test_u_spectrum_follows_von_karman(made):
    """Periodogram along x averaged over the 32 x 32 lateral points vs F_1 (two-sided density).

    Band k1 L in [1.5, 15]: below, bins hold few wavenumbers and the finite lateral extent (4 L)
    matters; above 15 (0.6 of Nyquist) the compensation of the unresolved k2, k3 drifts (ratio
    0.95 at Nyquist). Measured over seeds 1-20: band mean ratio 0.990 (sd 0.005, range
    0.977-0.998); five log bins: means 1.007 0.998 0.996 0.992 0.981, sd 0.049 0.025 0.012 0.008
    0.005. Bounds: band 0.05; bins 4 sd plus 2 %.
    """
    u = made.box.u.astype(np.float64)
    nx, dx = u.shape[0], made.box.dx
    k = 2 * np.pi * np.arange(nx // 2 + 1) / (nx * dx)
    spectrum = dx / (2 * np.pi * nx) * np.mean(np.abs(np.fft.rfft(u, axis=0)) ** 2, axis=(1, 2))
    model = von_karman_u_spectrum(k, made.metadata["alphaepsilon"], L)
    band = (k * L >= 1.5) & (k * L <= 15.0)
    assert np.mean(spectrum[band] / model[band]) == pytest.approx(1.0, abs=0.05)
    edges = np.geomspace(1.5, 15.0, 6) / L
    tolerance = [0.22, 0.12, 0.07, 0.055, 0.04]
    for lo, hi, tol in zip(edges[:-1], edges[1:], tolerance, strict=True):
        inside = (k >= lo) & (k < hi)
        assert np.mean(spectrum[inside] / model[inside]) == pytest.approx(1.0, abs=tol)


def test_seed_reproducible_and_distinct():
    grid = BoxGrid(64, 8, 8, 4.0, 4.0, 4.0, -14.0, 80.0)
    a = generate_mann_box(grid, U, TI, seed=5).box
    b = generate_mann_box(grid, U, TI, seed=5).box
    c = generate_mann_box(grid, U, TI, seed=6).box
    assert np.array_equal(a.u, b.u) and np.array_equal(a.w, b.w)  # one core, sequential RNG
    assert not np.array_equal(a.u, c.u)


@pytest.mark.parametrize("scaling", sorted(TI_SCALINGS))
def test_every_ti_scaling(scaling):
    grid = BoxGrid(128, 16, 16, 4.0, 4.0, 4.0, -30.0, 70.0)
    made = generate_mann_box(grid, U, TI, seed=2, ti_scaling=scaling, gamma=3.9,
                             length_scale=33.6, high_frequency_compensation=0)
    ti = float(np.std(made.box.u, dtype=np.float64)) / U
    if scaling == "box":
        assert ti == pytest.approx(TI, rel=1e-5)  # exact by construction; float32 rounding
    else:
        # a small box (512 m = 15 L): scatter about 4x that of the fixture's box, no HFC bias -3%
        assert ti == pytest.approx(TI, abs=0.05)
    assert made.metadata["ti_scaling"] == scaling and made.metadata["gamma"] == 3.9


def test_every_high_frequency_compensation():
    grid = BoxGrid(32, 8, 8, 4.0, 4.0, 4.0, -14.0, 80.0)
    for hfc in (0, 1, 2):
        made = generate_mann_box(grid, U, TI, seed=1, high_frequency_compensation=hfc)
        assert made.metadata["high_frequency_compensation"] == hfc
        assert np.isfinite(made.box.u).all()


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"ti_scaling": "exact"}, "allowed: ['box', 'spectrum']"),
        ({"high_frequency_compensation": 3}, "allowed: 0, 1, 2"),
        ({"seed": -1}, "seed"),
        ({"length_scale": 0.0}, "length_scale"),
        ({"gamma": -1.0}, "gamma"),
    ],
)
def test_bad_generation_arguments(kwargs, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
        generate_mann_box(BoxGrid(32, 8, 8, 4.0, 4.0, 4.0, 0.0, 0.0), U, TI, **kwargs)
