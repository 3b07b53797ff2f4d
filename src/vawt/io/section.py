"""Read one airfoil section file of any supported format into a :class:`vawt.polars.Polar`.

For tools that work on a section by itself (``vawt stall``): the format is recognised from the
content (AeroDyn v15: a ``NumTabs`` key; CACTUS: ``Reynolds Number:`` blocks). The tables must
span -180..180 deg: a section by itself has no turbine file to give the deep-stall extension's
wedge (see :mod:`vawt.io.turbines`).
"""

from pathlib import Path

import numpy as np

from vawt.errors import InputError
from vawt.io.aerodyn import read_aerodyn
from vawt.io.airfoils import read_cactus
from vawt.polars import Polar, build_polar

#: Formats :func:`load_section` reads.
FORMATS = ("aerodyn", "cactus")


def detect_format(path: Path) -> str:
    """'aerodyn' or 'cactus' from the file's content; InputError for anything else."""
    path = Path(path)
    if path.is_dir():
        raise InputError(path, None, "is a folder, not an airfoil file")
    if not path.is_file():
        raise InputError(path, None, "no such airfoil file")
    text = path.read_text(errors="replace")
    if any(len(p := line.split()) > 1 and p[1] == "NumTabs" for line in text.splitlines()):
        return "aerodyn"
    if "Reynolds Number:" in text:
        return "cactus"
    raise InputError(path, None, f"not an airfoil file of a known format ({', '.join(FORMATS)})")


def load_section(path) -> Polar:
    """The polar of one airfoil file (AeroDyn v15 or CACTUS), named after the file's stem.

    Parameters
    ----------
    path : str or pathlib.Path
        The airfoil file.

    Returns
    -------
    Polar
    """
    path = Path(path)
    fmt = detect_format(path)
    if fmt == "aerodyn":
        tables, has_moment = read_aerodyn(path)
    else:
        tables, has_moment = read_cactus(path), True
    for k, t in enumerate(tables):
        if not (t.alpha[0] <= -np.pi + 1e-9 and t.alpha[-1] >= np.pi - 1e-9):
            raise InputError(path, f"table {k + 1}", "must span -180..180 deg (a section by "
                             "itself has no deep-stall extension)")
    # The aspect ratio only sets C_D,max of the deep-stall extension, which is not used here.
    return build_polar(path.stem, path.name, tables, np.inf, None, has_moment)
