"""Build tiny FMUs and write SSP system descriptions for the master's tests."""

from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

SLAVES = Path(__file__).parent / "slaves"

#: attributes added to the Real/Integer element of variables after the pythonfmu build
#: (pythonfmu 0.7.0 writes no unit, min or max)
ATTRIBUTES = {
    "CosimTestDecay": {"time_constant": {"unit": "s", "min": "0.01", "max": "100"},
                       "initial_state": {"unit": "m"}, "u": {"unit": "m"}, "x": {"unit": "m"},
                       "clock": {"unit": "s"}},
    "CosimTestGain": {"gain": {"unit": "1", "min": "-10", "max": "10"}, "u": {"unit": "m"},
                      "y": {"unit": "m"}},
    "CosimTestFailing": {"fail_time": {"unit": "s"}, "u": {"unit": "m"}, "y": {"unit": "m"}},
    "CosimTestEcho": {"count": {"min": "0", "max": "100"}},
}


def patch_model_description(fmu: Path, attributes: dict[str, dict[str, str]]) -> None:
    """Add attributes to the type elements of the named variables, rewriting ``fmu``."""
    with zipfile.ZipFile(fmu) as z:
        members = {info.filename: z.read(info.filename) for info in z.infolist()}
    root = ET.fromstring(members["modelDescription.xml"])
    units = set()
    for sv in root.iter("ScalarVariable"):
        for key, value in attributes.get(sv.get("name"), {}).items():
            sv[0].set(key, value)
            units.update([value] if key == "unit" else [])
    if units:  # FMI 2.0: UnitDefinitions follows CoSimulation
        definitions = ET.Element("UnitDefinitions")
        for unit in sorted(units):
            ET.SubElement(definitions, "Unit", name=unit)
        root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)
    members["modelDescription.xml"] = ET.tostring(root, encoding="utf-8", xml_declaration=True)
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    shutil.move(tmp, fmu)


def build_fmus(dest: Path) -> dict[str, Path]:
    """Build every slave in ``slaves/`` into ``dest``; return ``{model name: fmu path}``."""
    from pythonfmu.builder import FmuBuilder

    built = {}
    for script in sorted(SLAVES.glob("cosim_test_*.py")):
        fmu = Path(FmuBuilder.build_FMU(script, dest=dest))
        patch_model_description(fmu, ATTRIBUTES.get(fmu.stem, {}))
        built[fmu.stem] = fmu
    return built


@dataclass
class Comp:
    """A component to write: connectors ``{name: (kind, type)}``, parameters ``{name: value}``."""

    name: str
    fmu: Path
    connectors: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)


def _ssv_type(value) -> str:
    if isinstance(value, bool):
        return f'<ssv:Boolean value="{str(value).lower()}"/>'
    if isinstance(value, int):
        return f'<ssv:Integer value="{value}"/>'
    if isinstance(value, float):
        return f'<ssv:Real value="{value!r}"/>'
    return f"<ssv:String value={quoteattr(value)}/>"


def ssv_text(parameters: dict, set_name: str = "default") -> str:
    """An ``.ssv`` ParameterSet document."""
    rows = "\n".join(f'    <ssv:Parameter name="{k}">{_ssv_type(v)}</ssv:Parameter>'
                     for k, v in parameters.items())
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/'
            f'SystemStructureParameterValues" version="1.0" name="{set_name}">\n'
            f"  <ssv:Parameters>\n{rows}\n  </ssv:Parameters>\n</ssv:ParameterSet>\n")


def _component(c: Comp, folder: Path, inline: bool) -> str:
    source = os.path.relpath(c.fmu, folder)
    rows = "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/></ssd:Connector>'
                   for n, (k, t) in c.connectors.items())
    xml = (f'<ssd:Component name="{c.name}" source="{source}">'
           f"<ssd:Connectors>{rows}</ssd:Connectors>")
    if c.parameters and inline:
        body = ssv_text(c.parameters).split("\n", 1)[1]
        xml += ("<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>"
                f"{body}</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>")
    elif c.parameters:
        (folder / f"{c.name}.ssv").write_text(ssv_text(c.parameters))
        xml += (f'<ssd:ParameterBindings><ssd:ParameterBinding source="{c.name}.ssv"/>'
                "</ssd:ParameterBindings>")
    return xml + "</ssd:Component>"


def ssd_text(folder: Path, components, connections, stop=None, step=None,
             inline: bool = False) -> str:
    """An ``.ssd`` document; ``connections`` are ``("A.x", "B.u")`` or with (factor, offset)."""
    elements = "\n".join(_component(c, folder, inline) for c in components)
    rows = []
    for conn in connections:
        (se, sc), (ee, ec) = conn[0].split("."), conn[1].split(".")
        transform = ""
        if len(conn) > 2:
            transform = (f'<ssc:LinearTransformation factor="{conn[2]!r}" '
                         f'offset="{conn[3]!r}"/>')
        rows.append(f'<ssd:Connection startElement="{se}" startConnector="{sc}" '
                    f'endElement="{ee}" endConnector="{ec}">{transform}</ssd:Connection>')
    experiment = ""
    if stop is not None:
        experiment = f'<ssd:DefaultExperiment startTime="0" stopTime="{stop!r}">'
        if step is not None:
            experiment += ('<ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
                           f'<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step!r}"/>'
                           "</osp:Algorithm></ssc:Annotation></ssd:Annotations>")
        experiment += "</ssd:DefaultExperiment>"
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription '
            'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
            'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
            'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
            'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" '
            'version="1.0" name="test">\n<ssd:System name="test"><ssd:Elements>\n'
            f"{elements}\n</ssd:Elements><ssd:Connections>{''.join(rows)}</ssd:Connections>"
            f"</ssd:System>{experiment}</ssd:SystemStructureDescription>\n")


def write_system(folder: Path, components, connections, stop=None, step=None,
                 file_name: str = "SystemStructure.ssd", inline: bool = False) -> Path:
    """Write an ``.ssd`` (and one ``.ssv`` per component with parameters) into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file_name
    path.write_text(ssd_text(folder, components, connections, stop, step, inline))
    return path


def decay_gain_loop(fmus: dict, folder: Path, time_constant=0.7, initial_state=2.0, gain=-0.8,
                    stop=1.0, step=0.1, **kwargs) -> Path:
    """The decay-gain feedback loop: Decay.x -> Gain.u, Gain.y -> Decay.u."""
    decay = Comp("Decay", fmus["CosimTestDecay"], {"u": ("input", "Real"),
                                                   "x": ("output", "Real")},
                 {"time_constant": time_constant, "initial_state": initial_state})
    gain_ = Comp("Gain", fmus["CosimTestGain"], {"u": ("input", "Real"), "y": ("output", "Real")},
                 {"gain": gain})
    return write_system(folder, [decay, gain_], [("Decay.x", "Gain.u"), ("Gain.y", "Decay.u")],
                        stop, step, **kwargs)
