"""Complete the modelDescription.xml that pythonfmu 0.7.0 writes (build time only).

pythonfmu writes no units, no ``<InitialUnknowns>``, no output dependencies and no ranges, and
leaves outputs at the default ``initial``, which fails fmpy's validator and makes tools assume
direct feedthrough. :func:`complete` rewrites the description from the slave's variable table
(:class:`vawt_fmu_support.Variable`):

* ``<UnitDefinitions>`` for the units used, with their SI base-unit exponents, and ``unit`` on
  every Real; a description on every variable; ``min``/``max`` where a range exists;
* ``initial="exact"`` on parameters, ``initial="calculated"`` (no start) on outputs;
* ``<ModelStructure>``: every output with ``dependencies=""`` (outputs change only in doStep and
  depend on the inputs of a step through the state, so there is no direct feedthrough and no
  algebraic loop), and ``<InitialUnknowns>`` listing every output with the parameters and inputs
  its value after initialisation depends on;
* ``<DefaultExperiment>`` and the co-simulation capability flags.
"""

import xml.etree.ElementTree as ET

#: Units used by the FMUs: name -> exponents of the SI base units (FMI 2.0 BaseUnit).
UNITS = {
    "1": {},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "s": {"s": 1},
    "Hz": {"s": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "kg": {"kg": 1},
    "kg/m3": {"kg": 1, "m": -3},
    "kg.m2": {"kg": 1, "m": 2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N.m.s2/rad2": {"kg": 1, "m": 2, "rad": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
}

_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


def _number(value):
    return f"{value:.16g}" if isinstance(value, float) else str(value)


def _insert_after(root, element, names):
    """Insert ``element`` after the last child whose tag is in ``names`` (else first)."""
    index = 0
    for i, child in enumerate(root):
        if child.tag in names:
            index = i + 1
    root.insert(index, element)


def complete(xml_text, variables, default_experiment, capabilities=None, attributes=None) -> bytes:
    """Return the completed modelDescription.xml.

    Parameters
    ----------
    xml_text : str or bytes
        modelDescription.xml as pythonfmu wrote it.
    variables : sequence of vawt_fmu_support.Variable
        The slave's variable table (names must match the description's).
    default_experiment : tuple of float
        (startTime, stopTime, stepSize) [s].
    capabilities : dict, optional
        Attributes to set on ``<CoSimulation>`` (e.g. ``canGetAndSetFMUstate="true"``).
    attributes : dict, optional
        Attributes to set on ``<fmiModelDescription>`` (e.g. ``version``).

    Returns
    -------
    bytes
        The new description, UTF-8 with an XML declaration.
    """
    root = ET.fromstring(xml_text)
    for key, value in (attributes or {}).items():
        root.set(key, value)
    spec = {v.name: v for v in variables}
    cosim = root.find("CoSimulation")
    for key, value in (capabilities or {}).items():
        cosim.set(key, value)

    model_variables = root.find("ModelVariables")
    scalars = list(model_variables)
    names = [sv.get("name") for sv in scalars]
    if set(names) != set(spec):
        raise ValueError(f"description variables {sorted(names)} differ from the table "
                         f"{sorted(spec)}")
    index = {name: i + 1 for i, name in enumerate(names)}  # ModelStructure indices are 1-based
    used_units = []
    for sv in scalars:
        v = spec[sv.get("name")]
        sv.set("description", v.description)
        type_element = next(child for child in sv if child.tag in _TYPES)
        if v.causality == "parameter":
            sv.set("variability", "fixed")
            sv.set("initial", "exact")
        elif v.causality == "output":
            sv.set("initial", "calculated")
            type_element.attrib.pop("start", None)
        if v.kind == "Real":
            if v.unit not in UNITS:
                raise ValueError(f"variable {v.name}: unit {v.unit!r} is not in UNITS")
            type_element.set("unit", v.unit)
            if v.unit not in used_units:
                used_units.append(v.unit)
        if v.kind in ("Real", "Integer"):
            if v.minimum is not None:
                type_element.set("min", _number(v.minimum))
            if v.maximum is not None:
                type_element.set("max", _number(v.maximum))

    for old in root.findall("UnitDefinitions") + root.findall("DefaultExperiment"):
        root.remove(old)
    units = ET.Element("UnitDefinitions")
    for name in used_units:
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
    _insert_after(root, units, ("ModelExchange", "CoSimulation"))
    start, stop, step = default_experiment
    experiment = ET.Element("DefaultExperiment", startTime=_number(float(start)),
                            stopTime=_number(float(stop)), stepSize=_number(float(step)))
    _insert_after(root, experiment, ("ModelExchange", "CoSimulation", "UnitDefinitions",
                                     "TypeDefinitions", "LogCategories"))

    structure = root.find("ModelStructure")
    structure.clear()
    outputs = [v for v in (spec[n] for n in names) if v.causality == "output"]
    if outputs:
        node = ET.SubElement(structure, "Outputs")
        for v in outputs:
            ET.SubElement(node, "Unknown", index=str(index[v.name]), dependencies="")
        node = ET.SubElement(structure, "InitialUnknowns")
        for v in outputs:
            deps = v.initial_dependencies
            for d in deps or ():
                if d not in spec or spec[d].causality not in ("parameter", "input"):
                    raise ValueError(f"output {v.name}: initial dependency {d!r} is not a "
                                     "parameter or input")
            attrib = {"index": str(index[v.name])}
            if deps is not None:
                attrib["dependencies"] = " ".join(str(i) for i in sorted(index[d] for d in deps))
            ET.SubElement(node, "Unknown", attrib)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
