"""WavePlatform: a swappable hydrodynamics FMU in C (FMI 2.0 co-simulation, source-code FMU).

Surge of a moored floating platform with radiation damping, quadratic (Morison-type) drag and a
JONSWAP wave excitation, integrated with fixed RK4 substeps. It has the variables of the Python
``SurgePlatform`` (inputs ``thrust``, ``external_force``; outputs ``surge_position``,
``surge_velocity``, ``surge_acceleration``; parameters ``mass``, ``natural_frequency``,
``damping_ratio``, ``initial_position``, ``initial_velocity``) plus its own, so that an SSP system
can point its platform component at either FMU. The model is described in
``docs/wave_platform.md``.

:func:`build` compiles the C sources beside this file with the system C compiler against the
FMI 2.0 headers shipped with fmpy and zips ``WavePlatform.fmu``. :func:`render_model_description`
and the ``names`` argument of :func:`build` give variants whose variables carry other names but
which run the same binary (used to test adapting a foreign FMU with ``fmutool -rename-from-csv``).

References
----------
K. Hasselmann et al., "Measurements of wind-wave growth and swell decay during the Joint North Sea
Wave Project (JONSWAP)", Dtsch. Hydrogr. Z. A8(12), 1973.
DNV, "Environmental conditions and environmental loads", DNV-RP-C205, 2010, section 3.5.5.
"""

from __future__ import annotations

import hashlib
import html
import os
import platform
import re
import shutil
import string
import subprocess
import sys
import tempfile
import uuid
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.etree import ElementTree
from xml.sax.saxutils import quoteattr

_HERE = Path(__file__).resolve().parent

#: Model identifier: name of the shared library and of the FMU file.
MODEL_IDENTIFIER = "WavePlatform"

#: C sources shipped in ``sources/`` and listed in ``<SourceFiles>`` (the headers ride along).
C_SOURCES = ("wave_model.c", "fmi2_interface.c", "fmi2_state.c")
C_HEADERS = ("wave_model.h", "fmi2_instance.h")

#: Header written by the build: the GUID compiled into the binary.
GUID_HEADER = "wave_platform_guid.h"

_TEMPLATE = _HERE / "modelDescription.xml.in"

#: Variable names in the order of ModelVariables (value reference = position + 1).
VARIABLE_NAMES = (
    "mass",
    "added_mass",
    "natural_frequency",
    "damping_ratio",
    "radiation_damping",
    "drag_coefficient",
    "initial_position",
    "initial_velocity",
    "significant_wave_height",
    "peak_period",
    "peak_enhancement",
    "excitation_gain",
    "seed",
    "wave_components",
    "thrust",
    "external_force",
    "surge_position",
    "surge_velocity",
    "surge_acceleration",
    "wave_elevation",
    "wave_force",
    "stiffness",
    "total_damping_ratio",
)

#: Compiler flags of the build (C99, warnings on, position-independent shared library).
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-fvisibility=hidden")

# fixed time stamp of the archive members, so that a rebuild of the same sources is byte-identical
_ZIP_DATE = (2024, 1, 1, 0, 0, 0)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("vawt-cosim")
    except PackageNotFoundError:
        return "0.1.0"


def guid() -> str:
    """Return the GUID of the FMU: a name-based UUID of the C sources and the XML template.

    Any change to the model changes the GUID, and the same sources always give the same GUID.

    Returns
    -------
    str
        ``{xxxxxxxx-xxxx-5xxx-xxxx-xxxxxxxxxxxx}``, the same string as compiled into the binary.
    """
    digest = hashlib.sha256()
    for name in (*C_HEADERS, *C_SOURCES):
        digest.update((_HERE / name).read_bytes())
    digest.update(_TEMPLATE.read_bytes())
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "vawt-cosim:" + digest.hexdigest())) + "}"


def fmi2_include_dir() -> Path:
    """Return the folder holding ``fmi2Functions.h``: the FMI 2.0 headers inside the fmpy package.

    Returns
    -------
    pathlib.Path
        ``<fmpy package>/c-code``.
    """
    import fmpy

    include = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (include / "fmi2Functions.h").is_file():
        raise FileNotFoundError(f"fmi2Functions.h not found in {include}: is fmpy installed?")
    return include


