"""Read turbine files (TOML) into :class:`vawt.turbine.Turbine` and validate them strictly.

A turbine file holds::

    name = "sandia17m"
    blades = 2                       # number of real blades N_b
    fluid_density = 1.001            # [kg/m3] (old name: air_density)
    dynamic_viscosity = 1.824e-5     # [Pa s]
    rows = 20                        # default rows N_r (blade elements)
    columns = 36                     # default columns N_c (azimuth), a multiple of blades
    rotor_center_height = 13.0       # [m] equator above ground, for sampling wind fields
    description = "..."              # optional
    [airfoils.NAME]                  # one table per airfoil used by the blade
    file = "../airfoils/X.dat"       # relative to the turbine file
    format = "cactus" | "merz" | "aerodyn"   # aerodyn: AeroDyn v15 (AirfoilInfo v1.01)
    id = "naca0012"                  # merz format only: the airfoil id in the library
    reynolds_interpolation = "grid"  # or "breakpoints" (the author's), vawt.polars.build_polar
    [blade]
    node_r = [...]                   # node radius [m], >= 0
    node_z = [...]                   # node height from the equator [m], bottom to top (a blade
                                     # given top to bottom is reversed on reading)
    node_offset = [...]              # optional tangential offset [m]
    chord = [...] or c               # per element [m], > 0
    twist_deg = [...] or t           # per element [deg]
    airfoil = [...] or "NAME"        # per element

Every relative path is taken relative to the turbine file; errors show the resolved path.
Options, the mount point, struts and the column: :mod:`vawt.io.turbine_extras`.
Unknown keys are errors; every error names the file, the key and the allowed range.
"""

import tomllib
from pathlib import Path

import numpy as np

from vawt.errors import InputError
from vawt.io import turbine_extras as extras
from vawt.io.aerodyn import read_aerodyn
from vawt.io.airfoils import read_cactus, read_merz_library
from vawt.io.bundled import models_dir
from vawt.polars import (
    REYNOLDS_INTERPOLATIONS,
    DeepStallExtension,
    Polar,
    blade_aspect_ratio,
    build_polar,
)
from vawt.turbine import Turbine, check_columns

_TOP_KEYS = {
    "name": str,
    "description": str,
    "blades": int,
    **extras.TOP_KEYS,
    "dynamic_viscosity": float,
    "rows": int,
    "columns": int,
    "rotor_center_height": float,
    "airfoils": dict,
    "blade": dict,
}
_REQUIRED = {
    "name",
    "blades",
    "dynamic_viscosity",
    "rows",
    "columns",
    "airfoils",
    "blade",
}
_BLADE_KEYS = {"node_r", "node_z", "node_offset", "chord", "twist_deg", "airfoil",
               *extras.BLADE_KEYS}
_EXTENSION_KEYS = {"tail_angle_deg", "nose_angle_deg", "nose_radius"}
_AIRFOIL_KEYS = {"file", "format", "id", "reynolds_interpolation"} | _EXTENSION_KEYS


