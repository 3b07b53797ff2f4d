"""HAWC2 box and TurbSim .bts files: round trips and every kind of bad file."""

import json
import struct

import numpy as np
import pytest

from vawt.errors import InputError
from vawt.io.boxes import load_box, read_box_json, read_bts, read_hawc2_box, write_hawc2_box
from vawt.turbulence import TurbulenceBox, sample


@pytest.fixture
def small_box():
    rng = np.random.default_rng(11)
    u, v, w = (rng.standard_normal((8, 4, 5)).astype(np.float32) for _ in range(3))
    return TurbulenceBox(u, v, w, 4.0, 3.0, 2.5, 8.0, -4.5, 90.0)


META = {"turbulence_intensity": 0.2, "length_scale": 36.5, "gamma": 0.0,
        "alphaepsilon": 0.37, "seed": 3}


# ----------------------------------------------------------------------------- HAWC2
def test_hawc2_round_trip(tmp_path, small_box):
    path = write_hawc2_box(tmp_path / "box", small_box, META)
    assert path.name == "box.json"
    for source in (path, tmp_path / "box"):  # the file or its folder
        back = load_box(source)
        for name in "uvw":
            assert np.array_equal(getattr(back, name), getattr(small_box, name))  # float32 exact
        assert (back.dx, back.dy, back.dz) == (4.0, 3.0, 2.5)
        assert (back.mean_wind_speed, back.y0, back.z0) == (8.0, -4.5, 90.0)
        assert back.source.endswith("box.json")
    meta = read_box_json(path)
    assert meta["seed"] == 3 and meta["length_scale"] == 36.5 and meta["format"] == "hawc2"
    assert meta["files"] == {"u": "u.bin", "v": "v.bin", "w": "w.bin"}


def test_hawc2_layout_is_x_slowest_little_endian(tmp_path, small_box):
    """The bytes are C order of (nx, ny, nz): value (i, j, k) at offset 4 ((i ny + j) nz + k)."""
    write_hawc2_box(tmp_path, small_box)
    raw = (tmp_path / "u.bin").read_bytes()
    i, j, k = 5, 2, 3
    (value,) = struct.unpack_from("<f", raw, 4 * ((i * 4 + j) * 5 + k))
    assert value == small_box.u[i, j, k]


def test_hawc2_matches_hipersim_reader(tmp_path, small_box):
    """hipersim's own HAWC2 reader (TurbulenceField.from_hawc2) sees the same (x, y, z) field."""
    from hipersim import TurbulenceField

    write_hawc2_box(tmp_path, small_box)
    field = TurbulenceField.from_hawc2([tmp_path / f"{c}.bin" for c in "uvw"], (8, 4, 5),
                                       (4.0, 3.0, 2.5))
    assert np.array_equal(field.uvw[0], small_box.u) and np.array_equal(field.uvw[2], small_box.w)


def test_write_rejects_grid_or_unknown_metadata(tmp_path, small_box):
    with pytest.raises(ValueError, match="nx"):
        write_hawc2_box(tmp_path, small_box, {"nx": 3})
    with pytest.raises(ValueError, match="colour"):
        write_hawc2_box(tmp_path, small_box, {"colour": "blue"})


@pytest.mark.parametrize("cut", [1, 4, 100])
def test_truncated_component(tmp_path, small_box, cut):
    write_hawc2_box(tmp_path, small_box)
    data = (tmp_path / "v.bin").read_bytes()
    (tmp_path / "v.bin").write_bytes(data[:-cut])
    with pytest.raises(InputError, match=r"v\.bin: truncated: holds"):
        load_box(tmp_path)


def test_component_too_long_for_metadata(tmp_path, small_box):
    write_hawc2_box(tmp_path, small_box)
    meta = json.loads((tmp_path / "box.json").read_text())
    meta["nx"] = 7  # files hold 8 planes
    (tmp_path / "box.json").write_text(json.dumps(meta))
    with pytest.raises(InputError, match=r"u\.bin: too long: holds 640 bytes.*needs 560"):
        load_box(tmp_path / "box.json")


def test_missing_component(tmp_path, small_box):
    write_hawc2_box(tmp_path, small_box)
    (tmp_path / "w.bin").unlink()
    with pytest.raises(InputError, match=r"w\.bin: component w missing"):
        load_box(tmp_path)


