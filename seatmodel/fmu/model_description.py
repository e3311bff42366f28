"""Co-simulation ``modelDescription.xml`` (FMI 2.0, and FMI 3.0 for the native FMU)
generated from a variable table.

The value reference of a variable is its index in the table (the native FMUs' C tables
are generated from the same table, :mod:`seatmodel.fmu.native_build`). Units are given
as ``{name: {base unit: exponent}}`` with the base units kg, m, s, A, K, mol, cd, rad.
:func:`write_model_description` writes FMI 2.0, :func:`write_model_description_fmi3` the
FMI 3.0 one of the same table (same names, value references, units, starts and ranges; the
independent variable ``time`` that FMI 3.0 requires gets the value reference after the
table's).
"""

from __future__ import annotations

import datetime
import math
from typing import Mapping, Sequence
from xml.dom import minidom
from xml.etree.ElementTree import Element, SubElement, tostring

from seatmodel.interface import Variable

__all__ = ["write_model_description", "write_model_description_fmi3",
           "DEFAULT_CAPABILITIES", "DEFAULT_CAPABILITIES_FMI3", "FMI3_TYPES",
           "LOG_CATEGORIES"]

#: CoSimulation attributes that the native FMI 2.0 FMUs really provide.
DEFAULT_CAPABILITIES: dict[str, bool | int] = {
    "needsExecutionTool": False,
    "canHandleVariableCommunicationStepSize": True,
    "canInterpolateInputs": False,
    "maxOutputDerivativeOrder": 0,
    "canRunAsynchronuously": False,
    "canBeInstantiatedOnlyOncePerProcess": False,
    "canNotUseMemoryManagementFunctions": True,
    "canGetAndSetFMUstate": True,
    "canSerializeFMUstate": True,
    "providesDirectionalDerivative": False,
}

#: FMI 3.0 CoSimulation attributes of the native FMU (co-simulation without event mode).
DEFAULT_CAPABILITIES_FMI3: dict[str, bool | int] = {
    "needsExecutionTool": False,
    "canBeInstantiatedOnlyOncePerProcess": False,
    "canGetAndSetFMUState": True,
    "canSerializeFMUState": True,
    "providesDirectionalDerivatives": False,
    "providesAdjointDerivatives": False,
    "providesPerElementDependencies": False,
    "canHandleVariableCommunicationStepSize": True,
    "maxOutputDerivativeOrder": 0,
    "providesIntermediateUpdate": False,
    "mightReturnEarlyFromDoStep": False,
    "canReturnEarlyAfterIntermediateUpdate": False,
    "hasEventMode": False,
    "providesEvaluateDiscreteStates": False,
}

#: The FMI 3.0 element of each variable kind (Enumerations are Int64 in the API).
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Enumeration"}

#: Log categories of the native FMUs' logger (category name -> description; ``{fmi}``: the
#: FMI version's prefix, fmi2 or fmi3).
LOG_CATEGORIES: dict[str, str] = {
    "logStatusWarning": "Log messages with {fmi}Warning status.",
    "logStatusDiscard": "Log messages with {fmi}Discard status.",
    "logStatusError": "Log messages with {fmi}Error status.",
    "logStatusFatal": "Log messages with {fmi}Fatal status.",
    "logAll": "Log all messages.",
}

_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_VALID = {  # causality -> allowed variabilities
    "input": {"continuous", "discrete"},
    "output": {"continuous", "discrete"},
    "parameter": {"fixed", "tunable"},
}


def _num(x: float | int, kind: str) -> str:
    if kind == "Real":
        x = float(x)
        if not math.isfinite(x):
            raise ValueError(f"non-finite number {x!r} in the model description")
        return repr(x)  # shortest repr that round-trips float64
    return str(int(x))


