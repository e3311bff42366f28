"""Write and read SSP 1.0 packages of coupled FMUs (``.ssp`` zip with ``SystemStructure.ssd``).

Layout written by :func:`write_ssp`::

    system.ssp
      SystemStructure.ssd        ssd:SystemStructureDescription version="1.0"
      resources/<Model>.fmu      each distinct FMU once
      resources/<instance>.ssv   only with ssv_files=True

* One ``ssd:Component`` per instance (``type="application/x-fmu-sharedlibrary"``,
  ``source="resources/<Model>.fmu"``) with ``ssd:Connectors`` for all its Real
  inputs and outputs (``ssc:Real``) and for each bound parameter (kind
  ``parameter``).
* ``ssd:Connections``: one ``ssd:Connection`` (startElement/startConnector ->
  endElement/endConnector) per connection, resolved and checked exactly as the
  harness does (:class:`~seatmodel.cosim.harness.CoSimulation`).
* Parameter values: per component one ``ssd:ParameterBinding`` holding an
  ``ssv:ParameterSet`` named ``parameter_set`` (default ``"default"``), inline in
  ``ssd:ParameterValues`` or, with ``ssv_files=True``, in ``resources/<instance>.ssv``
  referenced by ``source``. Reals are ``ssv:Real``, Integers ``ssv:Integer``,
  Booleans ``ssv:Boolean``; **Enumerations are written as ``ssv:Integer`` with the
  item value**, because ecos (0.7) reads only Real/Integer/Boolean/String values
  (setting an enumeration through fmi2SetInteger is what FMI does anyway).
  :func:`read_ssp` also reads ``ssv:Enumeration`` (item name) and ``ssv:String``.
* ``ssd:DefaultExperiment`` carries ``startTime``/``stopTime``; SSP 1.0 has no step
  size, so the communication step is given to the importer (``ecos simulate
  --stepSize``, :func:`simulate_ssp`).

ecos applies an SSP's parameter values only when the parameter-set name is given
(``ecos simulate --path system.ssp --stepSize 0.001 --parameterSet default``, or
``EcosSimulation.init(parameter_set="default")``); ecos steps all instances in
parallel and then exchanges values, i.e. Jacobi ordering.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence
from xml.etree import ElementTree as ET
from xml.sax.saxutils import quoteattr

import numpy as np

from seatmodel.cosim.harness import CoSimulation, simulate_system

__all__ = ["SspSystem", "write_ssp", "read_ssp", "simulate_ssp", "NS"]

NS: dict[str, str] = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


@dataclass(frozen=True)
class SspSystem:
    """An SSP system as read back: FMU paths (extracted), connections, parameter sets (s)."""

    name: str
    fmus: dict[str, str]
    connections: tuple[tuple[str, str], ...]
    parameter_sets: dict[str, dict[str, dict[str, float | int | bool | str]]]
    start_time: float = 0.0
    stop_time: float | None = None
    directory: str = ""
    sources: dict[str, str] = field(default_factory=dict)

    def parameters(self, parameter_set: str | None = None
                   ) -> dict[str, dict[str, float | int | bool | str]]:
        """Parameters of ``parameter_set`` (default: the only set, or none)."""
        if parameter_set is None:
            if len(self.parameter_sets) > 1:
                raise ValueError(f"SSP has several parameter sets "
                                 f"({', '.join(self.parameter_sets)}); name one")
            return next(iter(self.parameter_sets.values()), {})
        if parameter_set not in self.parameter_sets:
            raise ValueError(f"no parameter set {parameter_set!r}; available: "
                             f"{', '.join(self.parameter_sets) or '(none)'}")
        return self.parameter_sets[parameter_set]


def _ssv_value(typ: str, value: float | int | bool | str) -> str:
    if typ == "Real":
        return f'<ssv:Real value="{float(value)!r}"/>'
    if typ in ("Integer", "Enumeration"):
        return f'<ssv:Integer value="{int(value)}"/>'
    if typ == "Boolean":
        return f'<ssv:Boolean value="{"true" if value else "false"}"/>'
    return f"<ssv:String value={quoteattr(str(value))}/>"


def _parameter_set(name: str, params: Mapping[str, tuple[str, object]], indent: str) -> str:
    lines = [f'{indent}<ssv:ParameterSet version="1.0" name={quoteattr(name)}>',
             f"{indent}  <ssv:Parameters>"]
    for pname, (typ, value) in params.items():
        lines.append(f"{indent}    <ssv:Parameter name={quoteattr(pname)}>"
                     f"{_ssv_value(typ, value)}</ssv:Parameter>")
    lines += [f"{indent}  </ssv:Parameters>", f"{indent}</ssv:ParameterSet>"]
    return "\n".join(lines)


def write_ssp(path: str | os.PathLike, fmus: Mapping[str, str | os.PathLike], *,
              connections: Sequence[tuple[str, str]] | None = None,
              auto_connect: bool | Sequence[str] | None = None,
              parameters: Mapping[str, Mapping[str, float | int | bool | str]] | None = None,
              start_time: float = 0.0, stop_time: float = 10.0,
              parameter_set: str = "default", ssv_files: bool = False,
              name: str = "system") -> Path:
    """Write an SSP 1.0 package coupling ``fmus`` (instance name -> ``.fmu`` path).

    ``connections``, ``auto_connect`` and ``parameters`` mean what they mean for
    :class:`~seatmodel.cosim.harness.CoSimulation` and are checked the same way
    (``ValueError`` before anything is written). Times in s.

    Returns
    -------
    Path
        ``path``.
    """
    if not stop_time > start_time:
        raise ValueError(f"stop_time {stop_time!r} must be > start_time {start_time!r}")
    check = CoSimulation(fmus, 1.0, connections=connections, auto_connect=auto_connect,
                         parameters=parameters, record=[])
    check.close()
    sources: dict[str, str] = {}
    by_file: dict[str, str] = {}
    for inst, p in fmus.items():
        real = os.path.realpath(os.fspath(p))
        if real not in by_file:
            base = Path(real).name
            taken = set(by_file.values())
            stem, k = Path(base).stem, 1
            while f"resources/{base}" in taken:
                k += 1
                base = f"{stem}_{k}.fmu"
            by_file[real] = f"resources/{base}"
        sources[inst] = by_file[real]

    ssv_docs: dict[str, str] = {}
    comp_xml = []
    for inst in fmus:
        variables = check._instances[inst].variables
        bound = check.parameters.get(inst, {})
        conn = []
        for vname, sv in variables.items():
            if sv.causality in ("input", "output") and sv.type == "Real":
                conn.append(f'        <ssd:Connector name={quoteattr(vname)} '
                            f'kind="{sv.causality}"><ssc:Real/></ssd:Connector>')
        for pname, (typ, _) in bound.items():
            if variables[pname].causality == "parameter":
                tag = {"Real": "Real", "Boolean": "Boolean", "String": "String"}.get(typ, "Integer")
                conn.append(f'        <ssd:Connector name={quoteattr(pname)} kind="parameter">'
                            f"<ssc:{tag}/></ssd:Connector>")
        parts = [f"    <ssd:Component name={quoteattr(inst)} "
                 f'type="application/x-fmu-sharedlibrary" source={quoteattr(sources[inst])}>',
                 "      <ssd:Connectors>", *conn, "      </ssd:Connectors>"]
        if bound:
            parts.append("      <ssd:ParameterBindings>")
            if ssv_files:
                rel = f"resources/{inst}.ssv"
                ssv_docs[rel] = ('<?xml version="1.0" encoding="UTF-8"?>\n'
                                 + _parameter_set(parameter_set, bound, "").replace(
                                     "<ssv:ParameterSet ",
                                     f'<ssv:ParameterSet xmlns:ssv="{NS["ssv"]}" ', 1) + "\n")
                parts.append(f"        <ssd:ParameterBinding source={quoteattr(rel)}/>")
            else:
                parts += ["        <ssd:ParameterBinding>", "          <ssd:ParameterValues>",
                          _parameter_set(parameter_set, bound, "            "),
                          "          </ssd:ParameterValues>", "        </ssd:ParameterBinding>"]
            parts.append("      </ssd:ParameterBindings>")
        parts.append("    </ssd:Component>")
        comp_xml.append("\n".join(parts))
    conn_xml = [f"    <ssd:Connection startElement={quoteattr(c.source_instance)} "
                f"startConnector={quoteattr(c.source)} endElement={quoteattr(c.target_instance)} "
                f"endConnector={quoteattr(c.target)}/>" for c in check.connections]
    ssd = "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" xmlns:ssc="{NS["ssc"]}" '
        f'xmlns:ssv="{NS["ssv"]}" version="1.0" name={quoteattr(name)} '
        'generationTool="seatmodel.cosim.ssp">',
        f"  <ssd:System name={quoteattr(name)}>",
        "  <ssd:Elements>", *comp_xml, "  </ssd:Elements>",
        "  <ssd:Connections>", *conn_xml, "  </ssd:Connections>",
        "  </ssd:System>",
        f'  <ssd:DefaultExperiment startTime="{float(start_time)!r}" '
        f'stopTime="{float(stop_time)!r}"/>',
        "</ssd:SystemStructureDescription>", ""])
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd)
        for real, rel in by_file.items():
            z.write(real, rel)
        for rel, text in ssv_docs.items():
            z.writestr(rel, text)
    return out


def _parse_value(node: ET.Element) -> float | int | bool | str:
    tag = node.tag.split("}")[-1]
    v = node.get("value", "")
    if tag == "Real":
        return float(v)
    if tag == "Integer":
        return int(v)
    if tag == "Boolean":
        return v.strip().lower() in ("true", "1")
    if tag in ("String", "Enumeration"):
        return v
    raise ValueError(f"unsupported SSV value element {tag!r}")


def _read_parameter_set(node: ET.Element) -> tuple[str, dict[str, float | int | bool | str]]:
    values = {}
    for p in node.findall("ssv:Parameters/ssv:Parameter", NS):
        child = next(iter(p), None)
        if child is None:
            raise ValueError(f"SSV parameter {p.get('name')!r} has no value")
        values[p.get("name")] = _parse_value(child)
    return node.get("name", ""), values


def read_ssp(path: str | os.PathLike, directory: str | os.PathLike) -> SspSystem:
    """Extract the SSP ``path`` into ``directory`` and read its system structure.

    Raises
    ------
    ValueError
        If the package has no ``SystemStructure.ssd``, is not SSP 1.0, or a component
        or parameter file is missing.
    """
    directory = Path(directory)
    with zipfile.ZipFile(path) as z:
        if "SystemStructure.ssd" not in z.namelist():
            raise ValueError(f"{path}: no SystemStructure.ssd in the package")
        z.extractall(directory)
    root = ET.parse(directory / "SystemStructure.ssd").getroot()
    if root.tag != f"{{{NS['ssd']}}}SystemStructureDescription" or root.get("version") != "1.0":
        raise ValueError(f"{path}: not an SSP 1.0 SystemStructureDescription")
    system = root.find("ssd:System", NS)
    if system is None:
        raise ValueError(f"{path}: no ssd:System")
    fmus, sources = {}, {}
    psets: dict[str, dict[str, dict]] = {}
    for comp in system.findall("ssd:Elements/ssd:Component", NS):
        inst, src = comp.get("name"), comp.get("source", "")
        f = directory / src
        if not f.is_file():
            raise ValueError(f"{path}: component {inst!r} source {src!r} not in the package")
        fmus[inst], sources[inst] = str(f), src
        for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            node = b.find("ssd:ParameterValues/ssv:ParameterSet", NS)
            if node is None:
                ssv = directory / b.get("source", "")
                if not ssv.is_file():
                    raise ValueError(f"{path}: parameter file {b.get('source')!r} missing")
                node = ET.parse(ssv).getroot()
            set_name, values = _read_parameter_set(node)
            psets.setdefault(set_name, {}).setdefault(inst, {}).update(values)
    conns = tuple((f"{c.get('startElement')}.{c.get('startConnector')}",
                   f"{c.get('endElement')}.{c.get('endConnector')}")
                  for c in system.findall("ssd:Connections/ssd:Connection", NS))
    de = root.find("ssd:DefaultExperiment", NS)
    start = float(de.get("startTime", 0.0)) if de is not None else 0.0
    stop = float(de.get("stopTime")) if de is not None and de.get("stopTime") else None
    return SspSystem(name=root.get("name", ""), fmus=fmus, connections=conns,
                     parameter_sets=psets, start_time=start, stop_time=stop,
                     directory=str(directory), sources=sources)


def simulate_ssp(path: str | os.PathLike, step_size: float, *, stop_time: float | None = None,
                 parameter_set: str | None = None, method: str = "jacobi",
                 record: Sequence[str] | None = None, isolated: bool = False) -> np.ndarray:
    """Run an SSP with the harness (default Jacobi, as ecos); return the recorded result.

    ``stop_time`` defaults to the DefaultExperiment's; ``isolated`` runs it in a fresh
    process (see :func:`~seatmodel.cosim.harness.simulate_system`). Extracted files are
    removed afterwards.
    """
    tmp = tempfile.mkdtemp(prefix="ssp_")
    try:
        sys_ = read_ssp(path, tmp)
        stop = stop_time if stop_time is not None else sys_.stop_time
        if stop is None:
            raise ValueError("no stop_time given and the SSP has no DefaultExperiment stopTime")
        return simulate_system(sys_.fmus, stop, step_size, isolated=isolated,
                               connections=sys_.connections, auto_connect=False,
                               parameters=sys_.parameters(parameter_set), method=method,
                               record=record, start_time=sys_.start_time)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