def _platform() -> tuple[str, str]:
    """FMI 2.0 platform folder and shared-library suffix of this machine."""
    if sys.maxsize <= 2**32:
        raise NotImplementedError("WavePlatform is built for 64-bit platforms only")
    system = platform.system()
    if system == "Linux":
        return "linux64", ".so"
    if system == "Darwin":
        return "darwin64", ".dylib"
    raise NotImplementedError(
        f"no build recipe for {system}: compile the sources/ of the FMU with its C compiler, e.g. "
        "'fmutool -input WavePlatform.fmu -compile-sources -output WavePlatform-built.fmu'"
    )


def _c_compiler() -> str:
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return candidate
    raise FileNotFoundError("no C compiler found: install gcc or set CC")


def write_sources(directory: str | os.PathLike) -> list[Path]:
    """Copy the C sources into ``directory`` and write the GUID header beside them.

    Parameters
    ----------
    directory : str or os.PathLike
        Destination folder (created if missing).

    Returns
    -------
    list of pathlib.Path
        The files written, headers first.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name in (*C_HEADERS, *C_SOURCES):
        written.append(Path(shutil.copyfile(_HERE / name, directory / name)))
    header = directory / GUID_HEADER
    header.write_text(
        "/* Written by fmus/wave_platform/__init__.py: the GUID of modelDescription.xml. */\n"
        "#ifndef WAVE_PLATFORM_GUID_H\n#define WAVE_PLATFORM_GUID_H\n"
        f'#define WAVE_PLATFORM_GUID "{guid()}"\n#endif\n'
    )
    written.insert(len(C_HEADERS), header)
    return written


def compile_library(
    library: str | os.PathLike, extra_flags: Sequence[str] = (), compiler: str | None = None
) -> Path:
    """Compile the C sources into the shared library of the FMU.

    Parameters
    ----------
    library : str or os.PathLike
        Path of the library to write, e.g. ``.../WavePlatform.so``.
    extra_flags : sequence of str, optional
        More compiler flags, e.g. ``("-Werror",)``.
    compiler : str, optional
        C compiler command; default ``$CC``, else ``cc``, ``gcc`` or ``clang``, whichever is found.

    Returns
    -------
    pathlib.Path
        ``library``.

    Raises
    ------
    RuntimeError
        If the compiler fails; the message holds its command line and output.
    """
    library = Path(library)
    library.parent.mkdir(parents=True, exist_ok=True)
    compiler = compiler or _c_compiler()
    link = "-dynamiclib" if platform.system() == "Darwin" else "-shared"
    with tempfile.TemporaryDirectory() as work:
        write_sources(work)
        command = [
            compiler,
            *CFLAGS,
            *extra_flags,
            link,
            "-I",
            work,
            "-I",
            str(fmi2_include_dir()),
            *(str(Path(work, name)) for name in C_SOURCES),
            "-o",
            str(library),
            "-lm",
        ]
        result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(
            f"compiling {MODEL_IDENTIFIER} failed ({' '.join(command)}):\n"
            f"{result.stdout}{result.stderr}"
        )
    return library


def render_model_description(
    names: Mapping[str, str] | None = None, model_name: str = MODEL_IDENTIFIER
) -> str:
    """Fill in the template ``modelDescription.xml.in``.

    Parameters
    ----------
    names : mapping of str to str, optional
        New names for some variables, keyed by their WavePlatform name (e.g.
        ``{"thrust": "Fx_in"}``); the others keep theirs.
    model_name : str, optional
        The ``modelName`` attribute.

    Returns
    -------
    str
        The XML text.
    """
    names = dict(names or {})
    unknown = sorted(set(names) - set(VARIABLE_NAMES))
    if unknown:
        raise KeyError(f"no WavePlatform variables named {unknown}; known: {list(VARIABLE_NAMES)}")
    template = _TEMPLATE.read_text(encoding="utf-8")
    # drop the template's own note
    template = re.sub(r"<!--.*?-->\n", "", template, count=1, flags=re.DOTALL)
    source_files = "\n".join(f"      <File name={quoteattr(name)}/>" for name in C_SOURCES)
    fields = {name: html.escape(names.get(name, name), quote=True) for name in VARIABLE_NAMES}
    fields.update(
        guid=guid(),
        model_name=html.escape(model_name, quote=True),
        version=_version(),
        source_files=source_files,
    )
    return string.Template(template).substitute(fields)


def _documentation(model_description: str) -> str:
    """``documentation/index.html``: the model in brief and a table of the variables."""
    root = ElementTree.fromstring(model_description)
    rows = []
    for variable in root.iter("ScalarVariable"):
        value = next(iter(variable))
        cells = (
            variable.get("name"),
            variable.get("causality"),
            value.tag,
            value.get("unit", ""),
            value.get("start", ""),
            variable.get("description", ""),
        )
        rows.append("<tr>" + "".join(f"<td>{html.escape(c or '')}</td>" for c in cells) + "</tr>")
    title = html.escape(root.get("modelName", MODEL_IDENTIFIER))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title></head>
<body>
<h1>{title}</h1>
<p>{html.escape(root.get("description", ""))}</p>
<p>Equation of motion, with the inputs held over each communication step:</p>
<pre>
(m + m_a) x'' = thrust + external_force + G eta(t) - k x - (c_s + c_r) x' - C_q |x'| x'
k   = stiffness if > 0, else (m + m_a) (2 pi f_n)^2        c_s = 2 zeta sqrt(k (m + m_a))
eta(t) = sum_i a_i cos(w_i t + phi_i),   a_i = sqrt(2 S(w_i) dw),   S = JONSWAP(H_s, T_p, gamma)
</pre>
<p>The N components lie one per equal bin between 0.5 and 4 times the peak frequency
2 pi / T_p, at a frequency drawn uniformly inside the bin, with a uniform random phase (splitmix64
generator started from <code>seed</code>); the amplitudes are scaled so that
4 sqrt(sum a_i^2 / 2) = H_s exactly. The ODE is integrated with classical RK4 substeps of at most
min(h, T_n / 50, T_min / 20, 0.25 M / (c + 2 C_q |v|)), where T_n = 1 / f_n and T_min is the period
of the highest wave component (see docs/wave_platform.md of vawt-cosim).</p>
<p>References: K. Hasselmann et al. (1973), Dtsch. Hydrogr. Z. A8(12); DNV-RP-C205 (2010),
section 3.5.5.</p>
<p>This is a source-code FMU: <code>sources/</code> holds the C99 sources (the FMI 2.0 headers are
not included, as the standard allows).</p>
<table border="1" cellpadding="3">
<tr><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
{chr(10).join(rows)}
</table>
</body></html>
"""


