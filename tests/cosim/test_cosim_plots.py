"""Spectra, what the plots show (units, revolution means, settling time, modes) and plot files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vawt_cosim.plot_data import (
    display_unit,
    resolvable,
    revolution_angle,
    revolution_means,
    settling_time,
    system_modes,
)
from vawt_cosim.plots import (
    SIGNALS_FOLDER,
    choose_signals,
    default_segment,
    record_needed,
    run_title,
    spectrum,
    write_plots,
)
from vawt_cosim.recorder import Results


def test_spectrum_peak_and_variance():
    """A sine of amplitude A has its peak at its frequency and carries variance A^2/2.

    The peak may fall in the neighbouring bin (Hann window), hence one bin of tolerance.  The
    integral of Welch's density equals the variance to within the window's leakage at the ends
    of the frequency axis, under 2 % for a sine far from 0 and Nyquist.
    """
    dt, f0, amplitude = 0.05, 0.73, 3.0
    t = np.arange(12001) * dt
    f, p = spectrum(amplitude * np.sin(2 * np.pi * f0 * t) + 10.0, dt)
    df = f[1] - f[0]
    assert abs(f[np.argmax(p)] - f0) <= df
    assert np.isclose(np.sum(p) * df, amplitude**2 / 2, rtol=0.02)
    assert f[-1] == 1 / (2 * dt)


def test_choose_signals_prefers_named_variables():
    time = np.arange(5.0)
    signals = {k: time for k in ("Platform.surge_position", "Rotor.thrust", "Rotor.azimuth",
                                 "Wind.wind_speed")}
    results = Results(time, signals)
    assert choose_signals(results) == ["Wind.wind_speed", "Rotor.thrust",
                                       "Platform.surge_position"]
    other = Results(time, {"A.x": time, "B.y": time})
    assert choose_signals(other) == ["A.x", "B.y"]


@pytest.mark.parametrize(("unit", "peak", "factor", "text"), [
    ("N", 6.0e5, 1e3, "kN"),          # the 130 m rotor's thrust
    ("N.m", 5.0e6, 1e6, "MN m"),      # its torque
    ("W", 3.5e6, 1e6, "MW"),
    ("N", 0.5, 1.0, "N"),             # below 1: no prefix
    ("m/s", 8.0e3, 1.0, "m/s"),       # kinematic units keep theirs
    ("m/s2", 0.2, 1.0, "m/s²"),
])
def test_display_unit(unit, peak, factor, text):
    assert display_unit(unit, [0.0, -peak, peak / 2]) == (factor, text)


def _rotor(samples_per_revolution=100, revolutions=6, dt=0.05):
    """A rotor at constant speed whose revolution takes an exact number of samples."""
    n = samples_per_revolution * revolutions + 37  # an incomplete last revolution
    time = np.arange(n) * dt
    omega = 2 * np.pi / (samples_per_revolution * dt)
    psi = omega * time + 0.3
    return time, omega, psi


def test_revolution_means_remove_the_2p_band():
    """Over a revolution of N equally spaced samples, sin(2 psi) sums to zero (a discrete
    Fourier sum), so the revolution means of c + A sin(2 psi) are c to rounding; the incomplete
    last revolution is left out and each mean sits at the middle of its revolution."""
    time, omega, psi = _rotor()
    values = 612.0 + 250.0 * np.sin(2 * psi)
    from_azimuth = Results(time, {"R.azimuth": psi % (2 * np.pi), "R.thrust": values})
    angle = revolution_angle(from_azimuth)
    mid, mean = revolution_means(time, values, angle)
    assert len(mean) == 6
    assert np.allclose(mean, 612.0, rtol=0, atol=1e-10)
    assert np.allclose(mid, (np.arange(6) * 100 + 49.5) * 0.05)
    # the same revolutions from the integral of the rotor speed (exact for a constant speed)
    from_speed = Results(time, {"G.rotor_speed": np.full(time.size, omega)})
    mid2, mean2 = revolution_means(time, values, revolution_angle(from_speed))
    assert np.allclose(mean2, 612.0, rtol=0, atol=1e-8)  # trapezoid sums of a constant
    assert np.allclose(mid2, mid)
    assert revolution_angle(Results(time, {"A.x": values})) is None


def test_settling_time_from_the_platform():
    """3 / (zeta 2 pi f_n): 318.3 s for the paper's platform (0.03 Hz, 5 %)."""
    parameters = {"Platform": {"natural_frequency": 0.03, "damping_ratio": 0.05},
                  "Rotor": {"turbine": "x"}}
    expected = 3 / (0.05 * 2 * math.pi * 0.03)
    assert math.isclose(settling_time(parameters, 1800.0).time, expected)
    short = settling_time(parameters, 600.0)
    assert short.time == 300.0 and "too short" in short.reason
    assert settling_time(parameters, 600.0, given=12.0).time == 12.0
    assert settling_time({"A": {}}, 600.0).time == 0.0


