"""Ctrl-C in every command of ``vawt`` (issue 14 item 4), through a real subprocess and a real
SIGINT sent to its process group, as a terminal's Ctrl-C is (the Dask workers of the campaign
engine get it too): exit status 130, "interrupted at t = ... s" (the simulated time reached;
for a multi-case command the time of each running case and which cases finished), the results
and plots so far written and readable, and no traceback. Also: a closed standard output
(``| head -1``) neither stops a command half-way nor is an error.

Each test waits for the command's own progress before it presses Ctrl-C, so none depends on
how fast this machine is; the commands that need a Dask cluster (a few seconds to start) and a
build of FMUs are marked slow.
"""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from vawt_cosim.recorder import Results

VAWT = [sys.executable, "-c", "import sys; from vawt.cli import main; sys.exit(main())"]
MASTER = [sys.executable, "-m", "vawt_cosim.cli"]
HERE = Path(__file__).parent
AIRFOIL = HERE / "data" / "openfast_ua_redfreq" / "DU21_A17.dat"
TIME = re.compile(r"interrupted at t = ([0-9.e+-]+) s")
#: Output that must never reach a user on Ctrl-C.
NEVER = ("Traceback", "KeyboardInterrupt", "fmi2Fatal", "BrokenPipeError", "Exception ignored")


class Running:
    """A command in its own process group; its standard output and error, merged, collected
    by a thread (tqdm ends its lines with carriage returns, so they are read as characters)."""

    def __init__(self, command, cwd=None):
        # faulthandler: a crash shows its stack in the assertion's message
        env = {**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONFAULTHANDLER": "1"}
        self.proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, env=env, cwd=cwd, start_new_session=True)
        self.chunks: list[str] = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for char in iter(lambda: self.proc.stdout.read(1), ""):
            self.chunks.append(char)

    @property
    def text(self) -> str:
        return "".join(self.chunks)

    def wait_for(self, ready, timeout=240.0):
        """Wait until ``ready(text)`` (or the string ``ready`` shows): FMU start-up, numba
        kernels and a Dask cluster take a few seconds, more on a loaded machine."""
        check = ready if callable(ready) else (lambda text: ready in text)
        deadline = time.monotonic() + timeout
        while not check(self.text):
            assert self.proc.poll() is None, f"ended before Ctrl-C:\n{self.text}"
            assert time.monotonic() < deadline, f"no progress:\n{self.text}"
            time.sleep(0.02)

    def ctrl_c(self, timeout=180.0) -> tuple[int, str]:
        """SIGINT to the whole process group; the exit status and all the output."""
        os.killpg(self.proc.pid, signal.SIGINT)
        try:
            code = self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
        self.reader.join(timeout=30)
        return code, self.text


def _clean(text):
    assert not [w for w in NEVER if w in text], text


def _stopped_time(text) -> float:
    found = TIME.findall(text)
    assert found, text
    return float(found[0])


# ------------------------------------------------------------------ vawt run, the master's own
@pytest.mark.usefixtures("bundled_fmus")
@pytest.mark.parametrize("program", [
    "vawt run",
    pytest.param("python -m vawt_cosim.cli", marks=pytest.mark.slow),  # the same code: 5-10 s
])
def test_ctrl_c_stops_the_run_and_keeps_results_and_plots(tmp_path, program):
    from vawt.io.bundled import bundled_path, fmu_dir

    out = tmp_path / "out"
    if program == "vawt run":
        command = [*VAWT, "run", "floating_vawt", "--out", str(out)]
    else:  # the master alone: the system by path, the FMUs' folder given
        command = [*MASTER, str(bundled_path("systems", "floating_vawt")), "--out", str(out),
                   "--fmu-path", str(fmu_dir())]
    run = Running(command)
    # the non-tty progress: "cosim: t = ... s of 600 s", once a step beyond the first is done
    run.wait_for(lambda text: re.search(r"cosim: t = (?!0 s)[0-9.]+ s of", text))
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    assert "vawt run: interrupted at t = " in text
    stopped = _stopped_time(text)
    results = Results.from_csv(out / "results.csv")
    assert results.time[-1] == pytest.approx(stopped)  # every row up to the interruption
    assert 0 < stopped < 600.0
    assert (out / "time_series.png").stat().st_size > 1000


