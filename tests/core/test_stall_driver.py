"""The pitching-airfoil driver: Oye against its closed-form lag; options; ``vawt stall``."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from vawt.cli.stall import main
from vawt.errors import InputError
from vawt.polars import AirfoilTable, build_polar
from vawt.stall_driver import PitchingMotion, run_pitching

DATA = Path(__file__).parent.parent / "data" / "openfast_ua_redfreq"
SLOPE = 2.0 * np.pi  # [1/rad]
SIGMA = 0.5  # the Oye separation the synthetic section holds between 12 and 40 deg


def _kirchhoff_ratio(s):
    return ((1.0 + math.sqrt(1.0 - s)) / 2.0) ** 2  # (R 2.14): C_L / (slope alpha)


def _synthetic_section():
    """C_L = 2 pi alpha to 10 deg; 2 pi r alpha, r = ratio(SIGMA), from 12 to 40 deg (odd).

    On the attached part the Oye model's quasi-steady separation is 0, on the second part
    exactly SIGMA (R 2.19); the slope search (2-10 deg) finds 2 pi; beyond 40 deg the lift
    falls to 0 at 90 deg, so that alpha_FS lies beyond the driven range.
    """
    r = _kirchhoff_ratio(SIGMA)
    a = np.radians([0.0, 10.0, 12.0, 40.0, 90.0, 180.0])
    cl = np.array([0.0, SLOPE * a[1], SLOPE * r * a[2], SLOPE * r * a[3], 0.0, 0.0])
    alpha = np.concatenate([-a[:0:-1], a])
    table = AirfoilTable(1e6, alpha, np.concatenate([-cl[:0:-1], cl]),
                         np.full(alpha.shape, 0.01), np.zeros(alpha.shape))
    return build_polar("synthetic", "synthetic section", [table], np.inf)


@pytest.mark.parametrize("mean_deg, sigma", [(5.0, 0.0), (25.0, SIGMA)],
                         ids=["attached", "partly separated"])
def test_oye_through_the_driver_is_the_closed_form_lag(mean_deg, sigma):
    # Pitching about the three-quarter chord, |V| = U exactly, so tau = 3.7 c / U is constant;
    # with s_q = sigma over the whole motion the lag (R 2.20) has the closed form
    # s(t) = sigma (1 - exp(-(t + dt) / tau)) (the model starts at rest one step before the
    # first sample, see vawt.stall_driver), and C_L = 1/4 slope alpha (1 + sqrt(1 - s))^2.
    motion = PitchingMotion(alpha_mean=math.radians(mean_deg), alpha_amplitude=math.radians(4),
                            reduced_frequency=0.05, chord=0.5, speed=20.0, pitch_axis=0.75,
                            cycles=2, steps_per_cycle=100)
    run = run_pitching(_synthetic_section(), "oye", motion, reynolds=1e6)
    np.testing.assert_allclose(run.speed, 20.0, rtol=1e-14)
    tau = 3.7 * 0.5 / 20.0
    s = sigma * (1.0 - np.exp(-(run.time + motion.time_step) / tau))
    expected = 0.25 * SLOPE * run.angle_of_attack * (1.0 + np.sqrt(1.0 - s)) ** 2
    # The model's exact update against the closed form: round-off only.
    np.testing.assert_allclose(run.cl, expected, rtol=1e-9)
    np.testing.assert_allclose(run.cd, 0.01, rtol=1e-12)  # Oye: drag stays static
    if sigma:  # the lag is visible: early lift well above the settled one
        assert run.cl[0] / run.angle_of_attack[0] > 1.2 * SLOPE * _kirchhoff_ratio(SIGMA)


@pytest.mark.parametrize(
    "field, value",
    [("chord", -1.0), ("reduced_frequency", 0.0), ("steps_per_cycle", 19), ("speed", 0.0),
     ("pitch_axis", 1.5), ("cycles", 0), ("alpha_amplitude", -0.1)],
)
def test_driver_options_out_of_range_are_refused(field, value):
    base = dict(alpha_mean=0.1, alpha_amplitude=0.05, reduced_frequency=0.1, chord=1.0,
                speed=10.0)
    with pytest.raises(InputError) as err:
        PitchingMotion(**{**base, field: value})
    assert err.value.field == field


def _args(tmp_path, *extra, model="beddoes_leishman"):
    return [str(DATA / "DU21_A17.dat"), "--model", model, "--alpha-mean", "7.5",
            "--alpha-amplitude", "2", "--reduced-frequency", "0.27489", "--chord", "3.5",
            "--speed", "40", "--pitch-axis", "0.5", "--out", str(tmp_path / "loop.csv"), *extra]


@pytest.mark.parametrize("model", ["beddoes_leishman", "oye", "none"])
def test_vawt_stall_writes_the_csv_and_the_plot(tmp_path, model):
    assert main(_args(tmp_path, "--plot", str(tmp_path / "loop.png"), model=model)) == 0
    with open(tmp_path / "loop.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time", "angle_of_attack", "cl", "cd", "cm"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (60, 5) and np.isfinite(data).all()
    assert 0.09 < data[:, 1].min() < data[:, 1].max() < 0.17  # 7.5 +- 2 deg (and pitch rate)
    assert (tmp_path / "loop.png").stat().st_size > 10_000


def test_vawt_stall_bad_input(tmp_path, capsys):
    assert main(_args(tmp_path, model="leishman")) == 2
    err = capsys.readouterr().err
    assert "beddoes_leishman" in err and "oye" in err and "none" in err
    bad = _args(tmp_path)
    bad[bad.index("--chord") + 1] = "-3.5"
    assert main(bad) == 2
    assert "chord" in capsys.readouterr().err
    assert main(_args(tmp_path, "--steps-per-cycle", "19")) == 2
    assert "steps_per_cycle" in capsys.readouterr().err
    assert main(_args(tmp_path, "--mach", "0.5")) == 2
    assert "mach" in capsys.readouterr().err
    missing = _args(tmp_path)
    missing[0] = str(tmp_path / "nothing.dat")
    assert main(missing) == 2
    assert "nothing.dat" in capsys.readouterr().err
    missing[0] = str(tmp_path)  # a folder given for the file
    assert main(missing) == 2
    assert "is a folder, not an airfoil file" in capsys.readouterr().err


class _StopAfter:
    """A stop flag that turns true at its n-th reading (the driver reads it after each step)."""

    def __init__(self, n):
        self.n, self.reads = n, 0

    def __bool__(self):
        self.reads += 1
        return self.reads >= self.n


def test_a_stop_flag_ends_the_run_with_the_steps_so_far():
    polar = _synthetic_section()
    motion = PitchingMotion(alpha_mean=math.radians(5.0), alpha_amplitude=math.radians(2.0),
                            reduced_frequency=0.1, chord=1.0, speed=10.0, pitch_axis=0.75,
                            cycles=2, steps_per_cycle=60)
    full = run_pitching(polar, "oye", motion)
    part = run_pitching(polar, "oye", motion, stop=_StopAfter(17))
    assert part.time.size == 17 and full.time.size == 120
    for name in ("time", "angle_of_attack", "cl", "cd", "cm"):  # the same steps, exactly
        assert np.array_equal(getattr(part, name), getattr(full, name)[:17]), name