def test_nan_in_component(tmp_path, small_box):
    write_hawc2_box(tmp_path, small_box)
    u = np.fromfile(tmp_path / "u.bin", dtype="<f4")
    u[(3 * 4 + 1) * 5 + 2] = np.nan
    u.tofile(tmp_path / "u.bin")
    with pytest.raises(InputError, match=r"u\.bin: component u: 1 non-finite.*\(3, 1, 2\)"):
        load_box(tmp_path)


@pytest.mark.parametrize(
    "change, words",
    [
        ({"nx": None}, "missing key 'nx'"),
        ({"flavour": 1}, "unknown keys ['flavour']"),
        ({"dx": "4"}, "'dx' = '4' must be of type float"),
        ({"ny": 2.5}, "'ny' = 2.5 must be of type int"),
        ({"dz": -1.0}, "'dz' = -1.0 m must be > 0"),
        ({"format": "bladed"}, "allowed: 'hawc2'"),
        ({"files": {"u": "u.bin", "v": "v.bin"}}, "exactly 'u', 'v', 'w'"),
        ({"mean_wind_speed": -2.0}, "must be >= 0"),
    ],
)
def test_bad_box_json(tmp_path, small_box, change, words):
    write_hawc2_box(tmp_path, small_box)
    meta = json.loads((tmp_path / "box.json").read_text())
    for key, value in change.items():
        if value is None:
            del meta[key]
        else:
            meta[key] = value
    (tmp_path / "box.json").write_text(json.dumps(meta))
    with pytest.raises(InputError) as err:
        load_box(tmp_path)
    assert "box.json" in str(err.value) and words in str(err.value)


def test_not_json_and_not_a_box(tmp_path):
    (tmp_path / "box.json").write_text("{not json")
    with pytest.raises(InputError, match="box.json: not readable as JSON"):
        load_box(tmp_path)
    (tmp_path / "wind.txt").write_text("hello")
    with pytest.raises(InputError, match="wind.txt: not a turbulence box"):
        load_box(tmp_path / "wind.txt")
    with pytest.raises(InputError, match="no such file"):
        load_box(tmp_path / "nothing")
    with pytest.raises(InputError, match="no such file"):
        load_box(tmp_path / "empty_folder_without_box")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="box.json: no such file"):
        read_hawc2_box(tmp_path / "empty")


# ----------------------------------------------------------------------------- TurbSim .bts
def write_bts(path, velocity, dz, dy, dt, uhub, zhub, zbottom, *, file_id=7, ntwr=0,
              description=b"made by the vawt tests", slopes=None):
    """A TurbSim full-field file from its published layout (TurbSim user's guide, readfile_BTS.m).

    velocity: (nt, 3, ny, nz) [m/s]. Scaling as TurbSim does: int16 over the full range.
    """
    nt, _, ny, nz = velocity.shape
    vmin = velocity.min(axis=(0, 2, 3))
    vmax = velocity.max(axis=(0, 2, 3))
    if slopes is None:
        slopes = 65535.0 / np.maximum(vmax - vmin, 1e-6)
    offsets = 32767.0 - vmax * slopes
    head = struct.pack("<h4i6f", file_id, nz, ny, ntwr, nt, dz, dy, dt, uhub, zhub, zbottom)
    head += b"".join(struct.pack("<2f", s, o) for s, o in zip(slopes, offsets, strict=True))
    head += struct.pack("<i", len(description)) + description
    counts = np.rint(velocity * slopes[None, :, None, None] + offsets[None, :, None, None])
    counts = np.clip(counts, -32768, 32767).astype("<i2")
    body = bytearray()
    for it in range(nt):
        body += counts[it].transpose(2, 1, 0).tobytes()  # iz slowest, iy, component fastest
        body += np.full(3 * ntwr, 7, dtype="<i2").tobytes()  # tower points, skipped on reading
    path.write_bytes(head + bytes(body))
    with np.errstate(divide="ignore", invalid="ignore"):  # the zero-slope case
        # what the file stores, decoded in float64
        return (counts - offsets[None, :, None, None]) / slopes[None, :, None, None]


@pytest.fixture
def bts_case(tmp_path):
    rng = np.random.default_rng(12)
    nt, ny, nz = 20, 5, 6
    uhub, dt = 10.0, 0.25
    velocity = rng.normal(0.0, 1.0, (nt, 3, ny, nz))
    velocity[:, 0] += uhub
    path = tmp_path / "case.bts"
    stored = write_bts(path, velocity, dz=3.0, dy=4.0, dt=dt, uhub=uhub, zhub=90.0,
                       zbottom=82.5, ntwr=2)
    return path, stored, uhub, dt