#: ``vawt`` in a process that sends itself SIGINT (a real signal to the process, as a terminal's
#: Ctrl-C is) each time it starts to write the results file and each time it terminates an
#: FMU: a Ctrl-C pressed then must cut short neither.
_SIGNALS_ITSELF = """
import os, signal, sys
from vawt_cosim import fmu, recorder

def _pressing(method):
    def call(self, *args):
        os.kill(os.getpid(), signal.SIGINT)
        return method(self, *args)
    return call

recorder.Results.to_csv = _pressing(recorder.Results.to_csv)
fmu.FmuInstance.close = _pressing(fmu.FmuInstance.close)
from vawt.cli import main
sys.exit(main())
"""
SAVING = "vawt run: saving the results; Ctrl-C does not stop that"


def _complete(csv_path, stop_time, step):
    """The results file, checked to hold every row from 0 to ``stop_time``, each complete."""
    lines = csv_path.read_text().splitlines()
    width = len(lines[0].split(","))
    assert all(len(line.split(",")) == width for line in lines[1:]), lines[-1]
    results = Results.from_csv(csv_path)
    assert results.time[0] == 0.0 and results.time[-1] == pytest.approx(stop_time)
    assert len(results.time) == round(stop_time / step) + 1  # no row lost, none cut
    return results


@pytest.mark.usefixtures("bundled_fmus")
def test_a_second_ctrl_c_while_the_results_are_saved_keeps_them(tmp_path):
    # The first Ctrl-C from outside stops the run at its macro step; the process signals
    # itself again while it writes the rows so far and while it terminates each FMU.
    out = tmp_path / "out"
    run = Running([sys.executable, "-c", _SIGNALS_ITSELF, "run", "floating_vawt", "--out",
                   str(out), "--no-plots"])
    run.wait_for(lambda text: re.search(r"cosim: t = (?!0 s)[0-9.]+ s of", text))
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    assert "vawt run: interrupted at t = " in text and SAVING in text
    assert text.count(SAVING) == 1  # said once, however often Ctrl-C is pressed
    _complete(out / "results.csv", _stopped_time(text), 0.05)  # the system's step


@pytest.mark.usefixtures("bundled_fmus")
def test_a_ctrl_c_while_a_finished_run_is_saved_keeps_it_and_stops(tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-c", _SIGNALS_ITSELF, "run", "floating_vawt",
                          "--stop-time", "1", "--out", str(out), "--no-progress"],
                         capture_output=True, text=True, timeout=300, check=False)
    text = run.stdout + run.stderr
    assert run.returncode == 130, text
    _clean(text)
    assert SAVING in text and "the rows so far are in" in text
    _complete(out / "results.csv", 1.0, 0.05)
    assert not (out / "time_series.png").exists()  # stopped: no plots


# ------------------------------------------------------------------------- vawt performance
# 20 x 36 elements: at 6 x 12 the whole sweep took half a second once the rotor step got faster,
# too short to stop it reliably after its first point
PERFORMANCE = ["performance", "sandia17m", "--wind", "4:20:0.5", "--rows", "20", "--columns",
               "36"]


def test_ctrl_c_in_performance_keeps_the_finished_points(tmp_path):
    """Stopped after its first operating point: exit 130, the finished points in the CSV and
    the plot, the message saying how many (a steady point has no simulated time of its own:
    the sweep's progress is its points)."""
    out, plot = tmp_path / "curve.csv", tmp_path / "curve.png"
    run = Running([*VAWT, *PERFORMANCE, "--jobs", "1", "--out", str(out), "--plot", str(plot)])
    # tqdm's count of points, once one is finished (it may skip counts)
    run.wait_for(lambda text: re.search(r"\b[1-9]\d*/33\b", text))
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    assert "interrupted after" in text and "of 33 operating points" in text
    finished = int(re.search(r"interrupted after (\d+) of 33", text).group(1))
    rows = out.read_text().splitlines()
    assert len(rows) == 1 + finished and 1 <= finished < 33  # the header and those points
    assert plot.stat().st_size > 1000


