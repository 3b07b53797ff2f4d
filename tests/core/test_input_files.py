"""Bad turbine and airfoil files: each error names the file, the field and what is allowed."""

import re
from pathlib import Path

import numpy as np
import pytest

from vawt.cli.performance import parse_range
from vawt.errors import InputError
from vawt.io.bundled import models_dir
from vawt.io.turbines import load_turbine
from vawt.polars import ALPHA_GRID

SANDIA = models_dir() / "turbines" / "sandia17m.toml"
AIRFOIL = models_dir() / "airfoils" / "merz_AirfoilLibrary_NACA0012.dat"


def _variant(tmp_path: Path, edit, airfoil_text=None) -> Path:
    text = SANDIA.read_text()
    if airfoil_text is not None:
        (tmp_path / "foil.dat").write_text(airfoil_text)
        text = text.replace("../airfoils/merz_AirfoilLibrary_NACA0012.dat", "foil.dat")
    else:
        text = text.replace("../airfoils/", str(AIRFOIL.parent).replace("\\", "/") + "/")
    path = tmp_path / "bad.toml"
    path.write_text(edit(text))
    return path


def _expect(path, *words):
    with pytest.raises(InputError) as err:
        load_turbine(path)
    message = str(err.value)
    assert str(path.name) in message
    for word in words:
        assert word in message, message
    return message


def test_bundled_turbines_load():
    for name in ("sandia17m", "sandia34m", "merz2012_130m"):
        turbine = load_turbine(name)
        assert turbine.chord.size + 1 == turbine.node_r.size


def test_unknown_turbine_names_the_bundled_ones():
    with pytest.raises(InputError, match="sandia17m"):
        load_turbine("no_such_turbine")


def test_missing_key(tmp_path):
    _expect(_variant(tmp_path, lambda t: re.sub(r"\nblades = 2", "", t)), "blades", "missing")


def test_unknown_key(tmp_path):
    _expect(
        _variant(tmp_path, lambda t: t.replace("rows = 20", "rows = 20\nrotor_speed = 3")),
        "rotor_speed",
        "unknown key",
    )


def test_unknown_reynolds_interpolation(tmp_path):
    for value in ('"index"', "1"):
        _expect(
            _variant(tmp_path, lambda t, v=value: t.replace(
                'reynolds_interpolation = "grid"', f"reynolds_interpolation = {v}")),
            "airfoils.naca0012.reynolds_interpolation", "'grid'", "'breakpoints'",
        )


def test_negative_chord(tmp_path):
    _expect(
        _variant(tmp_path, lambda t: t.replace("chord = [0.533,", "chord = [-0.533,")),
        "blade.chord",
        "> 0",
    )


def test_fewer_than_two_nodes(tmp_path):
    def one_node(t):
        t = re.sub(r"node_r = \[[^\]]*\]", "node_r = [1.0]", t)
        return re.sub(r"node_z = \[[^\]]*\]", "node_z = [0.0]", t)

    _expect(_variant(tmp_path, one_node), "blade.node_r", "at least two nodes")


def test_columns_not_a_multiple_of_blades(tmp_path):
    def three_blades(t):
        return t.replace("blades = 2", "blades = 3").replace("columns = 36", "columns = 38")

    _expect(_variant(tmp_path, three_blades), "columns", "multiple of the number of blades")


def test_airfoil_with_no_table(tmp_path):
    _expect(
        _variant(tmp_path, lambda t: t.replace('airfoil = ["naca0012",', 'airfoil = ["naca0015",')),
        "blade.airfoil",
        "naca0015",
    )


def test_table_not_increasing_in_alpha(tmp_path):
    text = AIRFOIL.read_text().replace("-17.6 -0.62 0.2500  0.082", "-21.6 -0.62 0.2500  0.082", 1)
    with pytest.raises(InputError) as err:
        load_turbine(_variant(tmp_path, lambda t: t, airfoil_text=text))
    assert "foil.dat" in str(err.value) and "increase" in str(err.value)


