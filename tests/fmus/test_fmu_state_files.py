"""A serialised state and the input files its model was built from.

A state records the sha256 digest (with the size and modification time) of every file the
FMU's models were read from: the rotor's turbine file and its airfoil tables and its turbulence
box, the wind source's CSV table. fmi2SetFMUstate refuses a deserialised state once one of
them has other contents (changed in place, or another file under the same name), with fmi2Error
and a message that names the parameter, the file, what changed and what to do; the instance is
left as it was. Put back as it was, the file is accepted again (the digest, not the time,
decides), and the steps after the restore repeat bit for bit.

Each test changes one file of a state that restores before the change, so that the refusal
can only come from the change.
"""

import os
import shutil
import time

import numpy as np
import pytest
from fmu_harness import ERROR, OK, Harness
from test_fmu_serialization import DT, ROTOR, ROTOR_OUTPUTS, M, N, _rotor_inputs, _run, _saved

from vawt.io.boxes import write_hawc2_box
from vawt.io.bundled import models_dir
from vawt.turbulence import TurbulenceBox

KS = range(N, N + M)


def _user_turbine(folder):
    """The bundled sandia17m in a folder of the user's, with the airfoil tables beside it."""
    shutil.copytree(models_dir() / "turbines", folder / "turbines")
    shutil.copytree(models_dir() / "airfoils", folder / "airfoils")
    return folder / "turbines" / "sandia17m.toml"


def _restores(path, data, t, first):
    fresh = Harness(path, "fresh")
    try:
        assert fresh.restore(fresh.fmu.deSerializeFMUstate(data), t) == OK, fresh.errors()
        assert _run(fresh, _rotor_inputs, ROTOR_OUTPUTS, KS) == first
    finally:
        fresh.close()


def _refused(path, data, t, *expected):
    """The message of a fresh instance's refusal; the instance still works afterwards."""
    fresh = Harness(path, "fresh")
    restored = fresh.fmu.deSerializeFMUstate(data)  # the bytes themselves are fine
    assert fresh.restore(restored, t) == ERROR
    message = fresh.errors()[-1]
    assert "fmi2SetFMUstate: the deserialised state cannot be restored" in message
    for text in (*expected, "put the file back as it was when the state was saved",
                 "start the run again from initialisation", "left as it was"):
        assert text in message, message
    assert fresh.initialize(**ROTOR) == OK  # left as it was: instantiated, and it works
    assert fresh.step(DT) == OK
    fresh.close()
    return message


def test_a_state_is_refused_once_its_turbine_file_or_airfoil_table_changed(built_fmus,
                                                                           tmp_path):
    path = built_fmus["VawtRotor"]
    turbine = _user_turbine(tmp_path)
    saver, data, t, first = _saved(path, dict(ROTOR, turbine=str(turbine)), _rotor_inputs,
                                   ROTOR_OUTPUTS)
    _restores(path, data, t, first)

    original = turbine.read_bytes()
    turbine.write_bytes(original.replace(b"fluid_density = 1.001", b"fluid_density = 1.225"))
    message = _refused(path, data, t, f"parameter turbine = '{turbine}': the file {turbine} "
                       "has other contents", "when the state was saved")
    assert f"{len(original)} bytes" in message  # the size it had
    # the instance that saved it refuses it too: its model is no longer what the file says
    reached = saver.time
    assert saver.restore(saver.fmu.deSerializeFMUstate(data), t) == ERROR
    assert "has other contents" in saver.errors()[-1]
    saver.time = reached  # left as it was: it goes on from where it was
    assert saver.step(DT) == OK, saver.errors()
    saver.close()

    turbine.write_bytes(original)  # the same bytes, a new modification time: accepted again
    _restores(path, data, t, first)

    table = tmp_path / "airfoils" / "merz_AirfoilLibrary_NACA0012.dat"
    table.write_bytes(table.read_bytes().replace(b"-17.6 -0.62", b"-17.6 -0.63", 1))
    _refused(path, data, t, f"parameter turbine = '{turbine}', airfoils.naca0012.file: the "
             f"file {table.resolve()} has other contents")


def _box(folder, lateral):
    zeros = np.zeros((64, 16, 16), dtype=np.float32)
    box = TurbulenceBox(zeros, zeros + np.float32(lateral), zeros, 2.0, 2.0, 2.0, 8.0, -15.0,
                        0.0, "cross wind")
    return write_hawc2_box(folder, box)


def test_a_state_is_refused_once_its_turbulence_box_is_another(built_fmus, tmp_path):
    path = built_fmus["VawtRotor"]
    box = _box(tmp_path / "box", 3.0)
    params = dict(ROTOR, turbulence_file=str(box), rotor_center_height=13.0,
                  rotor_frame="mean_wind")
    hour_ago = os.stat(box).st_mtime_ns - 3600 * 10**9
    for name in ("box.json", "u.bin", "v.bin", "w.bin"):  # old files: their times are trusted
        os.utime(box.parent / name, ns=(hour_ago, hour_ago))
    saver, data, t, first = _saved(path, params, _rotor_inputs, ROTOR_OUTPUTS)
    saver.close()
    _restores(path, data, t, first)

    # Another box under the same name: the same grid (box.json unchanged), other winds.
    v = box.parent / "v.bin"
    original = v.read_bytes()
    _box(tmp_path / "box", 4.0)
    message = _refused(path, data, t, f"parameter turbulence_file = '{box}', files.v: the file "
                       f"{v.resolve()} has other contents")
    assert f"{len(original)} bytes" in message

    v.write_bytes(original)
    _restores(path, data, t, first)