def resolve_turbine_path(name_or_path) -> Path:
    """A turbine file: an existing file, else the bundled ``models/turbines/NAME.toml``.

    A bundled name wins over a folder of the same name in the working directory (``rm2`` the
    turbine, not ``./rm2/`` the results of an earlier run).
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    bundled = models_dir() / "turbines" / f"{path.name}.toml"
    if path.suffix != ".toml" and len(path.parts) == 1 and bundled.is_file():
        return bundled
    if path.suffix == ".toml" or path.exists() or len(path.parts) > 1:
        what = "is a folder, not a turbine file" if path.is_dir() else "no such turbine file"
        raise InputError(path, "turbine", what)
    names = sorted(p.stem for p in (models_dir() / "turbines").glob("*.toml"))
    raise InputError(name_or_path, "turbine", f"unknown turbine; bundled ones are {names}")


def _typed(path, key, value, kind):
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise InputError(path, key, f"must be of type {kind.__name__}, got {value!r}")
    return value


def _positive(path, key, value, minimum=0.0, strict=True):
    if (value <= minimum) if strict else (value < minimum):
        rel = ">" if strict else ">="
        raise InputError(path, key, f"must be {rel} {minimum}, got {value}")
    return value


def _per_element(path, blade, key, n, kind):
    value = blade.get(key)
    if isinstance(value, list):
        if len(value) != n:
            raise InputError(
                path, f"blade.{key}", f"needs {n} values (one per element), got {len(value)}"
            )
        return [_typed(path, f"blade.{key}", v, kind) for v in value]
    return [_typed(path, f"blade.{key}", value, kind)] * n


def _blade(path, blade):
    unknown = set(blade) - _BLADE_KEYS
    if unknown:
        raise InputError(
            path, f"blade.{sorted(unknown)[0]}", f"unknown key; allowed: {sorted(_BLADE_KEYS)}"
        )
    for key in ("node_r", "node_z", "chord", "twist_deg", "airfoil"):
        if key not in blade:
            raise InputError(path, f"blade.{key}", "missing")
    r = np.array([_typed(path, "blade.node_r", v, float) for v in blade["node_r"]])
    z = np.array([_typed(path, "blade.node_z", v, float) for v in blade["node_z"]])
    if r.size < 2:
        raise InputError(path, "blade.node_r", f"needs at least two nodes, got {r.size}")
    if z.size != r.size:
        raise InputError(path, "blade.node_z", f"needs {r.size} values like node_r, got {z.size}")
    off = np.zeros_like(r)
    if "node_offset" in blade:
        off = np.array([_typed(path, "blade.node_offset", v, float) for v in blade["node_offset"]])
        if off.size != r.size:
            raise InputError(path, "blade.node_offset", f"needs {r.size} values, got {off.size}")
    if np.any(r < 0):
        raise InputError(path, "blade.node_r", "radius must be >= 0 m")
    n = r.size - 1
    chord = np.array(_per_element(path, blade, "chord", n, float))
    if np.any(chord <= 0):
        raise InputError(path, "blade.chord", f"must be > 0 m, got {chord.min()}")
    twist = np.radians(_per_element(path, blade, "twist_deg", n, float))
    foil = tuple(_per_element(path, blade, "airfoil", n, str))
    lengths = np.sqrt(np.diff(r) ** 2 + np.diff(z) ** 2 + np.diff(off) ** 2)
    if np.any(lengths <= 0):
        raise InputError(path, "blade.node_r/node_z", "two consecutive nodes coincide")
    if np.any(0.5 * (r[1:] + r[:-1]) <= 0):
        raise InputError(path, "blade.node_r", "an element lies on the axis (centroid radius 0)")
    return _bottom_to_top(path, r, z, off, chord, twist, foil)


def _bottom_to_top(path, r, z, off, chord, twist, foil):
    """Nodes from the bottom up: the order that makes the chord point tail-backwards.

    The airfoil axes follow the node order (PHYSICS 1: z_a = x_a x y_a along the span), so a
    blade given top to bottom would fly tail first. It is reversed here; a blade whose height
    does not change monotonically is refused.
    """
    dz = np.diff(z)
    if np.all(dz > 0):
        return r, z, off, chord, twist, foil
    if np.all(dz < 0):
        return r[::-1], z[::-1], off[::-1], chord[::-1], twist[::-1], foil[::-1]
    k = int(np.flatnonzero(np.sign(dz) != np.sign(dz[0]))[0]) + 1
    raise InputError(
        path, "blade.node_z",
        "must change monotonically from node to node (bottom to top, or top to bottom, which "
        f"is reversed on reading); the direction changes at node {k} (z = {z[k]:g} m)",
    )


def _polar(path, name, spec, aspect_ratio) -> Polar:
    where = f"airfoils.{name}"
    unknown = set(spec) - _AIRFOIL_KEYS
    if unknown:
        raise InputError(
            path, f"{where}.{sorted(unknown)[0]}", f"unknown key; allowed: {sorted(_AIRFOIL_KEYS)}"
        )
    if "file" not in spec or "format" not in spec:
        raise InputError(path, where, "needs 'file' and 'format'")
    if not isinstance(spec["file"], str):
        raise InputError(path, f"{where}.file", f"must be a path (a string), got {spec['file']!r}")
    table_path = _table_path(path, spec["file"])
    if not table_path.is_file():
        raise InputError(
            path, f"{where}.file",
            f"no such airfoil table {str(table_path)!r} ({spec['file']!r} taken relative to the "
            "turbine file)",
        )
    fmt = spec["format"]
    if fmt == "cactus":
        tables, extension = read_cactus(table_path), None
    elif fmt == "merz":
        if "id" not in spec:
            raise InputError(path, f"{where}.id", "the merz format needs the airfoil id")
        tables, extension = read_merz_library(table_path, spec["id"])
    elif fmt == "aerodyn":
        tables, has_moment = read_aerodyn(table_path)
        extension = None
    else:
        raise InputError(
            path, f"{where}.format", f"must be 'cactus', 'merz' or 'aerodyn', got {fmt!r}"
        )
    if _EXTENSION_KEYS & set(spec):
        extension = _extension(path, where, spec)
    full = all(t.alpha[0] <= -np.pi + 1e-9 and t.alpha[-1] >= np.pi - 1e-9 for t in tables)
    if not full and extension is None:
        raise InputError(
            path, where, f"the table {table_path} stops short of +-180 deg; give the deep-stall "
            "extension's wedge (R 2.7-2.13): tail_angle_deg = [neg, pos], nose_angle_deg = "
            "[neg, pos], nose_radius (over chord); the author's NACA 0012 library uses "
            "[-5, 5], [-5, 5], 0.1")
    scheme = spec.get("reynolds_interpolation", "grid")
    if scheme not in REYNOLDS_INTERPOLATIONS:
        raise InputError(path, f"{where}.reynolds_interpolation",
                         f"must be one of {list(REYNOLDS_INTERPOLATIONS)}, got {scheme!r}")
    return build_polar(name, table_path.name, tables, aspect_ratio, extension,
                       has_moment=fmt != "aerodyn" or has_moment, reynolds_interpolation=scheme)


def _extension(path, where, spec) -> DeepStallExtension:
    """The deep-stall extension given in the turbine file (R 2.7-2.13)."""
    missing = sorted(_EXTENSION_KEYS - set(spec))
    if missing:
        raise InputError(path, f"{where}.{missing[0]}", "the deep-stall extension needs "
                         f"all of {sorted(_EXTENSION_KEYS)}")
    pairs = {}
    for key in ("tail_angle_deg", "nose_angle_deg"):
        value = spec[key]
        if not (isinstance(value, list) and len(value) == 2):
            raise InputError(path, f"{where}.{key}", f"must be [negative side, positive side] in "
                             f"degrees, got {value!r}")
        pair = [_typed(path, f"{where}.{key}", v, float) for v in value]
        if not all(0.0 <= abs(v) <= 90.0 for v in pair):
            raise InputError(path, f"{where}.{key}",
                             f"angles must lie in [-90, 90] deg, got {pair}")
        pairs[key] = tuple(np.radians(pair))
    radius = _typed(path, f"{where}.nose_radius", spec["nose_radius"], float)
    if not 0.0 <= radius <= 0.5:
        raise InputError(path, f"{where}.nose_radius", f"must be in [0, 0.5] chords, got {radius}")
    return DeepStallExtension(tail_angle=pairs["tail_angle_deg"],
                              nose_angle=pairs["nose_angle_deg"], nose_radius=radius)


def _table_path(turbine_path, file) -> Path:
    """An airfoil table's path: ``file`` taken relative to the turbine file, resolved."""
    return (Path(turbine_path).parent / file).resolve()


