"""The built FMUs pass fmpy's validation and declare the contract's names and units."""

import pytest

pytestmark = pytest.mark.integration


def test_fmpy_validate_and_contract(fmus):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    for path in fmus.values():
        assert validate_fmu(str(path)) == []
    md = read_model_description(str(fmus["vehicle"]))
    v = {sv.name: sv for sv in md.modelVariables}
    for n in ("seat.F_x", "seat.F_y", "seat.F_z"):
        assert v[n].causality == "input" and v[n].unit == "N"
    for n in ("seat.M_x", "seat.M_y", "seat.M_z"):
        assert v[n].causality == "input" and v[n].unit == "N.m"
    for n in ("seat.a_x", "seat.a_y", "seat.a_z"):
        assert v[n].causality == "output" and v[n].unit == "m/s2"
    for n in ("seat.alpha_x", "seat.alpha_y", "seat.alpha_z"):
        assert v[n].causality == "output" and v[n].unit == "rad/s2"
    assert v["road.class"].type == "Enumeration"
    assert [i.name for i in v["road.class"].declaredType.items] == list("ABCDEFGH")
    assert v["road.seed"].type == "Integer"
    assert md.coSimulation.modelIdentifier == "VehicleRide"
    occ = {sv.name: sv for sv in read_model_description(str(fmus["occupant"])).modelVariables}
    assert occ["seat.a_z"].causality == "input" and occ["seat.F_z"].causality == "output"
