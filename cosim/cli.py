"""``vawt run``: run an SSP system description with the co-simulation master.

Writes ``OUT/results.csv`` (columns ``time`` and ``Component.variable``) and, unless
``--no-plots``, ``OUT/time_series.png``, ``OUT/spectra.png`` and ``OUT/signals/<Component>.png``
(:mod:`vawt_cosim.plots`), and prints the warnings the FMUs logged.  Exit status: 0 on success,
1 when an FMU failed during the run or produced a non-finite value (the rows recorded so far are
still written, and plotted), 2 for invalid input (reported before anything runs: also an
``--out`` that holds earlier results, unless ``--force``), 130 when stopped with Ctrl-C (the
run stops at the next communication point; the rows so far are written and plotted).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from vawt_cosim import interrupt
from vawt_cosim.errors import CosimError, Interrupted, SystemDescriptionError
from vawt_cosim.master import run_system
from vawt_cosim.overrides import apply_parameters
from vawt_cosim.plots import write_plots
from vawt_cosim.run_info import plot_context, warnings_logged
from vawt_cosim.ssp import load_system

RESULTS_FILE = "results.csv"


def finite_float(text: str) -> float:
    """argparse type: a finite number (NaN and infinities are refused with a message)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def check_output_folder(out: Path, marker: str, force: bool) -> str:
    """Why ``out`` cannot take the results ("" if it can); creates the folder.

    Checked before anything runs, so that a long run is not lost to a bad path: ``out`` must be
    a folder (or not exist yet) that can be written, and must not hold ``marker`` (earlier
    results) unless ``force``.
    """
    if out.exists() and not out.is_dir():
        return "exists and is not a folder"
    if (out / marker).exists() and not force:
        return (f"already holds results ({marker}); use --force to overwrite them, or another "
                "--out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"cannot be created ({exc.strerror or exc})"
    if not os.access(out, os.W_OK):
        return "is not writable"
    return ""


def _names(text: str | None) -> list[str] | None:
    if text is None:
        return None
    return [t.strip() for t in text.split(",") if t.strip()]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="vawt run", description="Run an SSP system description with the co-simulation "
        "master; write OUT/results.csv and plots. Exit status 0 done, 1 an FMU failed (rows so "
        "far written), 2 invalid input.")
    p.add_argument("system", help="a .ssd file, a folder holding SystemStructure.ssd, or a .ssp")
    p.add_argument("--force", action="store_true",
                   help="overwrite the results already in --out (default: refuse)")
    p.add_argument("--stop-time", type=finite_float, default=None,
                   help="[s]; default the .ssd's DefaultExperiment stopTime")
    p.add_argument("--step-size", type=finite_float, default=None,
                   help="communication step [s]; default the .ssd's osp:FixedStepAlgorithm")
    p.add_argument("--start-time", type=finite_float, default=None, help="[s]; default the .ssd's")
    p.add_argument("--method", choices=("jacobi", "gauss-seidel"), default="jacobi",
                   help="coupling scheme (default jacobi)")
    p.add_argument("--order", default=None,
                   help="Gauss-Seidel order, comma-separated component names; default .ssd order")
    p.add_argument("--out", default="results", help="output folder (default results)")
    p.add_argument("--signals", default=None,
                   help="comma-separated Component.variable to record; default every output")
    p.add_argument("--plot-transient", type=finite_float, default=None,
                   help="initial time [s] left out of the spectra and the statistics on the "
                   "plots; default the system's settling time (written on spectra.png)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter after the .ssv files: Component.parameter=value, or "
                   "parameter=value for every component that has it (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="write the CSV only")
    p.add_argument("--no-progress", action="store_true", help="no progress report on stderr")
    p.add_argument("--fmu-path", default=None,
                   help="folders (separated by ':') searched for an FMU that does not exist at "
                   "its source path relative to the .ssd")
    return p


def _fmu_path(text: str | None) -> tuple:
    return tuple(p for p in (text or "").split(os.pathsep) if p)


def main(argv: list[str] | None = None) -> int:
    """Run ``vawt run`` with the arguments ``argv`` (without the program and command names).

    Returns
    -------
    int
        Exit status: 0 success, 1 an FMU failed (partial results written), 2 invalid input.
    """
    args = _parser().parse_args(argv)
    out = Path(args.out)
    csv_path = out / RESULTS_FILE
    problem = check_output_folder(out, RESULTS_FILE, args.force)
    if problem:
        print(f"vawt run: invalid input: --out {out}: {problem}", file=sys.stderr)
        return 2
    started = time.time() - 1.0  # [s] (1 s: the file system's mtime resolution)
    try:
        system = apply_parameters(load_system(args.system, _fmu_path(args.fmu_path)), args.set)
        with interrupt.deferred() as stop:
            results = run_system(system, args.stop_time, args.step_size, args.method,
                                 _names(args.signals), not args.no_progress,
                                 order=_names(args.order), start_time=args.start_time,
                                 csv_path=csv_path, fmu_path=_fmu_path(args.fmu_path), stop=stop)
    except SystemDescriptionError as err:
        print(f"vawt run: invalid input: {err}", file=sys.stderr)
        return 2
    except CosimError as err:
        interrupted = isinstance(err, Interrupted)
        print(f"vawt run: {err}", file=sys.stderr)
        if err.results is not None:
            print(f"vawt run: {len(err.results.time)} rows recorded up to "
                  f"{'the interruption' if interrupted else 'the failure'} written to "
                  f"{csv_path}", file=sys.stderr)
            if not args.no_plots and len(err.results.time) > 1:
                try:
                    for path in write_plots(err.results, out, transient=args.plot_transient,
                                            **plot_context(system)):
                        print(f"wrote {path}", file=sys.stderr)
                except Exception as exc:  # the plots of a partial run must not hide its cause
                    print(f"vawt run: no plots of the partial results ({exc})", file=sys.stderr)
                except KeyboardInterrupt:  # the results are written; the plots may stay undone
                    print("vawt run: no plots of the partial results (Ctrl-C)", file=sys.stderr)
        return 130 if interrupted else 1
    except KeyboardInterrupt:  # a second Ctrl-C, or one outside the stepping loop
        if csv_path.exists() and csv_path.stat().st_mtime >= started:  # the master wrote it
            print(f"vawt run: interrupted (a second Ctrl-C: at once, or one while the "
                  f"results were saved); the rows so far are in {csv_path}, no plots",
                  file=sys.stderr)
        else:
            print("vawt run: interrupted before the first step; nothing written",
                  file=sys.stderr)
        return 130
    for line in warnings_logged(results):
        print(f"vawt run: {line}", file=sys.stderr)
    written = [csv_path]
    if not args.no_plots:
        written += write_plots(results, out, transient=args.plot_transient,
                               **plot_context(system))
    for path in written:
        print(f"wrote {path}")
    return 0


def command_line(argv: list[str] | None = None) -> int:
    """:func:`main` as a program (``python -m vawt_cosim.cli``): a closed standard output
    (``| head``) is not an error, Ctrl-C outside a run exits with 130 without a traceback."""
    interrupt.pipe_safe_streams()  # `... | head`: the run goes on, writing its files
    try:
        status = main(argv)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return status
    except BrokenPipeError:
        try:  # stdout to /dev/null: Python's flush at exit then finds no closed pipe
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 0
    except KeyboardInterrupt:
        print("vawt run: interrupted outside its simulation (no simulated time to report); "
              "the files written before stay", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(command_line())
