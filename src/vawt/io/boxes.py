"""Reading and writing turbulence boxes: HAWC2 binary Mann boxes and TurbSim ``.bts`` files.

This is the one module that touches turbulence files; it validates them strictly and every
error (:class:`~vawt.errors.InputError`) names the file and what is wrong.

HAWC2 box (what ``vawt wind generate`` writes)
----------------------------------------------
A folder with ``u.bin``, ``v.bin``, ``w.bin``: each the ``nx * ny * nz`` little-endian float32
values of one component in C order of ``(nx, ny, nz)``: x index slowest, z fastest, the layout
HAWC2's ``begin mann`` block reads (``box_dim_u nx dx``, ``box_dim_v ny dy``,
``box_dim_w nz dz``) and hipersim's ``to_hawc2`` writes. Plane ``i`` reaches the rotor at
``t = i dx / U`` (HAWC2 reads the box with increasing x). Beside them ``box.json`` holds the grid
and how the box was made (:data:`BOX_JSON_KEYS`).

TurbSim full-field ``.bts``
---------------------------
Header: int16 format id (7: not periodic, 8: periodic), int32 ``nz, ny, ntwr, nt``, float32
``dz, dy, dt, uhub, zhub, zbottom``, then float32 ``(slope, offset)`` for u, for v and for w
(interleaved pairs), int32 ``nchar`` and ``nchar`` bytes of description; then for each of the
``nt`` time steps int16 values for ``iz`` (slowest), ``iy``, component (fastest), followed by the
``ntwr`` tower points times 3 components. Velocity = (int16 - offset) / slope. Time step ``it``
becomes plane ``i = it`` (frozen turbulence, ``dx = uhub dt``), so the field reaches the rotor
in the order TurbSim wrote it; ``y`` is centred on the hub (``y0 = -(ny - 1) dy / 2``),
``z0 = zbottom``. ``uhub`` is the box's mean wind speed and is subtracted from u, so the box holds
the deviations from the advection speed (fluctuations plus any mean shear TurbSim added).
Tower points are skipped.

References
----------
T. J. Larsen, A. M. Hansen, "How 2 HAWC2, the user's manual", Risoe-R-1597, DTU Wind Energy,
section on the Mann turbulence box input.
B. J. Jonkman, "TurbSim User's Guide: Version 1.50", NREL/TP-500-46198 (2009), appendix on the
binary full-field ``.bts`` format; readfile_BTS.m of the OpenFAST matlab-toolbox.
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numpy as np

from vawt.errors import InputError
from vawt.turbulence import TurbulenceBox

#: the one format identifier written into and accepted from ``box.json``
BOX_FORMAT = "hawc2"

#: what ``box.json`` describes (written verbatim; read back for information)
LAYOUT = (
    "one file per component, nx*ny*nz little-endian float32 in C order of (nx, ny, nz): "
    "x index slowest, z fastest (HAWC2 Mann box)"
)
ORIENTATION = (
    "plane i reaches the rotor axis x = 0 at t = i*dx/U (HAWC2 reads the box with increasing x); "
    "index j along +y (left looking downwind) from y0, index k up from height z0; "
    "u along +x downwind, v along +y, w up; fluctuations only, the mean wind is mean_wind_speed"
)

#: keys of box.json: name -> (required, type, meaning)
BOX_JSON_KEYS = {
    "format": (True, str, f"always {BOX_FORMAT!r}"),
    "files": (True, dict, "component -> file name beside box.json, keys u, v, w"),
    "nx": (True, int, "grid points along the wind"),
    "ny": (True, int, "grid points laterally"),
    "nz": (True, int, "grid points vertically"),
    "dx": (True, float, "grid spacing along the wind [m]"),
    "dy": (True, float, "lateral grid spacing [m]"),
    "dz": (True, float, "vertical grid spacing [m]"),
    "mean_wind_speed": (True, float, "advection speed U [m/s]"),
    "y0": (True, float, "lateral coordinate of index (., 0, .) [m]"),
    "z0": (True, float, "height of index (., ., 0) above ground [m]"),
    "layout": (False, str, "byte layout (informative)"),
    "orientation": (False, str, "axis and component convention (informative)"),
    "turbulence_intensity": (False, float, "requested std(u)/U [-]"),
    "turbulence_intensity_box": (False, float, "std(u)/U over the whole box [-]"),
    "ti_scaling": (False, str, "how the box was scaled to the TI (vawt.mann.TI_SCALINGS)"),
    "length_scale": (False, float, "Mann length scale L [m]"),
    "gamma": (False, float, "Mann shear distortion parameter Gamma [-]"),
    "alphaepsilon": (False, float, "Mann spectral level alpha*epsilon^(2/3) [m^(4/3)/s^2]"),
    "seed": (False, int, "random seed"),
    "high_frequency_compensation": (False, int, "hipersim HighFreqComp (0, 1, 2)"),
    "duration": (False, float, "simulation time the box was sized for [s]"),
    "generator": (False, str, "program that made the box"),
}


def _fail(path, what: str) -> InputError:
    return InputError(path, None, what)


def _check_finite(path, name: str, array: np.ndarray) -> None:
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise _fail(path, f"component {name}: {int(bad.sum())} non-finite values (NaN or inf), "
                          f"the first at index {index}")


# --------------------------------------------------------------------------- HAWC2 box + box.json
def read_box_json(path) -> dict:
    """Read and validate ``box.json``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``box.json`` file.

    Returns
    -------
    dict
        The metadata with types checked (:data:`BOX_JSON_KEYS`).

    Raises
    ------
    InputError
        Unreadable JSON, a missing or unknown key, a value of the wrong type or out of range.
    """
    path = Path(path)
    try:
        meta = json.loads(path.read_text())
    except FileNotFoundError:
        raise _fail(path, "no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise _fail(path, f"not readable as JSON ({err})") from None
    if not isinstance(meta, dict):
        raise _fail(path, "must hold a JSON object")
    unknown = sorted(set(meta) - set(BOX_JSON_KEYS))
    if unknown:
        raise _fail(path, f"unknown keys {unknown}; allowed: {sorted(BOX_JSON_KEYS)}")
    for key, (required, kind, meaning) in BOX_JSON_KEYS.items():
        if key not in meta:
            if required:
                raise _fail(path, f"missing key {key!r} ({meaning})")
            continue
        value = meta[key]
        ok = (
            isinstance(value, (int, float)) and not isinstance(value, bool)
            if kind is float
            else isinstance(value, kind) and not (kind is int and isinstance(value, bool))
        )
        if not ok:
            raise _fail(path, f"key {key!r} = {value!r} must be of type {kind.__name__} "
                              f"({meaning})")
        if kind is float and not math.isfinite(value):
            raise _fail(path, f"key {key!r} = {value!r} must be finite ({meaning})")
    if meta["format"] != BOX_FORMAT:
        raise _fail(path, f"key 'format' = {meta['format']!r}; allowed: {BOX_FORMAT!r}")
    for key in ("nx", "ny", "nz"):
        if meta[key] < (1 if key == "nx" else 2):
            raise _fail(path, f"key {key!r} = {meta[key]} must be >= {1 if key == 'nx' else 2}")
    for key in ("dx", "dy", "dz"):
        if meta[key] <= 0:
            raise _fail(path, f"key {key!r} = {meta[key]} m must be > 0")
    if meta["mean_wind_speed"] < 0:
        raise _fail(path, f"key 'mean_wind_speed' = {meta['mean_wind_speed']} m/s must be >= 0")
    files = meta["files"]
    if sorted(files) != ["u", "v", "w"] or not all(isinstance(f, str) for f in files.values()):
        raise _fail(path, f"key 'files' = {files!r} must map exactly 'u', 'v', 'w' to file names")
    return meta


def _box_json(path) -> Path:
    """The ``box.json`` that ``path`` names: the file itself, or the one in the folder."""
    path = Path(path)
    return path / "box.json" if path.is_dir() else path


def _component_file(json_path, meta, name) -> Path:
    """The file of component ``name`` (u, v or w) that ``box.json`` names, beside it."""
    return json_path.parent / meta["files"][name]


def read_hawc2_box(path) -> TurbulenceBox:
    """Read a HAWC2 box: ``box.json`` and the three component files it names.

    Parameters
    ----------
    path : str or os.PathLike
        ``box.json`` or the folder holding it.

    Returns
    -------
    TurbulenceBox
        float32 components; ``source`` is the ``box.json`` path.

    Raises
    ------
    InputError
        Bad metadata, a missing component file, a file of the wrong size (truncated or too
        long for ``nx * ny * nz`` float32), or non-finite values.
    """
    path = _box_json(path)
    meta = read_box_json(path)
    shape = (meta["nx"], meta["ny"], meta["nz"])
    expected = 4 * shape[0] * shape[1] * shape[2]
    components = []
    for name in "uvw":
        file = _component_file(path, meta, name)
        if not file.is_file():
            raise _fail(file, f"component {name} missing (named in {path.name})")
        size = file.stat().st_size
        if size != expected:
            kind = "truncated" if size < expected else "too long"
            raise _fail(file, f"{kind}: holds {size} bytes, but {path.name} (nx, ny, nz) = {shape} "
                              f"needs {expected} bytes of float32")
        data = np.fromfile(file, dtype="<f4").reshape(shape)
        _check_finite(file, name, data)
        components.append(data.astype(np.float32, copy=False))
    return TurbulenceBox(*components, meta["dx"], meta["dy"], meta["dz"],
                         meta["mean_wind_speed"], meta["y0"], meta["z0"], source=str(path))


def write_hawc2_box(folder, box: TurbulenceBox, metadata: dict | None = None) -> Path:
    """Write a box as a HAWC2 Mann box (``u.bin``, ``v.bin``, ``w.bin``) plus ``box.json``.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder, created if missing; existing box files in it are replaced.
    box : TurbulenceBox
        The field; written as little-endian float32.
    metadata : dict, optional
        Optional keys of :data:`BOX_JSON_KEYS` (how the box was made: ``turbulence_intensity``,
        ``length_scale``, ``gamma``, ``alphaepsilon``, ``seed``, ...). Grid keys come from ``box``.

    Returns
    -------
    pathlib.Path
        The ``box.json`` written.

    Raises
    ------
    ValueError
        If ``metadata`` holds a grid key or a key not in :data:`BOX_JSON_KEYS`.
    """
    folder = Path(folder)
    metadata = dict(metadata or {})
    grid_keys = {k for k, (required, _, _) in BOX_JSON_KEYS.items() if required}
    bad = sorted((set(metadata) - set(BOX_JSON_KEYS)) | (set(metadata) & grid_keys))
    if bad:
        optional = sorted(set(BOX_JSON_KEYS) - grid_keys)
        raise InputError(
            "write_hawc2_box", "metadata", f"keys {bad} not allowed; allowed: {optional}"
        )
    folder.mkdir(parents=True, exist_ok=True)
    nx, ny, nz = box.shape
    files = {name: f"{name}.bin" for name in "uvw"}
    for name in "uvw":
        np.ascontiguousarray(getattr(box, name), dtype="<f4").tofile(folder / files[name])
    meta = {
        "format": BOX_FORMAT, "layout": LAYOUT, "orientation": ORIENTATION, "files": files,
        "nx": nx, "ny": ny, "nz": nz, "dx": box.dx, "dy": box.dy, "dz": box.dz,
        "mean_wind_speed": box.mean_wind_speed, "y0": box.y0, "z0": box.z0, **metadata,
    }
    path = folder / "box.json"
    path.write_text(json.dumps(meta, indent=2) + "\n")
    return path


# --------------------------------------------------------------------------- TurbSim .bts
_BTS_HEADER = struct.Struct("<h4i6f6fi")  # id; nz ny ntwr nt; dz dy dt uhub zhub zbottom; 3 pairs


def read_bts(path) -> TurbulenceBox:
    """Read a TurbSim binary full-field ``.bts`` file as a frozen box (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.bts`` file.

    Returns
    -------
    TurbulenceBox
        ``nx = nt``, ``dx = uhub * dt``, ``mean_wind_speed = uhub``, u less ``uhub``; float32.

    Raises
    ------
    InputError
        Unknown format id, non-positive sizes or spacings, a truncated header or data, trailing
        bytes, or scaling that gives non-finite velocities.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise _fail(path, "no such file") from None
    if len(raw) < _BTS_HEADER.size:
        raise _fail(path, f"truncated header: {len(raw)} bytes, the header alone needs "
                          f"{_BTS_HEADER.size}")
    head = _BTS_HEADER.unpack_from(raw)
    file_id, nz, ny, ntwr, nt = head[:5]
    dz, dy, dt, uhub, zhub, zbottom = head[5:11]
    slope = np.array(head[11:17:2], dtype=np.float64)
    offset = np.array(head[12:17:2], dtype=np.float64)
    nchar = head[17]
    if file_id not in (7, 8):
        raise _fail(path, f"format id {file_id}; a TurbSim full-field file has 7 or 8")
    if nz < 2 or ny < 2 or nt < 1 or ntwr < 0 or nchar < 0:
        raise _fail(path, f"bad sizes nz={nz}, ny={ny}, ntwr={ntwr}, nt={nt}, nchar={nchar} "
                          "(need nz, ny >= 2, nt >= 1, ntwr, nchar >= 0)")
    for key, value in (("dz", dz), ("dy", dy), ("dt", dt), ("uhub", uhub)):
        if not (math.isfinite(value) and value > 0):
            raise _fail(path, f"{key} = {value} must be finite and > 0")
    if not (math.isfinite(zbottom) and np.all(np.isfinite(slope)) and np.all(slope != 0)
            and np.all(np.isfinite(offset))):
        raise _fail(path, f"zbottom = {zbottom}, slopes {slope.tolist()}, offsets "
                          f"{offset.tolist()}: must be finite, slopes non-zero")
    start = _BTS_HEADER.size + nchar
    per_step = 3 * (ny * nz + ntwr)
    expected = start + 2 * per_step * nt
    if len(raw) != expected:
        kind = "truncated" if len(raw) < expected else "too long"
        raise _fail(path, f"{kind}: {len(raw)} bytes, but the header (nz={nz}, ny={ny}, "
                          f"ntwr={ntwr}, nt={nt}, nchar={nchar}) needs {expected}")
    data = np.frombuffer(raw, dtype="<i2", offset=start).reshape(nt, per_step)
    grid = data[:, : 3 * ny * nz].reshape(nt, nz, ny, 3)
    velocity = (grid.astype(np.float64) - offset) / slope  # (TurbSim guide: (int - off) / slope)
    _check_finite(path, "uvw", velocity)
    u, v, w = (np.ascontiguousarray(velocity[..., c].transpose(0, 2, 1)) for c in range(3))
    u -= uhub
    return TurbulenceBox(
        u.astype(np.float32), v.astype(np.float32), w.astype(np.float32),
        dx=uhub * dt, dy=dy, dz=dz, mean_wind_speed=uhub,
        y0=-(ny - 1) * dy / 2.0, z0=zbottom, source=str(path),
    )


# --------------------------------------------------------------------------- dispatch
def box_files(path) -> dict:
    """The files :func:`load_box` reads for ``path``, by the key that names them.

    For an FMU state that records which files its model was built from (the VawtRotor FMU
    refuses a state whose files have changed since).

    Parameters
    ----------
    path : str or os.PathLike
        As for :func:`load_box`.

    Returns
    -------
    dict of str to pathlib.Path
        ``""``: the ``.bts`` file or the ``box.json``; for a HAWC2 box also ``"files.u"``,
        ``"files.v"``, ``"files.w"``: the component files it names; every path resolved.

    Raises
    ------
    InputError
        If ``path`` is no box, or its ``box.json`` is not valid (:func:`read_box_json`).
    """
    path = Path(path)
    if path.suffix.lower() == ".bts":
        return {"": path.resolve()}
    path = _box_json(path)
    meta = read_box_json(path)
    return {"": path.resolve(), **{f"files.{name}": _component_file(path, meta, name).resolve()
                                   for name in "uvw"}}


def load_box(path) -> TurbulenceBox:
    """Read a box by what ``path`` is: a ``.bts`` file, a ``box.json``, or a folder holding one.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    TurbulenceBox

    Raises
    ------
    InputError
        If the path is none of these, or the files are bad (see the readers).
    """
    path = Path(path)
    if path.suffix.lower() == ".bts":
        return read_bts(path)
    if path.is_dir() or path.suffix.lower() == ".json":
        return read_hawc2_box(path)
    if not path.exists():
        raise _fail(path, "no such file or folder")
    raise _fail(path, "not a turbulence box: expected a TurbSim .bts file, a box.json, or a "
                      "folder holding box.json")