@pytest.mark.slow  # a 2-worker Dask cluster starts first: 5-10 s
def test_ctrl_c_in_performance_on_the_engine_keeps_the_finished_points(tmp_path):
    out = tmp_path / "curve.csv"
    run = Running([*VAWT, *PERFORMANCE, "--jobs", "2", "--out", str(out)])
    run.wait_for(lambda text: re.search(r"\b[1-9]\d*/33\b", text))
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    finished = int(re.search(r"interrupted after (\d+) of 33", text).group(1))
    assert 1 <= finished < 33
    assert len(out.read_text().splitlines()) == 1 + finished


# ------------------------------------------------------------------------------- vawt stall
def test_ctrl_c_in_stall_writes_the_steps_so_far(tmp_path):
    out, plot = tmp_path / "loop.csv", tmp_path / "loop.png"
    # 2000 cycles of 100 steps of Beddoes-Leishman: 5-10 s, stopped after about 0.5 s
    run = Running([*VAWT, "stall", str(AIRFOIL), "--model", "beddoes_leishman",
                   "--alpha-mean", "7.5", "--alpha-amplitude", "2", "--reduced-frequency",
                   "0.27489", "--chord", "3.5", "--speed", "40", "--cycles", "2000",
                   "--steps-per-cycle", "100", "--out", str(out), "--plot", str(plot)])
    run.wait_for("200000 steps ...")
    time.sleep(0.5)  # into the run
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    stopped = _stopped_time(text)
    with open(out) as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    assert rows[0] == ["time", "angle_of_attack", "cl", "cd", "cm"]
    assert 1 <= len(data) < 200000 and np.isfinite(data).all()
    assert data[-1, 0] == pytest.approx(stopped, rel=1e-5)  # printed with 6 digits
    assert f"step {len(data)} of 200000" in text
    assert plot.stat().st_size > 10_000


# ----------------------------------------------------------------------- vawt wind generate
def test_ctrl_c_in_wind_generate_keeps_the_earlier_box(tmp_path):
    """A Mann box is one FFT over its grid: no part of it is a box, and none is written. An
    earlier box in --out (replaced with --force) stays whole when the new one is stopped."""
    out = tmp_path / "box"
    out.mkdir()
    earlier = {"note": "the earlier box"}
    (out / "box.json").write_text(json.dumps(earlier))
    (out / "u.bin").write_bytes(b"earlier")
    # a 300 s box: about 2 s of hipersim, stopped just after it starts
    run = Running([*VAWT, "wind", "generate", "--out", str(out), "--duration", "300",
                   "--force"])
    run.wait_for("spectral tensor and random field")
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    assert "vawt wind generate: interrupted after" in text and "no box written" in text
    assert json.loads((out / "box.json").read_text()) == earlier
    assert (out / "u.bin").read_bytes() == b"earlier"


# --------------------------------------------------------------------- the campaign engine
ENGINE_SCRIPT = '''
import sys, time
from vawt_campaigns.engine import EngineInterrupted, run_tasks
from vawt_cosim import interrupt

def task(index):
    """A stand-in for a co-simulation: 0.05 s of simulated time per 10 ms step, reading the
    stop request after each step, as the master does."""
    stop = interrupt.process_request()
    print(f"task {index} running", flush=True)
    t = 0.0
    while t < 600.0:
        time.sleep(0.01)
        t += 0.05
        if stop:
            return index, round(t, 6)
    return index, None

if __name__ == "__main__":
    try:
        for i, (index, t) in run_tasks(task, range(4), workers=2, progress=False):
            print(f"result {index} stopped at {t}", flush=True)
    except EngineInterrupted as err:
        print(f"engine interrupted; not finished {err.not_finished}", flush=True)
        sys.exit(130)
'''