def _add(archive: zipfile.ZipFile, name: str, data: bytes, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o755 if executable else 0o644) << 16
    archive.writestr(info, data)


def write_fmu(
    path: str | os.PathLike,
    library: str | os.PathLike,
    names: Mapping[str, str] | None = None,
    model_name: str = MODEL_IDENTIFIER,
) -> Path:
    """Zip an FMU from a compiled library and a rendering of the model description.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.fmu`` file to write.
    library : str or os.PathLike
        The shared library made by :func:`compile_library`.
    names, model_name
        As for :func:`render_model_description`.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    folder, suffix = _platform()
    model_description = render_model_description(names, model_name)
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        sources = write_sources(work)
        with zipfile.ZipFile(path, "w") as archive:
            _add(archive, "modelDescription.xml", model_description.encode("utf-8"))
            _add(
                archive,
                f"binaries/{folder}/{MODEL_IDENTIFIER}{suffix}",
                Path(library).read_bytes(),
                executable=True,
            )
            for source in sources:
                _add(archive, f"sources/{source.name}", source.read_bytes())
            _add(archive, "documentation/index.html", _documentation(model_description).encode())
    return path


def build(
    out_dir: str | os.PathLike,
    names: Mapping[str, str] | None = None,
    model_name: str = MODEL_IDENTIFIER,
    filename: str | None = None,
) -> Path:
    """Compile the C sources and write ``WavePlatform.fmu`` into ``out_dir``.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Destination folder (created if missing).
    names : mapping of str to str, optional
        New names for some variables (see :func:`render_model_description`); the binary is the same.
    model_name : str, optional
        The ``modelName`` of the description.
    filename : str, optional
        Name of the FMU file; default ``WavePlatform.fmu``.

    Returns
    -------
    pathlib.Path
        Path of the FMU written.
    """
    out_dir = Path(out_dir)
    _, suffix = _platform()
    with tempfile.TemporaryDirectory() as work:
        library = compile_library(Path(work, MODEL_IDENTIFIER + suffix))
        return write_fmu(
            out_dir / (filename or f"{MODEL_IDENTIFIER}.fmu"), library, names, model_name
        )
