"""Figures of a run, written as PNG files: the overview, its spectra, and every recorded signal.

* ``time_series.png``: one panel per quantity an engineer reads first (wind, rotor speed, power,
  thrust, torque, surge, waves), forces in kN, torques in MN m, powers in MW; the loads' means
  over whole revolutions drawn over their once- and twice-per-revolution band; a title naming
  the system, the wind and the duration.
* ``spectra.png``: Welch spectra of those quantities after the system's settling time (written on
  the figure), with the natural frequencies and the rotor's 1P and 2P marked, and a note naming
  the modes the record is too short to show.
* ``signals/<Component>.png``: every recorded signal of each component, one panel each.

Spectra are one-sided power spectral densities from :func:`scipy.signal.welch` (Hann window,
50 % overlap, mean removed) on log-log axes; their unit is the signal's unit squared per hertz.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from scipy.signal import welch

from vawt_cosim.plot_data import (
    PERIODS_PER_SEGMENT,
    display_unit,
    resolvable,
    revolution_angle,
    revolution_means,
    settling_time,
    system_modes,
)
from vawt_cosim.recorder import Results

#: Overview panels: (quantity, variables drawn in it, revolution means drawn).
PANELS = (
    ("wind speed", ("wind_speed", "rotor_mean_wind_speed"), False),
    ("rotor speed", ("rotor_speed",), True),
    ("power", ("aero_power", "electrical_power"), True),
    ("thrust", ("thrust",), True),
    ("torque", ("aero_torque", "generator_torque"), True),
    ("surge", ("surge_position",), False),
    ("wave elevation", ("wave_elevation",), False),
)
#: Variables whose spectra are drawn, when recorded and not constant.
SPECTRUM_VARIABLES = ("rotor_mean_wind_speed", "wind_speed", "rotor_speed", "thrust",
                      "aero_torque", "surge_position", "wave_elevation", "wave_force")
#: variables plotted by default when present (kept for callers of :func:`choose_signals`)
PLOT_VARIABLES = tuple(v for _, names, _ in PANELS for v in names)
#: signals plotted when none of :data:`PLOT_VARIABLES` was recorded
MAX_DEFAULT_SIGNALS = 6
#: Folder of the per-component figures.
SIGNALS_FOLDER = "signals"
_DPI = 110


def spectrum(x: np.ndarray, step_size: float, segment_length: int | None = None):
    """One-sided power spectral density by Welch's method.

    Parameters
    ----------
    x : numpy.ndarray
        Samples at a uniform spacing, in the signal's unit ``U``.
    step_size : float
        Sample spacing [s].
    segment_length : int, optional
        Samples per segment; default :func:`default_segment`.

    Returns
    -------
    frequency : numpy.ndarray
        [Hz], from 0 to the Nyquist frequency ``1 / (2 step_size)``.
    psd : numpy.ndarray
        [U^2/Hz]; ``sum(psd) * df`` is the variance of ``x``.
    """
    x = np.asarray(x, dtype=float)
    if segment_length is None:
        segment_length = default_segment(len(x))
    return welch(x, fs=1.0 / step_size, nperseg=min(segment_length, len(x)), detrend="constant")


def default_segment(samples: int) -> int:
    """Welch segment length: the largest power of two not above half the record, so that about
    three half-overlapping segments are averaged."""
    return 2 ** max(1, int(math.log2(max(samples // 2, 2))))


def record_needed(frequency: float, step_size: float) -> float:
    """Shortest record [s] whose :func:`default_segment` resolves ``frequency`` [Hz]."""
    samples = 2 ** math.ceil(math.log2(PERIODS_PER_SEGMENT / (frequency * step_size)))
    return 2 * samples * step_size


def choose_signals(results: Results, variables: Sequence[str] = PLOT_VARIABLES) -> list[str]:
    """Signals to plot: every recorded signal of each name in ``variables``, in that order,
    else (none recorded) the first :data:`MAX_DEFAULT_SIGNALS` signals."""
    chosen = [name for v in variables for name in results.find(v)]
    return chosen or results.names()[:MAX_DEFAULT_SIGNALS]


def _figure(n: int, width: float = 9.0):
    # matplotlib's Figure without pyplot: no backend is selected, nothing global changes
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, 1.8 * n + 1.2))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    return fig, axes[:, 0]


#: Fixed parts of the stacked-panel layout [in]: the right margin, the gap between panels (a
#: panel's title), the x axis's tick labels and label under the last panel, one line of 9 pt
#: title or 7 pt note, and per character of a y tick label (10 pt DejaVu Sans digits are 0.088 in
#: wide) with the ticks, the 8 pt y label and their pads.
_RIGHT, _GAP, _XAXIS, _TITLE_LINE, _NOTE_LINE = 0.15, 0.3, 0.5, 0.17, 0.12
_TICK_CHAR, _YAXIS = 0.088, 0.42


def _stack_layout(fig, axes, title_lines: int = 1, note_lines: int = 0) -> None:
    """Margins and gaps of a column of panels, in inches, from what the panels hold.

    In place of ``Figure.tight_layout``, which measures every text of the figure by drawing it
    (about half of the plots' time, measured): the left margin comes from the longest y tick
    label of any panel (formatted by the axis's own formatter at its own ticks, which needs no
    drawing); everything else is fixed, since the panels carry the same kinds of text (a title
    above each, shared x tick labels under the last one).
    """
    width, height = fig.get_size_inches()
    longest = 1
    for ax in axes:
        low, high = ax.get_ylim()
        ticks = [t for t in ax.get_yticks() if low <= t <= high]
        labels = ax.yaxis.get_major_formatter().format_ticks(ticks) if ticks else [""]
        # mathtext labels of log axes ("$\\mathdefault{10^{-3}}$") are about 4 characters wide
        longest = max(longest, *(4 if "$" in t else len(t) for t in labels))
    left = _YAXIS + _TICK_CHAR * longest
    top = 0.12 + _TITLE_LINE * title_lines + _GAP
    bottom = _XAXIS + (_NOTE_LINE * note_lines + 0.1 if note_lines else 0.0)
    n = len(axes)
    panel = (height - top - bottom - _GAP * (n - 1)) / n
    fig.subplots_adjust(left=left / width, right=1.0 - _RIGHT / width, top=1.0 - top / height,
                        bottom=bottom / height, hspace=_GAP / panel if panel > 0 else 0.2)


def _duration(results: Results) -> float:
    return float(results.time[-1] - results.time[0]) if len(results.time) > 1 else 0.0


def _step(results: Results) -> float:
    return _duration(results) / (len(results.time) - 1)


def wind_text(results: Results, parameters: Mapping | None = None) -> str:
    """The wind of a run in a few words: uniform or turbulent, mean, over-the-rotor statistics."""
    parameters = parameters or {}
    boxes = [str(v) for p in parameters.values() for k, v in p.items()
             if k == "turbulence_file" and v]
    rotor = results.find("rotor_mean_wind_speed")
    wind = results.find("wind_speed")
    parts = []
    if wind:
        w = results[wind[0]]
        if np.ptp(w) == 0:
            parts.append(f"{w[0]:.3g} m/s")
        else:
            parts.append(f"{np.mean(w):.3g} m/s mean, {np.min(w):.3g}-{np.max(w):.3g} m/s")
    if boxes:
        box = Path(boxes[0])
        parts.append(f"turbulence box '{box.parent.name if box.suffix else box.name}'")
        if rotor:
            r = results[rotor[0]]
            parts.append(f"rotor-mean wind {np.mean(r):.3g} m/s, std {np.std(r):.2g} m/s")
    elif wind:
        parts.append("uniform")
    return "wind " + ", ".join(parts) if parts else "wind not recorded"


def run_title(results: Results, system: str | None = None,
              parameters: Mapping | None = None) -> str:
    """``"<system>: wind ...; <T> s simulated, step <h> s"`` (and "stopped early" if so)."""
    head = f"{system}: " if system else ""
    duration = _duration(results)
    text = (f"{head}{wind_text(results, parameters)}; {duration:g} s simulated, "
            f"step {_step(results):g} s" if len(results.time) > 1 else head)
    return text + ("" if results.complete else " (stopped early)")


def _panel(ax, results: Results, names, means: bool, angle, settle: float) -> None:
    values = np.concatenate([results[n] for n in names])
    factor, unit = display_unit(results.units.get(names[0], ""), values)
    keep = results.time >= results.time[0] + settle
    for i, name in enumerate(names):
        y = results[name] / factor
        colour = f"C{i}"
        stats = f"mean {np.mean(y[keep]):.4g}, std {np.std(y[keep]):.3g}" if keep.any() else ""
        revs = revolution_means(results.time, y, angle) if means and angle is not None else None
        ax.plot(results.time, y, lw=0.6, color=colour, alpha=0.45 if revs else 1.0,
                label=f"{name} ({stats})" if stats else name)
        if revs is not None:
            ax.plot(revs[0], revs[1], lw=1.6, color=colour, marker="." if len(revs[0]) < 60
                    else None, ms=3, label=f"{name.split('.', 1)[1]}: revolution means")
    ax.set_ylabel(f"[{unit}]" if unit else "", fontsize=8)
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6.5, loc="best", framealpha=0.7)


def plot_time_series(results: Results, names: Sequence[str], path, *, title: str = "",
                     settle: float = 0.0) -> Path:
    """The overview: the :data:`PANELS` that ``names`` fill (else one panel per name)."""
    angle = revolution_angle(results)
    chosen = set(names)
    panels, placed = [], set()
    for quantity, variables, means in PANELS:
        group = [n for v in variables for n in results.find(v) if n in chosen]
        placed.update(group)  # a duplicate dropped below (uniform rotor-mean wind) stays placed
        if quantity == "wind speed" and len(group) > 1:
            group = _distinct(results, group)
        if group:
            panels.append((quantity, group, means))
    panels += [(n, [n], False) for n in names if n not in placed]
    fig, axes = _figure(len(panels))
    for ax, (quantity, group, means) in zip(axes, panels, strict=True):
        _panel(ax, results, group, means, angle, settle)
        ax.set_title(quantity, fontsize=8, loc="left", pad=2)
    axes[-1].set_xlabel("time [s]")
    if settle > 0:
        for ax in axes:
            ax.axvline(results.time[0] + settle, color="0.4", lw=0.8, ls=":")
        axes[0].annotate("statistics after the dotted line", (0.995, 1.02),
                         xycoords="axes fraction", ha="right", va="bottom", fontsize=7)
    fig.suptitle(title, fontsize=9)
    _stack_layout(fig, axes)
    fig.savefig(path, dpi=_DPI)
    return Path(path)


def _distinct(results: Results, names):
    """Drop signals that equal an earlier one (the rotor-mean wind in uniform inflow)."""
    kept = []
    for n in names:
        if not any(np.allclose(results[n], results[k], rtol=1e-9, atol=1e-12) for k in kept):
            kept.append(n)
    return kept


def plot_spectra(results: Results, names: Sequence[str], path, transient: float = 0.0, *,
                 title: str = "", reason: str = "", modes: Sequence = ()) -> Path:
    """Welch spectra of ``names`` after ``transient`` [s] on log-log axes into the PNG ``path``.

    Parameters
    ----------
    transient : float
        Initial time [s] left out of the spectra (start-up).
    reason : str
        How ``transient`` was chosen, written on the figure.
    modes : sequence of (str, float)
        Frequencies [Hz] to mark; those a segment cannot resolve are named in a note instead.
    """
    keep = results.time >= results.time[0] + transient
    dt = _step(results)
    samples = int(keep.sum())
    segment = min(default_segment(samples), samples)
    seg_time = segment * dt
    shown = [m for m in modes if resolvable(m[1], seg_time) and m[1] < 0.5 / dt]
    hidden = [m for m in modes if not resolvable(m[1], seg_time)]
    constant = [n for n in names if np.ptp(results[n][keep]) == 0] if samples else list(names)
    names = [n for n in names if n not in constant] or list(names[:1])
    fig, axes = _figure(len(names))
    for ax, name in zip(axes, names, strict=True):
        factor, unit = display_unit(results.units.get(name, ""), results[name])
        f, p = spectrum(results[name][keep] / factor, dt, segment)
        positive = (f > 0) & (p > 0)
        if positive.any():
            ax.loglog(f[positive], p[positive], lw=0.8)
        else:
            ax.text(0.5, 0.5, "constant signal", transform=ax.transAxes, ha="center")
            ax.set_xscale("log")
        for i, (label, fm) in enumerate(shown):
            ax.axvline(fm, color=f"C{i + 1}", lw=0.8, ls="--", alpha=0.8,
                       label=f"{label} {fm:.3g} Hz")
        ax.set_title(name, fontsize=8, loc="left", pad=2)
        squared = f"({unit})²" if any(c in unit for c in "/ ") else f"{unit}²"
        ax.set_ylabel(f"[{squared}/Hz]" if unit else "[1/Hz]", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    if shown:
        axes[0].legend(fontsize=6.5, loc="best", framealpha=0.7)
    axes[-1].set_xlabel("frequency [Hz]")
    notes = [f"{reason}; Welch (Hann), segments of {seg_time:g} s, "
             f"df = {1 / seg_time:.3g} Hz" if samples > 1 else reason]
    for label, fm in hidden:
        notes.append(f"record too short for {label} {fm:.3g} Hz: needs "
                     f"{record_needed(fm, dt):g} s after the settling time "
                     f"(has {max(samples - 1, 0) * dt:g} s)")
    if constant:
        notes.append("constant, not drawn: " + ", ".join(constant))
    fig.suptitle(title, fontsize=9)
    fig.text(0.01, 0.005, "\n".join(notes), fontsize=7, va="bottom")
    _stack_layout(fig, axes, note_lines=len(notes))
    fig.savefig(path, dpi=_DPI)
    return Path(path)


def plot_component(results: Results, component: str, path, *, title: str = "") -> Path:
    """Every recorded signal of ``component``, one panel each, into the PNG ``path``."""
    names = [n for n in results.names() if n.split(".", 1)[0] == component]
    fig, axes = _figure(len(names), width=8.0)
    for ax, name in zip(axes, names, strict=True):
        factor, unit = display_unit(results.units.get(name, ""), results[name])
        ax.plot(results.time, results[name] / factor, lw=0.7)
        ax.set_title(name, fontsize=8, loc="left", pad=2)
        ax.set_ylabel(f"[{unit}]" if unit else "", fontsize=8)
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{component}: every recorded signal" + (f"\n{title}" if title else ""),
                 fontsize=9)
    _stack_layout(fig, axes, title_lines=2 if title else 1)
    fig.savefig(path, dpi=_DPI)
    return Path(path)


def write_plots(results: Results, out_dir, names: Sequence[str] | None = None,
                transient: float | None = None, *, system: str | None = None,
                parameters: Mapping | None = None, components: bool = True) -> list[Path]:
    """Write ``time_series.png``, ``spectra.png`` and ``signals/<Component>.png``.

    Parameters
    ----------
    names : sequence of str, optional
        Signals of the overview and the spectra; default :func:`choose_signals`.
    transient : float, optional
        Initial time [s] left out of the spectra and the statistics; default
        :func:`vawt_cosim.plot_data.settling_time` of the system's ``parameters``.
    system : str, optional
        System name for the titles.
    parameters : mapping, optional
        ``{component: {parameter: value}}`` (:func:`vawt_cosim.run_info.system_parameters`):
        natural frequencies, damping ratios, the turbulence file.
    components : bool
        Also write the per-component figures.

    Returns
    -------
    list of pathlib.Path
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = list(names) if names else choose_signals(results)
    if not names or len(results.time) < 4:
        return []
    parameters = parameters or {}
    settle = settling_time(parameters, _duration(results), transient)
    title = run_title(results, system, parameters)
    spectral = [n for v in SPECTRUM_VARIABLES for n in results.find(v) if n in names]
    spectral = _distinct(results, spectral) or names
    written = [
        plot_time_series(results, names, out_dir / "time_series.png", title=title,
                         settle=settle.time),
        plot_spectra(results, spectral, out_dir / "spectra.png", settle.time, title=title,
                     reason=settle.reason,
                     modes=system_modes(parameters, results, settle.time)),
    ]
    if components:
        folder = out_dir / SIGNALS_FOLDER
        folder.mkdir(exist_ok=True)
        for comp in dict.fromkeys(n.split(".", 1)[0] for n in results.names()):
            written.append(plot_component(results, comp, folder / f"{comp}.png", title=title))
    return written
