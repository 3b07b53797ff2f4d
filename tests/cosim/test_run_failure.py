"""An FMU failing mid-run: a clear CosimError, and the results up to the failure are kept."""

from __future__ import annotations

import numpy as np
import pytest
from cosim_helpers import Comp, write_system

from vawt_cosim.cli import main
from vawt_cosim.errors import CosimError
from vawt_cosim.master import run_system
from vawt_cosim.recorder import Results, on_grid

H, FAIL_AT = 0.1, 0.5


def system(fmus, folder, failure="discard"):
    """Decay.x -> Failing.u; Failing fails on the step starting at 0.5 s."""
    decay = Comp("Decay", fmus["CosimTestDecay"], {"x": ("output", "Real")},
                 {"initial_state": 3.0})
    failing = Comp("Failing", fmus["CosimTestFailing"],
                   {"u": ("input", "Real"), "y": ("output", "Real")},
                   {"fail_time": FAIL_AT, "failure": failure})
    return write_system(folder, [decay, failing], [("Decay.x", "Failing.u")], 1.0, H)


def test_error_names_component_time_and_fmu_message(fmus, tmp_path):
    csv = tmp_path / "out" / "results.csv"
    with pytest.raises(CosimError) as info:
        run_system(system(fmus, tmp_path), progress=False, csv_path=csv)
    err = info.value
    text = str(err)
    assert err.component == "Failing" and err.time == FAIL_AT
    assert "component Failing failed at t = 0.5 s" in text
    assert "fmi2DoStep returned fmi2Discard" in text
    assert "pump cavitation: cannot step from t=0.5" in text  # the FMU's own log message
    assert any("pump cavitation" in m for m in err.messages)
    # rows 0, 0.1, ..., 0.5 were recorded; the failing step produced none
    assert not err.results.complete
    assert np.array_equal(err.results.time, np.arange(6) * H)
    written = Results.from_csv(csv)
    assert np.array_equal(written.time, on_grid(err.results.time))  # written as 0.3, not n * h
    assert np.array_equal(written["Failing.y"], err.results["Failing.y"])
    # Failing copies its input: y at 0.1 s is Decay's initial state
    assert written["Failing.y"][1] == 3.0


def test_exception_in_slave(fmus, tmp_path):
    """An exception in the slave's do_step reaches the master as an error status."""
    with pytest.raises(CosimError) as info:
        run_system(system(fmus, tmp_path, "exception"), progress=False)
    assert info.value.component == "Failing" and info.value.time == FAIL_AT
    assert "fmi2DoStep returned fmi2" in str(info.value)
    assert len(info.value.results.time) == 6


def test_a_silent_nan_is_blamed_on_the_fmu_that_produced_it(fmus, tmp_path):
    # Failing returns fmi2OK with y = NaN on the step from 0.5 s; the master checks the outputs
    # right after each step, so the run stops at 0.6 s naming Failing, not a neighbour.
    csv = tmp_path / "out" / "results.csv"
    with pytest.raises(CosimError) as info:
        run_system(system(fmus, tmp_path, "nan"), progress=False, csv_path=csv)
    err = info.value
    assert err.component == "Failing" and err.time == pytest.approx(FAIL_AT + H)
    assert "component Failing produced a non-finite output at t = 0.6 s: y = nan" in str(err)
    # the rows before the NaN, times written as the grid's decimals
    assert np.array_equal(Results.from_csv(csv).time, on_grid(np.arange(6) * H))


def test_cli_writes_partial_results_and_fails(fmus, tmp_path, capsys):
    out = tmp_path / "out"
    status = main([str(system(fmus, tmp_path / "system")), "--out", str(out), "--no-progress"])
    assert status == 1
    err = capsys.readouterr().err
    assert "component Failing failed at t = 0.5 s" in err and "pump cavitation" in err
    written = Results.from_csv(out / "results.csv")
    assert np.array_equal(written.time, on_grid(np.arange(6) * H))
    assert (out / "time_series.png").exists()  # plotted up to the failure (issue 14)


def test_run_after_failure_is_clean(fmus, tmp_path):
    """Instances of a failed run are released: the same system runs again in this process,
    and then completes when the failure lies beyond the stop time."""
    path = system(fmus, tmp_path)
    with pytest.raises(CosimError):
        run_system(path, progress=False)
    results = run_system(path, stop_time=0.5, progress=False)
    assert results.complete and results.time[-1] == 0.5


def test_a_fault_of_the_master_itself_still_frees_the_fmus_and_keeps_the_rows(
        fmus, tmp_path, monkeypatch):
    """An exception that is neither an FMU's failure nor a Ctrl-C (a fault of this program,
    here injected in the recorder after three rows) propagates as it is, after the rows so far
    are written and every FMU is terminated and freed."""
    from vawt_cosim import master
    from vawt_cosim.fmu import FmuInstance
    from vawt_cosim.recorder import Recorder

    closed = []
    close = FmuInstance.close
    monkeypatch.setattr(FmuInstance, "close", lambda self: (closed.append(self.name),
                                                            close(self)))
    record = Recorder.record

    def faulty(self, time, values):
        if time > 2.5 * H:
            raise RuntimeError("a fault of the master")
        record(self, time, values)

    monkeypatch.setattr(Recorder, "record", faulty)
    csv = tmp_path / "out" / "results.csv"
    with pytest.raises(RuntimeError, match="a fault of the master"):
        master.run_system(system(fmus, tmp_path), progress=False, csv_path=csv)
    assert sorted(closed) == ["Decay", "Failing"]
    assert np.array_equal(Results.from_csv(csv).time, on_grid(np.arange(3) * H))
