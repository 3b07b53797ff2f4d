"""Build the FMUs: ``vawt build-fmus [--out DIR] [--only NAME ...] [--no-shim]``.

Writes ``<Model>.fmu`` for VawtRotor, SoftStallGenerator, SurgePlatform and WindSource (and
WavePlatform when :mod:`vawt_fmus.wave_platform` is present) into :func:`default_out` or
``--out``.

Each archive is pythonfmu's (the slave file, pythonfmu's Python files, its binaries) plus, in
``resources/``, the ``vawt`` sources, the support module and, for VawtRotor, the bundled
turbines and airfoils (``resources/models``); ``documentation/`` holds index.html and
externalDependencies.txt. The modelDescription.xml is completed by
:func:`fmus.model_description.complete`. On Linux the binary ``binaries/linux64/<Model>.so`` is
the status shim (``fmus/shim/fmi2_status_shim.c``, compiled with the system C compiler against
fmpy's FMI 2.0 headers) in front of pythonfmu's library, shipped beside it as
``libpythonfmu-export.so``; ``--no-shim`` keeps pythonfmu's binary as it is.
"""

import argparse
import atexit
import contextlib
import importlib
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

import vawt
import vawt.io.bundled
from vawt.numba_cache import package_digest
from vawt_fmus import documentation
from vawt_fmus.model_description import complete

HERE = Path(__file__).resolve().parent


def default_out() -> Path:
    """Default output folder: :func:`vawt.io.bundled.fmu_dir`, where ``vawt run`` looks."""
    return vawt.io.bundled.fmu_dir()


SUPPORT = "vawt_fmu_support"
#: Top-level modules every FMU ships beside the support module (the serialised-state payload).
SUPPORT_MODULES = (SUPPORT, "vawt_fmu_state")
#: model name -> (slave file in fmus/, carries the turbine and airfoil data)
SLAVES = {
    "VawtRotor": ("vawt_rotor_fmu.py", True),
    "SoftStallGenerator": ("vawt_generator_fmu.py", False),
    "SurgePlatform": ("vawt_platform_fmu.py", False),
    "WindSource": ("vawt_wind_fmu.py", False),
}
WAVE_PLATFORM = "WavePlatform"
INNER_LIBRARY = "libpythonfmu-export.so"
#: Capability flags written into <CoSimulation>. canSerializeFMUstate is true only with the
#: status shim, which writes and checks the serialised state's envelope (version, GUID, size,
#: checksum) and turns a refused state into fmi2Error; pythonfmu's binary alone (--no-shim, and
#: the win64 binary) would accept corrupt bytes and report a refusal as fmi2OK
#: (:func:`capabilities`).
CAPABILITIES = {
    "canHandleVariableCommunicationStepSize": "true",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "needsExecutionTool": "true",
}


def capabilities(shim: bool) -> dict:
    """The <CoSimulation> flags of a Python FMU built with or without the status shim."""
    return dict(CAPABILITIES, canSerializeFMUstate="true" if shim else "false")


def _vawt_sources() -> Path:
    # vawt is imported above, before any slave is instantiated, so this is the source tree's
    # (a slave's bundled import swaps its own copy in and out; see vawt_fmu_support.bundled).
    return Path(vawt.__file__).resolve().parent


def _models_dir() -> Path:
    return vawt.io.bundled.models_dir()


def _fmi_headers() -> Path:
    import fmpy

    include = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (include / "fmi2Functions.h").is_file():
        raise FileNotFoundError(f"fmi2Functions.h not found in {include}")
    return include


def compile_shim(out_dir) -> Path:
    """Compile the status shim into ``out_dir/shim.so`` and return its path.

    Raises
    ------
    RuntimeError
        If there is no C compiler or compiling fails.
    """
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise RuntimeError("no C compiler (cc, gcc or $CC) to compile the status shim; "
                           "install one or build with --no-shim")
    soname = sysconfig.get_config_var("INSTSONAME") or ""
    if ".so" not in soname:
        soname = ""  # a static libpython: the host must provide the symbols
    library = Path(out_dir) / "shim.so"
    command = [compiler, "-shared", "-fPIC", "-O2", "-Wall", "-I", str(_fmi_headers()),
               f'-DLIBPYTHON_SONAME="{soname}"', "-o", str(library),
               str(HERE / "shim" / "fmi2_status_shim.c"), "-ldl", "-lpthread"]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(f"compiling the status shim failed ({' '.join(command)}):\n"
                           f"{result.stdout}{result.stderr}")
    return library