def test_a_file_changed_in_the_tick_of_its_modification_time_is_still_seen(built_fmus,
                                                                           tmp_path):
    # A file modified just before its digest was taken may change again within the same tick
    # of the file system's clock, keeping its size and modification time: its time is then not
    # trusted, and the contents are compared. The time is set 60 s ahead of the clock so that
    # the digest is taken within the tick however slow the machine.
    path = built_fmus["VawtRotor"]
    box = _box(tmp_path / "box", 3.0)
    u = box.parent / "u.bin"
    ahead = os.stat(u).st_mtime_ns + 60 * 10**9
    os.utime(u, ns=(ahead, ahead))
    params = dict(ROTOR, turbulence_file=str(box), rotor_center_height=13.0)
    saver, data, t, first = _saved(path, params, _rotor_inputs, ROTOR_OUTPUTS)
    saver.close()
    original = u.read_bytes()
    u.write_bytes(np.frombuffer(original, "<f4").__add__(np.float32(0.5)).tobytes())
    os.utime(u, ns=(ahead, ahead))  # the same size and modification time
    _refused(path, data, t, f"files.u: the file {u.resolve()} has other contents")
    u.write_bytes(original)
    _restores(path, data, t, first)


def test_a_wind_source_state_is_refused_once_its_table_changed(built_fmus, tmp_path):
    path = built_fmus["WindSource"]
    table = tmp_path / "wind.csv"
    table.write_text("time,wind_speed\n0,8\n1,9\n10,12\n")
    params = {"mode": "csv", "csv_file": str(table)}
    saver = Harness(path, "saver")
    assert saver.initialize(**params) == OK, saver.errors()
    assert saver.step(DT) == OK
    data = saver.fmu.serializeFMUstate(saver.save())
    t = saver.time
    saver.close()
    table.write_text("time,wind_speed\n0,8\n1,10\n10,12\n")
    fresh = Harness(path, "fresh")
    assert fresh.restore(fresh.fmu.deSerializeFMUstate(data), t) == ERROR
    assert (f"parameter csv_file = '{table}': the file {table} has other contents"
            in fresh.errors()[-1])
    fresh.close()


@pytest.mark.parametrize("removed", ["u.bin", "box.json"])
def test_a_state_whose_box_is_gone_names_the_missing_file(built_fmus, tmp_path, removed):
    path = built_fmus["VawtRotor"]
    box = _box(tmp_path / "box", 3.0)
    params = dict(ROTOR, turbulence_file=str(box), rotor_center_height=13.0)
    saver, data, t, first = _saved(path, params, _rotor_inputs, ROTOR_OUTPUTS)
    saver.close()
    (box.parent / removed).unlink()
    _refused(path, data, t, f"the file {(box.parent / removed).resolve()} is gone")


def test_a_file_edited_and_given_its_old_time_back_is_still_seen(built_fmus, tmp_path):
    # The same size and modification time, put back by hand after an edit (touch -d, os.utime),
    # do not pass the file as unchanged: its status-change time, which no user can set, differs.
    if os.name == "nt":  # there st_ctime is the creation time, which an edit keeps
        pytest.skip("no status-change time on Windows")
    path = built_fmus["VawtRotor"]
    box = _box(tmp_path / "box", 3.0)
    hour_ago = os.stat(box).st_mtime_ns - 3600 * 10**9
    for name in ("box.json", "u.bin", "v.bin", "w.bin"):  # old files: their times are trusted
        os.utime(box.parent / name, ns=(hour_ago, hour_ago))
    params = dict(ROTOR, turbulence_file=str(box), rotor_center_height=13.0)
    saver, data, t, first = _saved(path, params, _rotor_inputs, ROTOR_OUTPUTS)
    saver.close()
    w = box.parent / "w.bin"
    original, recorded = w.read_bytes(), os.stat(w).st_ctime_ns
    time.sleep(0.05)  # (a file system keeps ctime to 1 ns here; the assert below checks it)
    w.write_bytes(np.frombuffer(original, "<f4").__add__(np.float32(0.5)).tobytes())
    os.utime(w, ns=(hour_ago, hour_ago))  # the old size and modification time, by hand
    edited = os.stat(w)
    assert (edited.st_size, edited.st_mtime_ns) == (len(original), hour_ago)
    assert edited.st_ctime_ns != recorded  # what the check relies on
    _refused(path, data, t, f"files.w: the file {w.resolve()} has other contents")
    w.write_bytes(original)
    _restores(path, data, t, first)