def _check(v: Variable, enumerations: Mapping[str, Sequence], units: Mapping) -> None:
    if v.causality not in _VALID:
        raise ValueError(f"variable {v.name!r}: unsupported causality {v.causality!r}")
    if v.variability not in _VALID[v.causality]:
        raise ValueError(f"variable {v.name!r}: variability {v.variability!r} not allowed for "
                         f"causality {v.causality!r} (allowed: {sorted(_VALID[v.causality])})")
    if v.kind not in ("Real", "Integer", "Enumeration"):
        raise ValueError(f"variable {v.name!r}: unsupported kind {v.kind!r}")
    if v.kind != "Real" and v.variability == "continuous":
        raise ValueError(f"variable {v.name!r}: {v.kind} variables cannot be continuous")
    if not v.description:
        raise ValueError(f"variable {v.name!r} has no description")
    if v.kind == "Real" and v.unit not in units:
        raise ValueError(f"variable {v.name!r}: unit {v.unit!r} is not in the unit table")
    if v.kind == "Enumeration" and v.declared_type not in enumerations:
        raise ValueError(f"variable {v.name!r}: enumeration {v.declared_type!r} is not defined")
    if v.causality in ("input", "parameter") and v.start is None:
        raise ValueError(f"{v.causality} {v.name!r} needs a start value")
    if v.causality == "output" and v.start is not None:
        raise ValueError(f"output {v.name!r} is calculated and must not have a start value")
    if v.min is not None and v.max is not None and v.min > v.max:
        raise ValueError(f"variable {v.name!r}: min {v.min!r} > max {v.max!r}")
    if v.start is not None:
        if (v.min is not None and v.start < v.min) or (v.max is not None and v.start > v.max):
            raise ValueError(f"variable {v.name!r}: start {v.start!r} outside "
                             f"[{v.min!r}, {v.max!r}]")


