"""The build command, and which vawt sources an FMU runs."""

import os
import subprocess
import sys
import textwrap
import zipfile

from fmpy import read_model_description
from fmu_harness import OK, Harness

import vawt
from vawt_fmus.build import main


def test_build_command_writes_the_requested_fmus(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--only", "WindSource", "SurgePlatform"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["SurgePlatform.fmu", "WindSource.fmu"]
    assert "WindSource" in capsys.readouterr().out


def test_build_command_rejects_an_unknown_model(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--only", "Nacelle"]) == 1
    assert "unknown FMU(s) ['Nacelle']" in capsys.readouterr().err


def test_build_command_rejects_an_out_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "results.csv"
    target.write_text("kept\n")
    assert main(["--out", str(target), "--only", "SoftStallGenerator"]) == 2
    assert "an existing file; --out names a folder" in capsys.readouterr().err
    assert target.read_text() == "kept\n"  # nothing built, the file untouched


def test_no_shim_keeps_the_pythonfmu_binary(tmp_path):
    assert main(["--out", str(tmp_path), "--only", "WindSource", "--no-shim"]) == 0
    with zipfile.ZipFile(tmp_path / "WindSource.fmu") as z:
        names = z.namelist()
        binary = z.read("binaries/linux64/WindSource.so")
    import pythonfmu

    original = os.path.join(os.path.dirname(pythonfmu.__file__), "resources", "binaries",
                            "linux64", "libpythonfmu-export.so")
    assert "binaries/linux64/libpythonfmu-export.so" not in names
    with open(original, "rb") as f:
        assert binary == f.read()
    # pythonfmu's binary alone checks no serialised state and reports a refusal as fmi2OK.
    cs = read_model_description(tmp_path / "WindSource.fmu").coSimulation
    assert cs.canGetAndSetFMUstate and not cs.canSerializeFMUstate


def test_fmu_runs_its_own_vawt_when_another_is_loaded(built_fmus):
    # This process has the source tree's vawt loaded; the FMU imports a private copy from its
    # resources and leaves the process's vawt alone.
    fmu = Harness(built_fmus["VawtRotor"])
    assert fmu.initialize() == OK
    support = sys.modules["vawt_fmu_support"]
    resources = os.path.realpath(os.path.join(fmu.unzip_dir, "resources"))
    module = support._BUNDLES[resources]["vawt.rotor"]
    assert os.path.realpath(module.__file__).startswith(resources)
    assert sys.modules["vawt"] is vawt
    fmu.close()


def test_fmu_provides_the_vawt_of_a_process_that_has_none(built_fmus, tmp_path):
    script = textwrap.dedent(f"""
        import os, sys, fmpy
        assert "vawt" not in sys.modules
        folder = fmpy.extract({str(built_fmus["SoftStallGenerator"])!r}, {str(tmp_path)!r})
        fmpy.simulate_fmu(folder, stop_time=0.2, step_size=0.1)
        print(os.path.realpath(sys.modules["vawt"].__file__))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, env=env, cwd=tmp_path, check=False)
    assert run.returncode == 0, run.stderr
    loaded = run.stdout.strip().splitlines()[-1]
    assert loaded.startswith(os.path.realpath(tmp_path / "resources"))



def test_the_process_vawt_copy_is_stamped_once_not_at_every_lookup(built_fmus, tmp_path):
    """The FMU whose copy is the process's vawt looks it up on every ``bundled`` call (a restore
    of a state makes several); its sources are stamped (walked, 0.26 ms) once, not each time,
    and again only for a folder extracted anew at the same path."""
    script = textwrap.dedent(f"""
        import shutil, sys, zipfile
        def extract():
            shutil.rmtree({str(tmp_path / "x")!r}, ignore_errors=True)
            zipfile.ZipFile({str(built_fmus["SoftStallGenerator"])!r}).extractall(
                {str(tmp_path / "x")!r})
        extract()
        sys.path.insert(0, {str(tmp_path / "x" / "resources")!r})
        import vawt_fmu_support as support
        walks = []
        stamp = support.stamp_sources
        support.stamp_sources = lambda folder: (walks.append(folder), stamp(folder))
        for _ in range(5):
            support.bundled({str(tmp_path / "x" / "resources")!r}, "vawt.drivetrain")
        print("walks", len(walks))
        extract()  # the same path, a new folder
        support.bundled({str(tmp_path / "x" / "resources")!r}, "vawt.drivetrain")
        print("walks", len(walks))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, env=env, cwd=tmp_path, check=False)
    assert run.returncode == 0, run.stderr
    counts = [int(line.split()[1]) for line in run.stdout.splitlines() if line.startswith("walks")]
    assert counts == [1, 2], run.stdout


def test_start_time_is_honoured(built_fmus):
    fmu = Harness(built_fmus["WindSource"])
    assert fmu.initialize(start_time=40.0, mode="step", step_time=30.0) == OK
    assert fmu.get("wind_speed") == [10.0]  # wind_speed_end: t = 40 s is after the step
    fmu.close()


def test_unpacked_rotor_loads_its_shipped_kernels(built_fmus):
    # The build compiles the bundled copy's numba kernels and ships them; an FMU unpacked into a
    # new folder (new mtimes) must load them, not compile them again (several seconds each).
    with zipfile.ZipFile(built_fmus["VawtRotor"]) as z:
        shipped = [n for n in z.namelist() if n.startswith("resources/vawt/__pycache__/")]
    assert any(n.endswith(".nbi") for n in shipped) and any(n.endswith(".nbc") for n in shipped)
    assert not any(n.endswith(".pyc") for n in shipped)
    fmu = Harness(built_fmus["VawtRotor"])
    assert fmu.initialize() == OK  # the settled start steps the rotor
    support = sys.modules["vawt_fmu_support"]
    resources = os.path.realpath(os.path.join(fmu.unzip_dir, "resources"))
    kernels = support._BUNDLES[resources]["vawt.rotor_kernels"]
    # The rotor step is one compiled call (rotor_kernels.step; the other kernels are compiled
    # into it), and the dynamic-stall model runs inside it.
    for kernel in (kernels.step,):
        assert kernel.stats.cache_path.startswith(resources)
        assert sum(kernel.stats.cache_hits.values()) >= 1, kernel
        assert not kernel.stats.cache_misses, kernel
    fmu.close()


def test_host_without_vawt_loads_the_shipped_kernels(built_fmus, tmp_path):
    """The common case: a host process (fmpy here) that never imports vawt itself. The kernels'
    record types must come out of numba's cache index as the classes the FMU's copy holds
    (compiled beside another vawt they would be pickled by value and never match)."""
    script = textwrap.dedent(f"""
        import sys
        from fmpy import simulate_fmu
        simulate_fmu({str(built_fmus["VawtRotor"])!r}, stop_time=0.2, step_size=0.1)
        kernels = sys.modules["vawt.rotor_kernels"]
        for name in ("step",):  # the one compiled call of the rotor step
            stats = getattr(kernels, name).stats
            print(name, sum(stats.cache_hits.values()), len(stats.cache_misses))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=300, env=env, cwd=tmp_path, check=False)
    assert run.returncode == 0, run.stderr
    counts = [line.split() for line in run.stdout.splitlines()[-1:]]
    assert [c[0] for c in counts][0] == "step"
    for name, hits, misses in counts:
        assert int(hits) >= 1 and int(misses) == 0, (name, hits, misses)


def test_no_shim_without_a_c_compiler_skips_only_the_c_fmu(tmp_path, capsys, monkeypatch):
    """--no-shim promises Python FMUs without a C compiler: with none on the machine the
    build succeeds and says that the C WavePlatform was skipped."""
    import shutil

    from vawt_fmus import build as build_module

    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(build_module, "build_one",
                        lambda name, out_dir, shim=None: out_dir / f"{name}.fmu")
    assert main(["--out", str(tmp_path), "--no-shim"]) == 0
    captured = capsys.readouterr()
    assert "VawtRotor" in captured.out and "WavePlatform:" not in captured.out
    assert "WavePlatform skipped: no C compiler found" in captured.err
    assert main(["--out", str(tmp_path)]) == 1  # with the shim, the compiler is required


def test_later_runs_in_one_process_load_the_shipped_kernels(bundled_fmus, tmp_path):
    """A campaign worker runs case after case in one process: each run unpacks the FMU anew, and
    its copy of vawt is imported beside the first run's (whose folder is gone by then). The
    kernels' record classes must still be shared, or every later case compiles them again."""
    from vawt.io.bundled import models_dir

    system = models_dir() / "systems" / "floating_vawt"
    script = textwrap.dedent(f"""
        import sys
        from vawt_cosim.master import run_system
        for _ in range(3):
            run_system({str(system)!r}, stop_time=0.5, progress=False)
        bundles = sys.modules["vawt_fmu_support"]._BUNDLES.values()
        private = [b["vawt.rotor_kernels"] for b in bundles if "vawt.rotor_kernels" in b]
        for kernels in private:
            stats = kernels.step.stats
            print("kernel", sum(stats.cache_hits.values()), len(stats.cache_misses))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=300, env=env, cwd=tmp_path, check=False)
    assert run.returncode == 0, run.stderr
    kernels = [line.split()[1:] for line in run.stdout.splitlines() if line.startswith("kernel")]
    assert len(kernels) >= 2  # the private copies of the 2nd and 3rd run (at least)
    for hits, misses in kernels:
        assert int(hits) >= 1 and int(misses) == 0, (hits, misses)


def test_one_compilation_serves_every_fmu_of_the_same_sources(tmp_path, monkeypatch):
    """The kernels are compiled once per content of the vawt sources in a process
    (``_shipped_kernels``): a second stage of the same sources reuses them, a stage whose
    sources differ compiles its own. Counted with a stand-in for the compilation (the real one
    takes about 40 s; that the shipped kernels load without compiling is the test above)."""
    from vawt_fmus import build

    compiled = []

    def fake_compile(stage, with_models):
        folder = stage / "vawt" / "__pycache__"
        folder.mkdir(exist_ok=True)
        (folder / "rotor_kernels.step-1.py311.nbi").write_text(str(len(compiled)))
        (folder / "rotor_kernels.step-1.py311.1.nbc").write_text(str(stage))
        compiled.append(stage)

    monkeypatch.setattr(build, "_KERNELS", {})
    monkeypatch.setattr(build, "_compile_kernels", fake_compile)
    stages = []
    with build._slave_import_path():  # the support module, which stamps the sources
        for name in ("a", "b", "c"):
            stages.append(tmp_path / name)
            stages[-1].mkdir()
            build._stage(stages[-1], with_models=False)
    with open(stages[2] / "vawt" / "rotor.py", "a") as f:
        f.write("\n# changed\n")
    first = build._shipped_kernels(stages[0], False)
    assert build._shipped_kernels(stages[1], True) == first  # same sources: no compilation
    third = build._shipped_kernels(stages[2], False)
    assert compiled == [stages[0], stages[2]] and third != first
    assert sorted(p.name for p in first.iterdir()) == ["rotor_kernels.step-1.py311.1.nbc",
                                                        "rotor_kernels.step-1.py311.nbi"]
    assert (first / "rotor_kernels.step-1.py311.1.nbc").read_text() == str(stages[0])
