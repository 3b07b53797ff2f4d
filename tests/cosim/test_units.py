"""Units across connections: equal, converted exactly, or refused naming both ends.

The decay-gain loop of test_recurrence.py with Gain.y re-declared in other units: in ``mm``
(defined in the FMU's UnitDefinitions with BaseUnit m=1 factor=0.001), the master must feed
Decay.u with 0.001 y, which the exact Jacobi recurrence with factor 0.001 reproduces; in ``N`` it
must refuse the connection to Decay.u [m], naming both ends.
"""

from __future__ import annotations

import math
import shutil
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from cosim_helpers import decay_gain_loop
from test_recurrence import ATOL, X0, G, H, N, T, recurrence

from vawt_cosim.errors import SystemDescriptionError
from vawt_cosim.master import run_system
from vawt_cosim.units import KNOWN, conversion


def _redeclare(fmu, variable, unit, base=None):
    """Rewrite ``fmu`` so that ``variable`` has ``unit`` (with a BaseUnit definition if given)."""
    with zipfile.ZipFile(fmu) as z:
        members = {i.filename: z.read(i.filename) for i in z.infolist()}
    root = ET.fromstring(members["modelDescription.xml"])
    for sv in root.iter("ScalarVariable"):
        if sv.get("name") == variable:
            sv[0].set("unit", unit)
    definitions = root.find("UnitDefinitions")
    node = ET.SubElement(definitions, "Unit", name=unit)
    if base is not None:
        ET.SubElement(node, "BaseUnit", {k: str(v) for k, v in base.items()})
    members["modelDescription.xml"] = ET.tostring(root, encoding="utf-8", xml_declaration=True)
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)


@pytest.fixture
def gain_in(fmus, tmp_path):
    def make(unit, base=None):
        copy = tmp_path / "CosimTestGain.fmu"
        shutil.copy(fmus["CosimTestGain"], copy)
        _redeclare(copy, "y", unit, base)
        return decay_gain_loop(fmus | {"CosimTestGain": copy}, tmp_path / unit, T, X0, G,
                               stop=N * H, step=H)
    return make


def test_defined_unit_is_converted_exactly(gain_in):
    results = run_system(gain_in("mm", {"m": 1, "factor": 0.001}), progress=False)
    x, _ = recurrence("jacobi", factor=0.001)
    np.testing.assert_allclose(results["Decay.x"], x, rtol=0, atol=ATOL)  # exact recurrence
    assert np.max(np.abs(x - recurrence("jacobi")[0])) > 1e-3  # guard: the conversion matters


def test_other_quantity_is_refused_naming_both_ends(gain_in):
    with pytest.raises(SystemDescriptionError, match=r"Gain\.y is in 'N' but Decay\.u in 'm'"):
        run_system(gain_in("N"), progress=False)


def test_undefined_unknown_unit_is_refused(gain_in):
    with pytest.raises(SystemDescriptionError, match="'furlong' is neither defined"):
        run_system(gain_in("furlong"), progress=False)


def test_linear_transformation_is_the_users_conversion(gain_in):
    """An ssc:LinearTransformation is taken as given, even across different units."""
    path = gain_in("N")
    text = path.read_text().replace(
        'endElement="Decay" endConnector="u">',
        'endElement="Decay" endConnector="u"><ssc:LinearTransformation factor="1.5"/>')
    path.write_text(text)
    results = run_system(path, progress=False)
    x, _ = recurrence("jacobi", factor=1.5)
    np.testing.assert_allclose(results["Decay.x"], x, rtol=0, atol=ATOL)


@pytest.mark.parametrize(("start", "end", "factor", "offset"), [
    ("kN", "N", 1e3, 0.0), ("N", "kN", 1e-3, 0.0), ("MN.m", "N.m", 1e6, 0.0),
    ("rpm", "rad/s", 2 * math.pi / 60, 0.0), ("deg", "rad", math.pi / 180, 0.0),
    ("degC", "K", 1.0, 273.15), ("K", "degC", 1.0, -273.15), ("km/h", "m/s", 1 / 3.6, 0.0),
    ("m", "m", 1.0, 0.0), ("", "N", 1.0, 0.0),  # an undeclared unit cannot be compared
])
def test_known_conversions(start, end, factor, offset):
    (f, o), reason = conversion(start, [], end, [])
    assert reason is None
    assert f == pytest.approx(factor, rel=1e-15) and o == pytest.approx(offset, abs=1e-12)


def test_dimensions_must_match():
    assert conversion("N", [], "N.m", [])[1] == "'N' and 'N.m' are different quantities"
    assert conversion("rad/s", [], "Hz", [])[0] is None  # rad is a base unit in FMI 2.0
    assert len(KNOWN) > 30


def test_raw_calls_leave_fmpys_functions_as_they_were(fmus):
    """``raw_call`` gives a function object of its own without argument conversion: called with
    ctypes objects it returns fmpy's values and status, and fmpy's own functions keep their
    argument types (its wrapper, which other code of the process may use, still converts)."""
    import ctypes

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

    from vawt_cosim.fmu import raw_call

    path = fmus["CosimTestDecay"]
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="raw")
    refs = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([refs["initial_state"]], [3.0])
    fmu.exitInitializationMode()
    get_real, do_step = raw_call(fmu, "fmi2GetReal"), raw_call(fmu, "fmi2DoStep")
    assert get_real.argtypes is None and fmu.dll.fmi2GetReal.argtypes is not None
    component, vrs, out = (ctypes.c_void_p(fmu.component), (fmi2ValueReference * 1)(refs["x"]),
                           (fmi2Real * 1)())
    assert get_real(component, vrs, ctypes.c_size_t(1), out) == 0 and out[0] == 3.0
    assert do_step(component, fmi2Real(0.0), fmi2Real(0.1), 1) == 0
    assert get_real(component, vrs, ctypes.c_size_t(1), out) == 0
    assert fmu.getReal([refs["x"]]) == [out[0]] and out[0] < 3.0  # fmpy's wrapper: the same
    fmu.terminate()
    fmu.freeInstance()