@pytest.mark.parametrize("group", [
    True,
    pytest.param(False, marks=pytest.mark.slow),  # the same path, also for a remote cluster
])
def test_ctrl_c_on_the_engine_stops_the_running_tasks_at_their_next_step(tmp_path, group):
    """Ctrl-C reaches the workers (group=True: the terminal's SIGINT, handled by the worker
    plugin instead of killing the worker), or only the client (as with workers on other
    machines): the client asks the workers to stop; the running tasks return their partial
    results, the queued ones do not start. 2 workers, 4 tasks of 120 s wall each."""
    script = tmp_path / "engine_script.py"
    script.write_text(ENGINE_SCRIPT)
    run = Running([sys.executable, str(script)], cwd=tmp_path)
    run.wait_for(lambda text: text.count("running") >= 2)
    time.sleep(0.5)
    if group:
        code, text = run.ctrl_c()
    else:
        run.proc.send_signal(signal.SIGINT)  # the client process only
        code, text = run.proc.wait(timeout=120), None
        run.reader.join(timeout=30)
        text = run.text
    assert code == 130, text
    _clean(text)
    stopped = re.findall(r"result (\d) stopped at ([0-9.]+)", text)
    assert len(stopped) == 2, text  # both running tasks returned what they had
    assert all(0.0 < float(t) < 600.0 for _, t in stopped)
    assert "task 2 running" not in text and "task 3 running" not in text
    left = sorted(set(range(4)) - {int(i) for i, _ in stopped})
    assert f"not finished {left}" in text


# --------------------------------------------------------------------------- vawt reproduce
@pytest.mark.slow  # Mann box, Dask cluster and FMUs start first: 15-30 s on 2 cores
@pytest.mark.usefixtures("bundled_fmus")
def test_ctrl_c_in_reproduce_keeps_the_rows_of_the_running_cases(tmp_path):
    out = tmp_path / "merz"
    # 600 s cases: a case simulates for several seconds, so the running ones are past their
    # first steps when the signal comes (120 s cases took under a second each once warm)
    run = Running([*VAWT, "reproduce", "merz2012", "--quick", "--duration", "600",
                   "--out", str(out), "--jobs", "2"])
    run.wait_for(" s simulated in ")  # the first case finished; the next ones start
    # Into the next cases: FMU loading takes about 1 s of a case's wall time, so 2.5 s leaves a
    # running case past its loading even when another process shares the cores.
    time.sleep(2.5)
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    line = next(x for x in text.splitlines() if x.startswith("vawt reproduce: interrupted"))
    stopped = {name: float(t) for t, name in re.findall(r"t = ([0-9.]+) s in ([\w.]+)", line)}
    finished = re.search(r"(\d) of 9 cases finished \(([^)]*)\)", line)
    assert stopped and finished and int(finished.group(1)) >= 1, line
    for name in finished.group(2).split(", "):
        results = Results.from_csv(out / "cases" / name / "results.csv")
        assert results.time[-1] == pytest.approx(600.0)
    for name, t in stopped.items():  # the rows so far of each running case, up to its time
        results = Results.from_csv(out / "cases" / name / "results.csv")
        assert results.time[-1] == pytest.approx(t) and 0 < t < 600.0
        assert np.isfinite(results["VawtRotor.thrust"]).all()
        if len(results.time) >= 4:  # write_plots draws records of 4 rows or more
            assert (out / "cases" / name / "time_series.png").is_file(), name
        else:  # a case stopped in its first steps says why it has no plots
            assert f"no plots of {name}'s rows so far" in text, text
    assert max(stopped.values()) > 1.0, line  # at least one running case had rows to plot