def test_empty_wind_range():
    with pytest.raises(InputError, match="empty"):
        parse_range("10:4:1")
    with pytest.raises(InputError, match="START:STOP:STEP"):
        parse_range("4-10")
    assert list(parse_range("4:6:1")) == [4.0, 5.0, 6.0]


def test_merz_library_errors_give_the_files_line_numbers(tmp_path):
    """Comment lines ('!') count: the bad row is reported at its line in the file."""
    from vawt.io.airfoils import read_merz_library

    text = "\n".join([
        "! comment 1", "! comment 2", "naca0012", "1 -5 5 -5 5 0.1", "1",
        "! a comment inside", "1e6 3", "-10 -1.0 0.02 0.0", "0 0.0 0.01 0.0", "10 x 0.02 0.0",
    ])
    path = tmp_path / "lib.dat"
    path.write_text(text + "\n")
    with pytest.raises(InputError, match=r"lib\.dat: line 10: expected 4 numbers"):
        read_merz_library(path, "naca0012")


def test_deep_stall_extension_is_explicit(tmp_path):
    """A table short of +-180 deg is extended only with a wedge the file gives (the reader no
    longer applies the author's NACA 0012 values on its own)."""
    library = AIRFOIL.read_text().replace("\n1 ", "\n0 ", 1)  # the library's own flag: off
    assert library != AIRFOIL.read_text()
    path = _variant(tmp_path, lambda t: t, library)
    _expect(path, "stops short of +-180 deg", "tail_angle_deg")
    given = _variant(tmp_path, lambda t: t.replace(
        'id = "naca0012"',
        'id = "naca0012"\ntail_angle_deg = [-5, 5]\nnose_angle_deg = [-5, 5]\nnose_radius = 0.1'),
        library)
    own = load_turbine(SANDIA).polars["naca0012"]
    extended = load_turbine(given).polars["naca0012"]
    # The library's own wedge: the library's extension is tabulated at the author's 5 deg nodes
    # (linear between, DeepStallExtension.node_step), the file's is evaluated at every angle;
    # they agree inside the tables (+-20 deg; at the end points the C_M of the wedge model is not
    # matched to the table's) and at the nodes common to all tables (35 deg on).
    deg = np.degrees(ALPHA_GRID)
    whole = np.abs(deg - np.round(deg)) < 1e-6
    node = whole & (np.round(deg) % 5 == 0) & (np.abs(deg) > 35.0 - 1e-6)
    at = (np.abs(deg) < 19.95) | node
    np.testing.assert_allclose(extended.coefficients[:, at], own.coefficients[:, at], atol=1e-12)
    half = _variant(tmp_path, lambda t: t.replace('id = "naca0012"',
                                                   'id = "naca0012"\nnose_radius = 0.1'), library)
    _expect(half, "nose_angle_deg", "needs all of")


def test_bundled_name_wins_over_a_folder_of_that_name(tmp_path, monkeypatch):
    """`vawt performance rm2 ... --out rm2/` twice: the second run must still find the turbine."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sandia17m").mkdir()
    assert load_turbine("sandia17m").name == "sandia17m"
    _expect(tmp_path / "sandia17m", "is a folder, not a turbine file")
    with pytest.raises(InputError, match="unknown turbine; bundled ones are"):
        load_turbine("no_such_rotor")


def test_turbine_files_are_the_turbine_file_and_the_airfoil_tables_it_names(tmp_path):
    # what an FMU state records (the VawtRotor refuses a state whose files changed since)
    from vawt.io.turbines import turbine_files

    assert turbine_files("sandia17m") == {"": SANDIA.resolve(),
                                          "airfoils.naca0012.file": AIRFOIL.resolve()}
    path = _variant(tmp_path, lambda t: t, airfoil_text=AIRFOIL.read_text())
    assert turbine_files(path) == {"": path.resolve(),
                                   "airfoils.naca0012.file": (tmp_path / "foil.dat").resolve()}
    with pytest.raises(InputError, match="no such turbine file"):
        turbine_files(tmp_path / "none.toml")