@contextlib.contextmanager
def _slave_import_path():
    """fmus/ on sys.path for the slaves' top-level imports; restored afterwards.

    The slave modules and the support module imported for the build are removed from
    sys.modules again, so that an FMU loaded later in this process imports its own copies.
    """
    before_path, before_modules = list(sys.path), set(sys.modules)
    sys.path.insert(0, str(HERE))
    try:
        yield
    finally:
        sys.path[:] = before_path
        stems = {Path(script).stem for script, _ in SLAVES.values()} | set(SUPPORT_MODULES)
        for name in set(sys.modules) - before_modules:
            if name in stems:
                del sys.modules[name]


def _physics_and_io(folder, names):
    """copytree filter: FMUs ship the physics and vawt.io, not the command line (vawt.cli)."""
    skipped = {"__pycache__"} | {n for n in names if n.endswith(".pyc")}
    if Path(folder).resolve() == _vawt_sources():
        skipped.add("cli")
    return skipped


def _stage(stage: Path, with_models: bool) -> list:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(_vawt_sources(), stage / "vawt", ignore=_physics_and_io)
    importlib.import_module(SUPPORT).stamp_sources(stage / "vawt")
    files = [stage / "vawt"]
    if with_models:
        for sub in ("turbines", "airfoils"):
            shutil.copytree(_models_dir() / sub, stage / "models" / sub, ignore=ignore)
        files.append(stage / "models")
    for module in SUPPORT_MODULES:
        shutil.copy2(HERE / f"{module}.py", stage / f"{module}.py")
        files.append(stage / f"{module}.py")
    return files


#: The calls an FMU makes, run on the staged copy in a fresh interpreter (see _compile_kernels).
_WARM_UP = """
import sys
stage, with_rotor, with_stall = sys.argv[1], sys.argv[2] == "1", sys.argv[3] == "1"
sys.path.insert(0, stage)
import numpy as np
import vawt_fmu_support as support
turbulence = support.bundled(stage, "vawt.turbulence")
zeros = np.zeros((4, 4, 4), dtype=np.float32)
boxes = [turbulence.uniform_box(4, 4, 4, 20.0, 20.0, 20.0, 8.0, -30.0, 0.0)]
boxes.append(turbulence.TurbulenceBox(*(zeros.astype(float),) * 3, 20.0, 20.0, 20.0, 8.0,
                                      y0=-30.0, z0=0.0))
for box in boxes:
    turbulence.sample(box, 0.0, 0.0, 30.0, 0.0)
if with_rotor:
    rotor = support.bundled(stage, "vawt.rotor")
    turbine = support.bundled(stage, "vawt.io.turbines").load_turbine("sandia17m")
    for field in [None, *boxes]:
        model = rotor.build_rotor(turbine, rows=4, columns=4, field=field,
                                  rotor_center_height=30.0)
        state = rotor.settled_state(model, 8.0, 3.0, revolutions=0.25)
        for dt in (0.01, 0.0):
            rotor.step(model, state, dt, 8.0, 3.0)
if with_stall:  # VawtRotor's other stall model (about 13 s to compile at instantiation)
    model = rotor.build_rotor(turbine, rows=4, columns=4, dynamic_stall="beddoes_leishman")
    state = rotor.settled_state(model, 8.0, 3.0, revolutions=0.25)
    for dt in (0.01, 0.0):
        rotor.step(model, state, dt, 8.0, 3.0)
assert sys.modules["vawt"].__file__.startswith(stage), "the staged copy must be the vawt"
"""