# ---------------------------------------------------------------------------- vawt campaign
@pytest.mark.slow  # Dask cluster, warm-up and two 300 s boxes first: 20-40 s on 2 cores
@pytest.mark.usefixtures("bundled_fmus")
def test_ctrl_c_in_campaign_keeps_finished_and_partial_cases(tmp_path):
    sys.path.insert(0, str(HERE / "campaigns"))
    from campaign_helpers import short

    path = short(tmp_path, winds=(8.0, 12.0), seeds=(1, 2), duration=300.0)
    out = tmp_path / "out"
    run = Running([*VAWT, "campaign", str(path), "--out", str(out), "--workers", "2"])

    def both_running(_text):  # each case writes its own system, then loads its FMUs
        systems = out / "systems"
        return systems.is_dir() and len(list(systems.iterdir())) >= 2

    # Ctrl-C at once: a case stopped while it loads its FMUs stops after its first step, so
    # from here until its end (5-10 s of wall time for 300 s) it always leaves its rows so far
    run.wait_for(both_running)
    time.sleep(0.5)
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    line = next(x for x in text.splitlines() if x.startswith("vawt campaign: interrupted"))
    stopped = {name: float(t) for t, name in re.findall(r"t = ([0-9.]+) s in (\w+\.\w+)", line)}
    assert stopped, line
    summary = {r["case"]: r for r in pq.read_table(out / "summary.parquet").to_pylist()}
    assert len(summary) == 4
    for name, t in stopped.items():
        table = pq.read_table(out / "cases" / f"{name}.partial.parquet")
        assert table.column("time").to_numpy()[-1] == pytest.approx(t) and 0 < t < 300.0
        assert not (out / "cases" / f"{name}.parquet").exists()  # never taken as complete
        assert summary[name]["error"].startswith(f"interrupted at t = {t:.9g} s")
    assert (out / "report.md").is_file()


# ------------------------------------------------------------------------------ build-fmus
@pytest.mark.slow  # two FMU builds: 10-20 s
def test_ctrl_c_in_build_fmus_keeps_the_finished_fmus(tmp_path):
    out = tmp_path / "fmus"
    run = Running([*VAWT, "build-fmus", "--only", "SurgePlatform", "WindSource",
                   "SoftStallGenerator", "--out", str(out)])
    def whole(path):
        try:
            with zipfile.ZipFile(path) as z:
                return z.testzip() is None and "modelDescription.xml" in z.namelist()
        except (OSError, zipfile.BadZipFile):
            return False

    run.wait_for(lambda _text: whole(out / "SurgePlatform.fmu"))  # the first one written
    code, text = run.ctrl_c()
    assert code == 130, text
    _clean(text)
    built = re.search(r"built by this run: ([^;(]*)", text).group(1).strip()
    assert "SurgePlatform" in built, text
    for fmu in out.glob("*.fmu"):  # whatever is left is whole
        assert whole(fmu) and fmu.stem in built


# -------------------------------------------------------------------------- a closed pipe
@pytest.mark.parametrize("both", [  # stdout and stderr closed; stdout closed (the same path)
    True, pytest.param(False, marks=pytest.mark.slow)])
def test_a_closed_pipe_stops_no_command_half_way(tmp_path, both):
    """``vawt performance ... | head -1`` (and ``2>&1 | head -1``): the first line read, the
    pipe closed, the command still writes its CSV and plot and exits 0 without a traceback
    (before, the closed pipe ended it at its second line, with exit status 0 and no files)."""
    out, plot = tmp_path / "curve.csv", tmp_path / "curve.png"
    err = subprocess.STDOUT if both else subprocess.PIPE
    proc = subprocess.Popen([*VAWT, "performance", "sandia17m", "--wind", "4:8:2", "--rows",
                             "6", "--columns", "12", "--out", str(out), "--plot", str(plot)],
                            stdout=subprocess.PIPE, stderr=err, text=True)
    first = proc.stdout.readline()
    proc.stdout.close()
    stderr = "" if both else proc.stderr.read()
    assert proc.wait(timeout=240) == 0, stderr
    assert first
    _clean(stderr)
    assert len(out.read_text().splitlines()) == 4  # the header and the three points
    assert plot.stat().st_size > 1000


def test_a_closed_pipe_still_gets_the_box_written(tmp_path):
    """``vawt wind generate ... | head -1`` exited 0 at its second line, with no box."""
    out = tmp_path / "box"
    proc = subprocess.Popen([*VAWT, "wind", "generate", "--out", str(out), "--duration", "60"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout.readline().startswith("rotor ")
    proc.stdout.close()
    assert proc.wait(timeout=240) == 0
    from vawt.io.boxes import load_box

    box = load_box(out)  # complete and readable
    assert box.shape[0] > 1 and np.isfinite(box.u).all()