def write_model_description(
    variables: Sequence[Variable],
    enumerations: Mapping[str, Sequence[tuple[str, str]]],
    units: Mapping[str, Mapping[str, int]],
    *,
    model_identifier: str,
    model_name: str,
    description: str,
    guid: str,
    default_experiment: Mapping[str, float] | None = None,
    capabilities: Mapping[str, bool | int] | None = None,
    generation_tool: str = "seatmodel.fmu",
    author: str | None = None,
    version: str | None = None,
    copyright: str | None = None,  # noqa: A002 - FMI attribute name
    license: str | None = None,  # noqa: A002 - FMI attribute name
    generation_date: datetime.datetime | None = None,
    output_dependencies: Mapping[str, Sequence[str]] | None = None,
    fmi_version: str = "2.0",
) -> str:
    """Return a ``modelDescription.xml`` (FMI 2.0, co-simulation) as a string
    (``fmi_version="3.0"``: FMI 3.0, see :func:`write_model_description_fmi3`).

    Parameters
    ----------
    variables
        The variable table; the value reference of ``variables[i]`` is ``i``.
    enumerations
        Enumeration type name -> ``((item, description), ...)``, item values 1, 2, ...
        Only the types used by the table are written.
    units
        Unit name -> SI base-unit exponents; only the units used are written.
    default_experiment
        Keys ``startTime``, ``stopTime``, ``stepSize``, ``tolerance`` (s); the default
        is ``{"startTime": 0.0, "stepSize": 0.001}``.
    capabilities
        Overrides of :data:`DEFAULT_CAPABILITIES`.
    output_dependencies
        Output name -> the variables it depends on (in ``<ModelStructure>``, for the outputs
        and the initial unknowns); an output not listed depends on none (``dependencies=""``).
        None (default): no ``dependencies`` attribute, i.e. unknown, every input possible.

    Raises
    ------
    ValueError
        Naming the offending variable (invalid causality/variability, missing unit,
        start, description, unknown enumeration, start outside min/max, duplicate name).
    """
    fmi3 = fmi_version == "3.0"
    if fmi_version not in ("2.0", "3.0"):
        raise ValueError(f"FMI version {fmi_version!r}: choose from ['2.0', '3.0']")
    _check_table(variables, enumerations, units, model_identifier)
    if fmi3 and "s" not in units:
        raise ValueError("the unit table has no 's' (the unit of the independent variable)")
    info = dict(modelName=model_name, description=description, generationTool=generation_tool,
                author=author, version=version, copyright=copyright, license=license)
    info["instantiationToken" if fmi3 else "guid"] = guid
    root = _root(fmi_version, info, generation_date,
                 **({} if fmi3 else {"numberOfEventIndicators": "0"}))
    _co_simulation(root, model_identifier,
                   DEFAULT_CAPABILITIES_FMI3 if fmi3 else DEFAULT_CAPABILITIES, capabilities)
    _unit_definitions(root, variables, units, extra=("s",) if fmi3 else ())

    used_types = _used_types(variables)
    if used_types:
        td = SubElement(root, "TypeDefinitions")
        for tname in used_types:
            if fmi3:
                en = SubElement(td, "EnumerationType", {"name": tname})
            else:
                en = SubElement(SubElement(td, "SimpleType", {"name": tname}), "Enumeration")
            _items(en, enumerations[tname])

    _log_categories_and_experiment(root, default_experiment, "fmi3" if fmi3 else "fmi2")

    mv = SubElement(root, "ModelVariables")
    if fmi3:  # the independent variable FMI 3.0 requires, after the table's references
        SubElement(mv, "Float64", {"name": "time", "valueReference": str(len(variables)),
                                   "description": TIME_DESCRIPTION,
                                   "causality": "independent", "variability": "continuous",
                                   "unit": "s"})
    for vr, v in enumerate(variables):
        sv_attr = {"name": v.name, "valueReference": str(vr), "description": v.description,
                   "causality": v.causality, "variability": v.variability, **_initial(v)}
        tattr: dict[str, str] = {}
        if v.kind == "Enumeration":
            tattr["declaredType"] = v.declared_type or ""
        if v.kind == "Real":
            tattr["unit"] = v.unit
        for key in ("start", "min", "max"):
            val = getattr(v, key)
            if val is not None:
                tattr[key] = _num(val, v.kind)
        if fmi3:
            SubElement(mv, FMI3_TYPES[v.kind], {**sv_attr, **tattr})
        else:
            SubElement(SubElement(mv, "ScalarVariable", sv_attr), v.kind, tattr)

    ms = SubElement(root, "ModelStructure")
    outs = [vr for vr, v in enumerate(variables) if v.causality == "output"]
    # FMI 2.0 names a variable by its index (1-based), FMI 3.0 by its value reference
    ref = {v.name: vr if fmi3 else vr + 1 for vr, v in enumerate(variables)}

    def structure_entry(parent, tag: str, vr: int) -> None:
        attr = {"valueReference" if fmi3 else "index": str(ref[variables[vr].name])}
        if output_dependencies is not None:  # the variables it depends on ("": none)
            deps = output_dependencies.get(variables[vr].name, ())
            attr["dependencies"] = " ".join(str(ref[n]) for n in deps)
        SubElement(parent, tag, attr)

    if outs:
        for group, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
            parent = ms if fmi3 else SubElement(ms, group)
            for vr in outs:
                structure_entry(parent, tag if fmi3 else "Unknown", vr)

    return _pretty(root)


# ------------------------------------------------------------------ shared parts
def _check_table(variables: Sequence[Variable], enumerations, units,
                 model_identifier: str) -> None:
    names = [v.name for v in variables]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"duplicate variable names: {', '.join(dup)}")
    if not model_identifier.isidentifier():
        raise ValueError(f"model identifier {model_identifier!r} is not a C identifier")
    for v in variables:
        _check(v, enumerations, units)
    for u, exps in units.items():
        unknown = set(exps) - set(_BASE_UNITS)
        if unknown:
            raise ValueError(f"unit {u!r}: unknown base units {sorted(unknown)}")


def _root(fmi_version: str, info: Mapping[str, str | None],
          generation_date: datetime.datetime | None, **extra: str) -> Element:
    """<fmiModelDescription>: fmiVersion, then ``info`` in order (None left out), the
    generation date, the naming convention and ``extra``."""
    when = (generation_date or datetime.datetime.now(datetime.timezone.utc))
    attrib = {"fmiVersion": fmi_version}
    for key in ("modelName", "guid", "instantiationToken", "description", "generationTool"):
        if info.get(key) is not None:
            attrib[key] = info[key]
    attrib["generationDateAndTime"] = (when.replace(microsecond=0).isoformat()
                                       .replace("+00:00", "Z"))
    attrib["variableNamingConvention"] = "structured"
    attrib.update(extra)
    for key in ("author", "version", "copyright", "license"):
        if info.get(key) is not None:
            attrib[key] = info[key]
    return Element("fmiModelDescription", attrib)