def _compile_kernels(stage: Path, with_models: bool):
    """Compile the bundled copy's numba kernels into ``stage/vawt/__pycache__``, to ship them.

    The staged copy is run through the calls an FMU makes (a rotor step in uniform wind and in a
    float32 and a float64 turbulence box, a settled start, a step of zero length), so that the
    FMU loads the compiled kernels instead of compiling them when it is instantiated.

    This runs in a fresh interpreter in which the staged copy is the only ``vawt``: numba's
    cache index names the kernels' record types (:mod:`vawt.rotor_records`) by module and class,
    which it can only do for the classes that module really holds. Compiled beside another
    ``vawt`` (this process's), the records would be pickled by value and never match again.

    Every FMU gets the rotor's kernels too, not only VawtRotor: the first FMU a host
    instantiates supplies the process's ``vawt``, and numba links a later FMU's cached kernels
    to that copy's functions (``vawt.dynamic_inflow`` and the like), which it would otherwise
    compile at the first rotor step (a second of every run). An FMU without the turbine data
    is warmed on the repository's (``VAWT_MODELS_DIR``). The rotor is warmed with
    ``beddoes_leishman`` too (VawtRotor offers a choice of stall model), so that one compilation
    serves every FMU (:func:`_shipped_kernels`).
    """
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VAWT_MODELS_DIR")}
    if not with_models:
        env["VAWT_MODELS_DIR"] = str(_models_dir())
    command = [sys.executable, "-c", _WARM_UP, str(stage), "1", "1"]
    result = subprocess.run(command, cwd=stage, env=env, capture_output=True, text=True,
                            check=False)
    if result.returncode != 0:
        raise RuntimeError(f"compiling the FMU's kernels failed:\n{result.stdout}{result.stderr}")


#: Compiled kernels of this process's builds, by the digest of the staged ``vawt`` sources:
#: {digest: folder of the *.nbi and *.nbc files}. Every FMU ships the same kernels of the same
#: sources (:func:`_compile_kernels`), and their stamps name no folder (the sources' mtimes are
#: fixed by ``stamp_sources``, numba's index keys on the file name and this stamp), so one
#: compilation serves every FMU of a build and every later build of the same sources in this
#: process (about 40 s of CPU time each, measured: five of them in a test session).
_KERNELS: dict[str, Path] = {}


def _shipped_kernels(stage: Path, with_models: bool) -> Path:
    """The folder of the compiled kernels for the staged copy ``stage/vawt`` (compiled there,
    by :func:`_compile_kernels`, the first time its sources are seen in this process)."""
    digest = package_digest(str(stage / "vawt"))
    folder = _KERNELS.get(digest)
    if folder is not None and folder.is_dir():
        return folder
    _compile_kernels(stage, with_models)
    folder = Path(tempfile.mkdtemp(prefix="vawt_kernels_"))
    atexit.register(shutil.rmtree, folder, True)
    for path in (stage / "vawt" / "__pycache__").glob("*.nb[ic]"):
        shutil.copy2(path, folder / path.name)
    _KERNELS[digest] = folder
    return folder


def _rewrite(raw: Path, target: Path, description: bytes, shim: Path | None, name: str,
             kernels: Path | None = None):
    """Copy pythonfmu's archive with the completed description (and the shim), adding the
    compiled kernels of ``kernels`` (a ``__pycache__`` folder, which pythonfmu leaves out)."""
    linux = f"binaries/linux64/{name}.so"
    tmp = target.with_suffix(".fmu.part")
    with zipfile.ZipFile(raw) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename == "modelDescription.xml":
                continue
            data = src.read(item.filename)
            if shim is not None and item.filename == linux:
                dst.writestr(f"binaries/linux64/{INNER_LIBRARY}", data)
                data = shim.read_bytes()
            dst.writestr(item.filename, data)
        dst.writestr("modelDescription.xml", description)
        for path in sorted(kernels.glob("*.nb[ic]")) if kernels and kernels.is_dir() else []:
            dst.write(path, f"resources/vawt/__pycache__/{path.name}")
    os.replace(tmp, target)


def build_one(name, out_dir, shim: Path | None = None) -> Path:
    """Build one FMU of :data:`SLAVES` into ``out_dir`` and return its path."""
    from pythonfmu import FmuBuilder

    script_name, with_models = SLAVES[name]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="vawt_fmu_") as tmp, _slave_import_path():
        tmp = Path(tmp)
        stage = tmp / "stage"
        stage.mkdir()
        project_files = _stage(stage, with_models)
        module = importlib.import_module(Path(script_name).stem)
        slave_class = getattr(module, name)
        slave = slave_class(instance_name="build", resources=str(stage))
        variables = slave.variables()
        kernels = _shipped_kernels(stage, with_models)
        docs = tmp / "documentation"
        docs.mkdir()
        (docs / "index.html").write_text(documentation.index_html(
            name, slave_class.description, variables, slave_class.DOC_EQUATIONS,
            slave_class.DOC_REFERENCES, slave_class.DEFAULT_EXPERIMENT, shim is not None),
            encoding="utf-8")
        (docs / "externalDependencies.txt").write_text(
            documentation.external_dependencies(name), encoding="utf-8")
        raw = FmuBuilder.build_FMU(HERE / script_name, dest=tmp / "raw",
                                   project_files=project_files, documentation_folder=docs)
        with zipfile.ZipFile(raw) as z:
            xml_text = z.read("modelDescription.xml")
        description = complete(xml_text, variables, slave_class.DEFAULT_EXPERIMENT,
                               capabilities(shim is not None),
                               {"version": vawt.__version__})
        target = out_dir / f"{name}.fmu"
        _rewrite(Path(raw), target, description, shim, name, kernels)
    return target


