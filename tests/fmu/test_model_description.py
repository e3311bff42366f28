"""modelDescription.xml writer: fmpy validation and declared content (no FMU build)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from seatmodel.fmu.model_description import write_model_description
from seatmodel.interface import ENUMERATIONS, SEATED_HUMAN_VARIABLES, UNITS, Variable


#: A small table with every kind the writer handles (Real, Integer, Enumeration; input,
#: fixed parameters, outputs) and the units it needs.
TOY_ENUMERATIONS: dict[str, tuple[tuple[str, str], ...]] = {
    "DampingLaw": (("viscous", "linear viscous damper with coefficient damping"),
                   ("undamped", "no damping (damping is ignored)")),
}
TOY_UNITS: dict[str, dict[str, int]] = {
    "m/s2": {"m": 1, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2}, "m": {"m": 1},
    "kg": {"kg": 1}, "N/m": {"kg": 1, "s": -2}, "N.s/m": {"kg": 1, "s": -1},
}
TOY_VARIABLES: tuple[Variable, ...] = (
    Variable("seat.a_z", "input", "m/s2", "seat-base acceleration, z up", start=0.0),
    Variable("mass", "parameter", "kg", "oscillating mass", variability="fixed",
             start=10.0, min=0.1, max=200.0),
    Variable("stiffness", "parameter", "N/m", "spring stiffness", variability="fixed",
             start=4000.0, min=0.0, max=1e6),
    Variable("damping", "parameter", "N.s/m",
             "damper coefficient (negative: self-excited, unstable)", variability="fixed",
             start=40.0, min=-1000.0, max=1e5),
    Variable("damping_law", "parameter", "", "damping law", kind="Enumeration",
             variability="fixed", start=1, min=1, max=2, declared_type="DampingLaw"),
    Variable("substeps", "parameter", "", "internal substeps per communication step",
             kind="Integer", variability="fixed", start=1, min=1, max=100),
    Variable("initial.d_z", "parameter", "m", "relative displacement at t = 0",
             variability="fixed", start=0.01, min=-0.1, max=0.1),
    Variable("mass.a_z", "output", "m/s2", "absolute acceleration of the mass, z up"),
    Variable("seat.F_z", "output", "N", "force of the mass on the seat, z up, with weight"),
    Variable("mass.d_z", "output", "m", "displacement of the mass relative to the seat"),
)


def _write(tmp_path: Path, variables, enumerations, units, **kw) -> Path:
    args = dict(model_identifier="Toy", model_name="Toy", description="toy",
                guid="{11111111-2222-3333-4444-555555555555}")
    args.update(kw)
    (tmp_path / "modelDescription.xml").write_text(
        write_model_description(variables, enumerations, units, **args), encoding="utf-8")
    return tmp_path


def test_toy_description_validates_and_declares_everything(tmp_path):
    d = _write(tmp_path, TOY_VARIABLES, TOY_ENUMERATIONS, TOY_UNITS)
    assert validate_fmu(str(d)) == []
    md = read_model_description(str(d))
    assert [v.name for v in md.modelVariables] == [v.name for v in TOY_VARIABLES]
    assert [v.valueReference for v in md.modelVariables] == list(range(len(TOY_VARIABLES)))
    units = {u.name: u for u in md.unitDefinitions}
    assert units["N"].baseUnit.kg == 1 and units["N"].baseUnit.m == 1
    assert units["N"].baseUnit.s == -2
    for v, row in zip(md.modelVariables, TOY_VARIABLES):
        assert v.description == row.description
        assert v.variability == row.variability
        if row.kind == "Real":
            assert v.unit == row.unit
        if row.causality == "parameter":
            assert v.initial == "exact"
            assert float(v.min) == row.min and float(v.max) == row.max
    law = next(v for v in md.modelVariables if v.name == "damping_law")
    assert law.type == "Enumeration" and law.declaredType.name == "DampingLaw"
    assert [(i.name, int(i.value)) for i in law.declaredType.items] == [("viscous", 1),
                                                                       ("undamped", 2)]
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate and not cs.needsExecutionTool
    assert not cs.canBeInstantiatedOnlyOncePerProcess
    assert md.defaultExperiment.stepSize == "0.001"
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert [u.variable.name for u in md.outputs] == outs
    assert [u.variable.name for u in md.initialUnknowns] == outs


def test_seated_human_table_validates(tmp_path):
    d = _write(tmp_path, SEATED_HUMAN_VARIABLES, ENUMERATIONS, UNITS,
               model_identifier="SeatedHuman", model_name="SeatedHuman",
               default_experiment={"stepSize": 0.001, "stopTime": 10.0})
    assert validate_fmu(str(d)) == []
    md = read_model_description(str(d))
    reals = [v for v in md.modelVariables if v.type == "Real"]
    assert reals and all(v.unit for v in reals)
    assert {t.name for t in md.typeDefinitions} == set(ENUMERATIONS)


@pytest.mark.parametrize("index, changes, match", [
    (0, {"unit": "furlong"}, "unit 'furlong'"),
    (1, {"start": 1000.0}, "start 1000.0 outside"),
    (1, {"variability": "continuous"}, "variability 'continuous'"),
    (4, {"declared_type": "Nope"}, "enumeration 'Nope'"),
    (1, {"description": ""}, "no description"),
    (7, {"start": 1.0}, "must not have a start"),
    (2, {"name": "mass"}, "duplicate variable names: mass"),
    (5, {"variability": "continuous", "causality": "input"}, "cannot be continuous"),
])
def test_invalid_tables_are_rejected_with_the_problem_named(index, changes, match):
    rows = list(TOY_VARIABLES)
    rows[index] = replace(rows[index], **changes)
    with pytest.raises(ValueError, match=match):
        write_model_description(rows, TOY_ENUMERATIONS, TOY_UNITS,
                                model_identifier="Toy", model_name="Toy", description="t",
                                guid="{x}")