def _co_simulation(root: Element, model_identifier: str, defaults: Mapping[str, bool | int],
                   capabilities: Mapping[str, bool | int] | None) -> None:
    caps = dict(defaults)
    caps.update(capabilities or {})
    cs = {"modelIdentifier": model_identifier}
    for key, val in caps.items():
        cs[key] = str(val).lower() if isinstance(val, bool) else str(int(val))
    SubElement(root, "CoSimulation", cs)


def _unit_definitions(root: Element, variables: Sequence[Variable], units,
                      extra: Sequence[str] = ()) -> None:
    used_units = []
    for v in variables:
        if v.kind == "Real" and v.unit not in used_units:
            used_units.append(v.unit)
    used_units += [u for u in extra if u not in used_units]
    ud = SubElement(root, "UnitDefinitions")
    for name in used_units:
        unit = SubElement(ud, "Unit", {"name": name})
        exps = units[name]
        SubElement(unit, "BaseUnit", {b: str(int(exps[b])) for b in _BASE_UNITS
                                      if exps.get(b, 0) != 0})


def _used_types(variables: Sequence[Variable]) -> list[str]:
    used = []
    for v in variables:
        if v.kind == "Enumeration" and v.declared_type not in used:
            used.append(v.declared_type)
    return used


def _items(parent: Element, items: Sequence[tuple[str, str]]) -> None:
    for k, (item, text) in enumerate(items):
        SubElement(parent, "Item", {"name": item, "value": str(k + 1), "description": text})


def _log_categories_and_experiment(root: Element,
                                   default_experiment: Mapping[str, float] | None,
                                   fmi: str) -> None:
    lc = SubElement(root, "LogCategories")
    for cat, text in LOG_CATEGORIES.items():
        SubElement(lc, "Category", {"name": cat, "description": text.format(fmi=fmi)})
    de = {"startTime": 0.0, "stepSize": 0.001}
    de.update(default_experiment or {})
    SubElement(root, "DefaultExperiment", {k: _num(x, "Real") for k, x in de.items()})


def _pretty(root: Element) -> str:
    text = minidom.parseString(tostring(root, encoding="unicode")).toprettyxml(indent="  ")
    return text.replace('<?xml version="1.0" ?>', '<?xml version="1.0" encoding="UTF-8"?>', 1)


def _initial(v: Variable) -> dict[str, str]:
    return ({"initial": "exact"} if v.causality == "parameter"
            else {"initial": "calculated"} if v.causality == "output" else {})


# ------------------------------------------------------------------ FMI 3.0
TIME_DESCRIPTION = "Simulation time (the independent variable)"


def write_model_description_fmi3(variables: Sequence[Variable],
                                 enumerations: Mapping[str, Sequence[tuple[str, str]]],
                                 units: Mapping[str, Mapping[str, int]], *,
                                 instantiation_token: str, **options) -> str:
    """Return the FMI 3.0 co-simulation ``modelDescription.xml`` of the table: the keywords
    (``options``) and checks of :func:`write_model_description`, ``instantiation_token`` in
    place of the GUID and :data:`DEFAULT_CAPABILITIES_FMI3` as the default capabilities.

    Real variables are ``<Float64>`` (with their unit), Integer ones ``<Int32>``,
    Enumerations ``<Enumeration declaredType=...>`` of an ``<EnumerationType>``; the value
    reference of ``variables[i]`` is ``i``, and ``time`` (causality independent, unit s),
    which FMI 3.0 requires, is ``len(variables)``. ``<ModelStructure>`` lists each output as
    ``<Output valueReference=...>`` and ``<InitialUnknown valueReference=...>``, with
    ``dependencies`` (value references) as ``output_dependencies`` says.
    """
    return write_model_description(variables, enumerations, units, guid=instantiation_token,
                                   fmi_version="3.0", **options)