def _read_turbine_toml(name_or_path):
    """(path, the parsed TOML tables) of a turbine name or path; InputError for bad TOML."""
    path = resolve_turbine_path(name_or_path)
    try:
        return path, tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError(path, "syntax", f"not valid TOML: {exc}") from None


def turbine_files(name_or_path) -> dict:
    """The files :func:`load_turbine` reads for ``name_or_path``, by the key that names them.

    For an FMU state that records which files its model was built from (the VawtRotor FMU
    refuses a state whose files have changed since).

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        As for :func:`load_turbine`.

    Returns
    -------
    dict of str to pathlib.Path
        ``""``: the turbine file; ``"airfoils.NAME.file"``: each airfoil table it names (also
        one the blade does not use), every path resolved.

    Raises
    ------
    InputError
        If there is no such turbine or the file is not valid TOML.
    """
    path, data = _read_turbine_toml(name_or_path)
    files = {"": path.resolve()}
    airfoils = data.get("airfoils")
    for name, spec in (airfoils.items() if isinstance(airfoils, dict) else ()):
        if isinstance(spec, dict) and isinstance(spec.get("file"), str):
            files[f"airfoils.{name}.file"] = _table_path(path, spec["file"])
    return files


def load_turbine(name_or_path) -> Turbine:
    """Load and validate a turbine file.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A bundled turbine name (``sandia17m``, ``sandia34m``, ``merz2012_130m``) or a path.

    Returns
    -------
    Turbine

    Raises
    ------
    InputError
        Naming the file, the key and what is allowed.
    """
    path, data = _read_turbine_toml(name_or_path)
    unknown = set(data) - set(_TOP_KEYS)
    if unknown:
        raise InputError(path, sorted(unknown)[0], f"unknown key; allowed: {sorted(_TOP_KEYS)}")
    missing = _REQUIRED - set(data)
    if missing:
        raise InputError(path, sorted(missing)[0], "missing")
    top = {k: _typed(path, k, data[k], kind) for k, kind in _TOP_KEYS.items() if k in data}
    blades = _positive(path, "blades", top["blades"], 1, strict=False)
    density = extras.fluid_density(path, top)
    _positive(path, "dynamic_viscosity", top["dynamic_viscosity"])
    _positive(path, "rows", top["rows"], 2, strict=False)
    columns = _positive(path, "columns", top["columns"], 2, strict=False)
    check_columns(path, "columns", columns, blades)
    r, z, off, chord, twist, foil = _blade(path, top["blade"])
    missing_foils = sorted(set(foil) - set(top["airfoils"]))
    if missing_foils:
        raise InputError(
            path,
            "blade.airfoil",
            f"airfoil {missing_foils[0]!r} has no [airfoils.{missing_foils[0]}] table",
        )
    lengths = np.sqrt(np.diff(r) ** 2 + np.diff(z) ** 2 + np.diff(off) ** 2)
    aspect_ratio = blade_aspect_ratio(lengths, chord)  # (R 2.7)
    struts = extras.struts(path, top, r, z, top["airfoils"])
    used = set(foil) | {s.airfoil for s in struts if s.airfoil is not None}
    polars = {
        name: _polar(path, name, spec, aspect_ratio)
        for name, spec in top["airfoils"].items()
        if name in used
    }
    mount_point, preset_pitch = extras.mount(path, top["blade"])
    return Turbine(
        name=top["name"],
        source=str(path.name),
        blades=blades,
        fluid_density=density,
        dynamic_viscosity=top["dynamic_viscosity"],
        rows=top["rows"],
        columns=columns,
        rotor_center_height=top.get("rotor_center_height", float(np.max(np.abs(z)))),
        node_r=r,
        node_z=z,
        node_offset=off,
        chord=chord,
        twist=twist,
        airfoil=foil,
        polars=polars,
        mount_point=mount_point,
        preset_pitch=preset_pitch,
        options=extras.options(path, top),
        struts=struts,
        column=extras.column(path, top, r),
        operating_rotor_speed=extras.operating_speed(path, top),
    )