def test_modes_and_the_record_they_need():
    """A Welch segment resolves f when it holds 3 periods; record_needed gives the record whose
    default segment does so, and half of that record does not."""
    assert resolvable(0.03, 102.4) and not resolvable(0.03, 12.8)
    dt = 0.05
    for f in (0.03, 0.2, 1.7):
        need = record_needed(f, dt)
        assert resolvable(f, default_segment(round(need / dt)) * dt)
        assert not resolvable(f, default_segment(round(need / dt / 2)) * dt)
    time, omega, _ = _rotor()
    results = Results(time, {"G.rotor_speed": np.full(time.size, omega)})
    modes = dict(system_modes({"P": {"natural_frequency": 0.2}}, results))
    assert modes == {"f_n P": 0.2, "1P": pytest.approx(0.2), "2P": pytest.approx(0.4)}


def test_plots_written_with_units(tmp_path):
    time = np.arange(400) * 0.05
    results = Results(time, {"Wind.wind_speed": np.full(400, 8.0),
                             "Rotor.thrust": 6e5 + 1e5 * np.sin(time),
                             "Rotor.azimuth": (0.7 * time) % (2 * np.pi)},
                      {"Wind.wind_speed": "m/s", "Rotor.thrust": "N", "Rotor.azimuth": "rad"})
    assert results.label("Rotor.thrust") == "Rotor.thrust [N]"
    paths = write_plots(results, tmp_path, system="loop",
                        parameters={"P": {"natural_frequency": 0.03, "damping_ratio": 0.05}})
    assert [p.name for p in paths] == ["time_series.png", "spectra.png", "Wind.png", "Rotor.png"]
    assert paths[2].parent.name == SIGNALS_FOLDER
    assert all(p.stat().st_size > 1000 for p in paths)
    assert run_title(results, "loop") == "loop: wind 8 m/s, uniform; 19.95 s simulated, step 0.05 s"


def test_uniform_rotor_mean_wind_is_not_drawn_twice(tmp_path, monkeypatch):
    """In uniform inflow the rotor-mean wind equals the wind: one line in the wind panel, no
    panel of its own."""
    from vawt_cosim import plots

    drawn = []
    monkeypatch.setattr(plots, "_panel", lambda ax, results, names, *a: drawn.append(names))
    time = np.arange(100) * 0.05
    results = Results(time, {"W.wind_speed": np.full(100, 8.0),
                             "R.rotor_mean_wind_speed": np.full(100, 8.0),
                             "R.thrust": np.sin(time)})
    plots.plot_time_series(results, choose_signals(results), tmp_path / "t.png")
    assert drawn == [["W.wind_speed"], ["R.thrust"]]


def test_warnings_logged_once_without_the_log_prefixes():
    from vawt_cosim.run_info import warnings_logged

    text = "[WARNING] logStatusWarning: VawtRotor 'VawtRotor': box.json repeats after 600 s"
    results = Results(np.arange(3.0), {}, messages={
        "VawtRotor": [text, text, "[ERROR] logStatusError: other"], "Gen": []})
    assert warnings_logged(results) == ["warning from VawtRotor: box.json repeats after 600 s"]


def test_layout_keeps_every_text_inside_and_apart(tmp_path, monkeypatch):
    """The fixed stacked-panel layout (``_stack_layout``, in place of tight_layout) leaves room
    for what the panels hold: with y tick labels of eight characters (no unit to scale them),
    a log axis, a two-line title and notes under the spectra, every text lies inside the figure,
    the panels' texts (titles, tick labels, axis labels) do not overlap each other, the title
    lies above the first panel and the notes below the last. Measured on the drawn figure, so
    a margin too small for the labels fails."""
    from matplotlib.figure import Figure

    figures = []
    save = Figure.savefig
    monkeypatch.setattr(Figure, "savefig", lambda fig, *a, **k: (figures.append(fig),
                                                                 save(fig, *a, **k)))
    time = np.arange(2000) * 0.05
    results = Results(time, {"W.wind_speed": 8.0 + np.sin(time),
                             "R.thrust": -1.25e6 + 2e5 * np.sin(0.7 * time),
                             "R.count": 10.0 ** (3 + np.sin(time)),
                             "P.surge_position": 0.5 * np.sin(0.2 * time)},
                      {"W.wind_speed": "m/s", "P.surge_position": "m"})
    write_plots(results, tmp_path, system="layout",
                parameters={"P": {"natural_frequency": 0.03, "damping_ratio": 0.05}})
    assert len(figures) == 5  # overview, spectra, three components
    for fig in figures:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        renderer = FigureCanvasAgg(fig).get_renderer()
        fig.draw(renderer)
        page = fig.bbox
        boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
        texts = [t.get_window_extent(renderer) for t in fig.texts if t.get_text()]
        for box in boxes + texts:  # inside the figure, to a pixel
            assert box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1, (box, page)
            assert box.y0 >= page.y0 - 1 and box.y1 <= page.y1 + 1, (box, page)
        for upper, lower in zip(boxes[:-1], boxes[1:], strict=True):  # top to bottom, apart
            assert upper.y0 >= lower.y1, (upper, lower)
        title = fig._suptitle.get_window_extent(renderer)
        assert title.y0 >= boxes[0].y1
        for note in (t for t in fig.texts if t is not fig._suptitle and t.get_text()):
            assert note.get_window_extent(renderer).y1 <= boxes[-1].y0