def build(out_dir=None, only=None, shim=True, skipped=None) -> dict:
    """Build the FMUs.

    Parameters
    ----------
    out_dir : str or pathlib.Path, optional
        Destination folder (created if missing); default :func:`default_out`.
    only : iterable of str, optional
        Model names to build (keys of :data:`SLAVES`, or ``WavePlatform``); default all.
    shim : bool
        Put the status shim in front of pythonfmu's linux64 binary (needs a C compiler).
        Without it, and without ``only``, a missing C compiler skips the C WavePlatform.
    skipped : dict, optional
        Filled with model name -> why it was skipped.

    Returns
    -------
    dict of str to pathlib.Path
        Model name -> FMU path.
    """
    names = list(SLAVES) + [WAVE_PLATFORM] if only is None else list(only)
    unknown = [n for n in names if n not in SLAVES and n != WAVE_PLATFORM]
    if unknown:
        raise ValueError(f"unknown FMU(s) {unknown}; known: {list(SLAVES) + [WAVE_PLATFORM]}")
    out_dir = default_out() if out_dir is None else Path(out_dir)
    built = {}
    skipped = {} if skipped is None else skipped
    with tempfile.TemporaryDirectory(prefix="vawt_shim_") as tmp:
        library = compile_shim(tmp) if shim and sys.platform.startswith("linux") else None
        for name in names:
            if name in SLAVES:
                built[name] = build_one(name, out_dir, library)
    if WAVE_PLATFORM in names:
        try:
            wave_platform = importlib.import_module("vawt_fmus.wave_platform")
        except ModuleNotFoundError:
            wave_platform = None
        if wave_platform is not None and hasattr(wave_platform, "build"):
            try:
                built[WAVE_PLATFORM] = Path(wave_platform.build(out_dir))
            except FileNotFoundError as exc:  # no C compiler: the C FMU cannot be built
                if shim or only is not None:  # asked for it, or the shim needed a compiler too
                    raise
                skipped[WAVE_PLATFORM] = f"{exc} (WavePlatform is C: it needs one)"
    return built


def main(argv=None) -> int:
    """Entry point of ``vawt build-fmus``."""
    parser = argparse.ArgumentParser(
        prog="vawt build-fmus",
        description="Build the FMI 2.0 co-simulation FMUs into the folder where `vawt run` "
                    f"finds them ({default_out()}), or --out.")
    parser.add_argument("--out", default=None,
                        help=f"output folder (default {default_out()}; "
                             f"${vawt.io.bundled.FMU_DIR_VARIABLE} overrides it)")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        help=f"build only these: {', '.join(list(SLAVES) + [WAVE_PLATFORM])}")
    parser.add_argument("--no-shim", action="store_true",
                        help="keep pythonfmu's binary, so that the Python FMUs need no C "
                             "compiler (an error in exit_initialization_mode then surfaces as "
                             "fmi2Discard at the first step); the C WavePlatform still needs "
                             "one and is skipped, with a note, when none is found")
    args = parser.parse_args(argv)
    if args.out is not None and Path(args.out).exists() and not Path(args.out).is_dir():
        print(f"vawt build-fmus: --out {args.out}: an existing file; --out names a folder "
              "(made if missing)", file=sys.stderr)
        return 2
    skipped = {}
    try:
        built = build(args.out, args.only, shim=not args.no_shim, skipped=skipped)
    except (RuntimeError, ValueError, OSError) as exc:
        print(f"vawt build-fmus: {exc}", file=sys.stderr)
        return 1
    for name, path in built.items():
        print(f"{name}: {path}")
    for name, why in skipped.items():
        print(f"vawt build-fmus: {name} skipped: {why}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