def test_bts_round_trip(bts_case):
    path, stored, uhub, dt = bts_case
    box = load_box(path)
    assert box.shape == (20, 5, 6)
    assert box.mean_wind_speed == pytest.approx(uhub, rel=1e-7)  # float32 header
    assert box.dx == pytest.approx(uhub * dt, rel=1e-6)  # frozen turbulence: x = uhub t
    assert box.y0 == pytest.approx(-2 * 4.0) and box.z0 == pytest.approx(82.5)
    it, iy, iz = 13, 3, 4
    # float32 slope/offset in the file vs float64 here: 1e-6 relative of the int16 range
    assert box.u[it, iy, iz] == pytest.approx(stored[it, 0, iy, iz] - uhub, abs=1e-4)
    assert box.v[it, iy, iz] == pytest.approx(stored[it, 1, iy, iz], abs=1e-4)
    np.testing.assert_allclose(box.w, stored[:, 2].astype(np.float32), atol=1e-4)
    np.testing.assert_allclose(box.u, (stored[:, 0] - uhub), atol=1e-4)


def test_bts_time_step_reaches_rotor_at_its_time(bts_case):
    """Time step it is what the hub sees at t = it dt (TurbSim's time axis = arrival order)."""
    path, stored, uhub, dt = bts_case
    box = load_box(path)
    y, z = box.y0 + 2 * box.dy, box.z0 + 3 * box.dz  # grid point (., 2, 3)
    t = dt * np.arange(20)
    u, _, _ = sample(box, 0.0, y, z, t)
    # grid points up to the rounding of y, z, t; the 1e-4 is the float32 decoding as above
    np.testing.assert_allclose(u, stored[:, 0, 2, 3] - uhub, atol=1e-4)


def test_bts_periodic_flag_accepted(tmp_path):
    velocity = np.ones((4, 3, 2, 2))
    write_bts(tmp_path / "p.bts", velocity, 1.0, 1.0, 0.1, 5.0, 50.0, 49.5, file_id=8)
    box = read_bts(tmp_path / "p.bts")
    assert box.shape == (4, 2, 2)


@pytest.mark.parametrize("cut", [1, 2, 40, 100])
def test_bts_truncated(bts_case, cut):
    path, *_ = bts_case
    path.write_bytes(path.read_bytes()[:-cut])
    with pytest.raises(InputError, match=r"case\.bts: truncated"):
        load_box(path)


def test_bts_truncated_header(tmp_path):
    (tmp_path / "h.bts").write_bytes(struct.pack("<h3i", 7, 4, 4, 0))
    with pytest.raises(InputError, match=r"h\.bts: truncated header"):
        load_box(tmp_path / "h.bts")


def test_bts_too_long(bts_case):
    path, *_ = bts_case
    path.write_bytes(path.read_bytes() + b"\0\0")
    with pytest.raises(InputError, match=r"case\.bts: too long"):
        load_box(path)


def test_bts_wrong_id(bts_case):
    path, *_ = bts_case
    raw = bytearray(path.read_bytes())
    raw[0:2] = struct.pack("<h", -99)  # a Bladed .wnd id
    path.write_bytes(bytes(raw))
    with pytest.raises(InputError, match=r"format id -99"):
        load_box(path)


def test_bts_zero_slope(tmp_path):
    write_bts(tmp_path / "z.bts", np.ones((3, 3, 2, 2)), 1.0, 1.0, 0.1, 5.0, 50.0, 49.5,
              slopes=np.array([1000.0, 0.0, 1000.0]))
    with pytest.raises(InputError, match=r"z\.bts: .*slopes non-zero"):
        load_box(tmp_path / "z.bts")


def test_box_files_are_box_json_and_its_components_or_the_bts(tmp_path, small_box):
    # what an FMU state records (the VawtRotor refuses a state whose files changed since)
    from vawt.io.boxes import box_files

    path = write_hawc2_box(tmp_path / "box", small_box)
    expected = {"": path.resolve(), **{f"files.{c}": (tmp_path / "box" / f"{c}.bin").resolve()
                                       for c in "uvw"}}
    assert box_files(path) == expected and box_files(tmp_path / "box") == expected
    assert box_files(tmp_path / "x.bts") == {"": (tmp_path / "x.bts").resolve()}
    with pytest.raises(InputError, match="no such file"):
        box_files(tmp_path / "none" / "box.json")
