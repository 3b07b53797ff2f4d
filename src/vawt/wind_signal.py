"""Mean wind speed as a signal of time: constant, a step, or a table read from a CSV file.

The signal is chosen by name through :data:`MODES`:

- ``constant``: U(t) = wind_speed_start
- ``step``: U(t) = wind_speed_start for t < step_time, wind_speed_end for t >= step_time
- ``csv``: U(t) linearly interpolated in a table (time, wind_speed); outside the table the first
  or last value is held.

:func:`load_csv` is the one reader of wind-speed tables; it validates strictly and every error
names the file, the line and what is allowed.
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vawt.errors import InputError

#: Signal modes, by name.
MODES = ("constant", "step", "csv")
#: Columns a wind-speed CSV file must have (others are ignored).
CSV_COLUMNS = ("time", "wind_speed")


@dataclass(frozen=True)
class WindSignal:
    """A mean-wind-speed signal (built by :func:`build_signal`).

    Parameters
    ----------
    mode : str
        One of :data:`MODES`.
    wind_speed_start, wind_speed_end : float
        Speeds before and after the step [m/s] (``constant`` uses the first).
    step_time : float
        Time of the step [s].
    times, speeds : numpy.ndarray
        Table for ``csv`` [s], [m/s] (empty otherwise); times strictly increasing.
    """

    mode: str
    wind_speed_start: float
    wind_speed_end: float
    step_time: float
    times: np.ndarray
    speeds: np.ndarray


def build_signal(mode="constant", wind_speed_start=8.0, wind_speed_end=8.0, step_time=0.0,
                 table=None) -> WindSignal:
    """Build a signal.

    Parameters
    ----------
    mode : str
        One of :data:`MODES`.
    wind_speed_start : float
        U [m/s] (``constant``), or before the step (``step``).
    wind_speed_end : float
        U [m/s] from ``step_time`` on (``step``).
    step_time : float
        Time of the step [s] (``step``).
    table : tuple of numpy.ndarray, optional
        (times [s], speeds [m/s]) for ``csv``, e.g. from :func:`load_csv`.

    Returns
    -------
    WindSignal
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    for name, value in (("wind_speed_start", wind_speed_start), ("wind_speed_end", wind_speed_end),
                        ("step_time", step_time)):
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
    times = speeds = np.zeros(0)
    if mode == "csv":
        if table is None:
            raise ValueError("mode 'csv' needs a table (times, speeds)")
        times, speeds = (np.array(a, dtype=float) for a in table)
        if times.ndim != 1 or times.shape != speeds.shape or times.size == 0:
            raise ValueError("table needs two 1-D arrays of equal, non-zero length")
        if np.any(np.diff(times) <= 0):
            raise ValueError("table times must be strictly increasing")
    for a in (times, speeds):
        a.flags.writeable = False
    return WindSignal(mode, float(wind_speed_start), float(wind_speed_end), float(step_time),
                      times, speeds)


def wind_speed(signal: WindSignal, time: float) -> float:
    """U(t) [m/s] of the signal at ``time`` [s]."""
    if signal.mode == "constant":
        return signal.wind_speed_start
    if signal.mode == "step":
        return signal.wind_speed_end if time >= signal.step_time else signal.wind_speed_start
    return float(np.interp(time, signal.times, signal.speeds))


def load_csv(path) -> tuple:
    """Read a wind-speed table with the columns ``time`` [s] and ``wind_speed`` [m/s].

    The first non-comment line is the header (column names, comma-separated); lines starting
    with ``#`` are comments. Times must be finite and strictly increasing; speeds finite.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.

    Returns
    -------
    tuple of numpy.ndarray
        (times [s], speeds [m/s]).

    Raises
    ------
    InputError
        Naming the file, the line or column and what is allowed.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "csv_file", "no such file")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(path, "csv_file", f"cannot be read as text: {exc}") from None
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(path, "header", f"empty file; needs a header with {list(CSV_COLUMNS)}")
    reader = csv.reader([line for _, line in lines])
    header = [h.strip() for h in next(reader)]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise InputError(path, f"line {lines[0][0]}",
                         f"header {header} lacks the column(s) {missing}; "
                         f"needs {list(CSV_COLUMNS)}")
    cols = [header.index(c) for c in CSV_COLUMNS]
    rows = []
    for (number, _), fields in zip(lines[1:], reader, strict=True):
        if len(fields) != len(header):
            raise InputError(path, f"line {number}",
                             f"has {len(fields)} fields, the header has {len(header)}")
        values = []
        for name, col in zip(CSV_COLUMNS, cols, strict=True):
            try:
                value = float(fields[col])
            except ValueError:
                raise InputError(path, f"line {number}, column {name}",
                                 f"must be a number, got {fields[col]!r}") from None
            if not math.isfinite(value):
                raise InputError(path, f"line {number}, column {name}",
                                 f"must be finite, got {value}")
            values.append(value)
        if rows and values[0] <= rows[-1][0]:
            raise InputError(path, f"line {number}, column time",
                             f"times must increase strictly; {values[0]} follows {rows[-1][0]}")
        rows.append(values)
    if not rows:
        raise InputError(path, "rows", "no data rows after the header; needs at least one")
    table = np.array(rows)
    return table[:, 0].copy(), table[:, 1].copy()
