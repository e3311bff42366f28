"""MB_shear's point restraints: seat values, identified factors, and how parameters set them."""

import pytest

from seatmodel.config import model_config
from seatmodel.control import model_tuning
from seatmodel.interface import PARAMETER_BY_NAME, SHIPPED_VALUE
from seatmodel.seat.indentation import PAN_SHEAR_SHARES, pan_shear, patch_values
from seatmodel.seat.restraints import (PARAMETER_NAMES, default_values, factors, load_record,
                                       physical_values, resolve)


def test_every_restraint_parameter_is_in_the_contract_with_the_shipped_start():
    for name in PARAMETER_NAMES + ("restraint.stiffness", "restraint.damping"):
        var = PARAMETER_BY_NAME[name]
        assert var.start == SHIPPED_VALUE == var.sentinel and var.explicit_min == 0.0
    assert sum(n.endswith("_torsion") for n in PARAMETER_NAMES) == 2
    assert {n.split(".")[1] for n in PARAMETER_NAMES} == {"thigh", "pelvis", "back"}


def test_seat_values_are_fe_pan_and_the_foams_patch():
    tuning = model_tuning("slouched", "MB_shear", "low")
    seat = physical_values("slouched", "low", tuning)
    shear = pan_shear(tuning.cushion_pan)
    share = dict(PAN_SHEAR_SHARES)
    assert seat["restraint.pelvis.stiffness_x"] == pytest.approx(shear["x"][0] * share["pelvis"])
    assert seat["restraint.thigh.damping_y"] == pytest.approx(shear["y"][1] * share["thigh_l"])
    patch = patch_values("slouched", "low", tuning.foam_young_modulus_pa)
    assert len(patch) == 2  # the back restraint is shared by both shapes on the foam
    assert seat["restraint.back.stiffness_z"] == pytest.approx(
        sum(p.stiffness["up"] for p in patch))
    assert seat["restraint.back.damping_torsion"] == pytest.approx(
        sum(p.damping["torsion"] for p in patch))


def test_shipped_values_are_seat_values_times_the_identified_factors():
    record = load_record()
    f = factors(record)
    assert set(f) == set(PARAMETER_NAMES) and all(0.1 <= v <= 10.0 for v in f.values())
    assert ["erect", "high"] in record["identified_on"]
    tuning = model_tuning("erect", "MB_shear", "high")
    seat = physical_values("erect", "high", tuning)
    shipped = default_values("erect", "high", tuning)
    for name in PARAMETER_NAMES:
        assert shipped[name] == pytest.approx(seat[name] * f[name], rel=1e-8)
        assert shipped[name] == float(f"{shipped[name]:.9g}")  # as the MJCF prints it


def test_a_configuration_with_factors_of_its_own_ships_them_the_others_the_shared_set():
    record = {"factors": {n: 2.0 for n in PARAMETER_NAMES},
              "configurations": {"slouched/middle": {"factors": {n: 0.5 for n in PARAMETER_NAMES}}}}
    for posture, support, factor in (("slouched", "middle", 0.5), ("erect", "high", 2.0),
                                     ("slouched", "high", 2.0)):
        tuning = model_tuning(posture, "MB_shear", support)
        seat = physical_values(posture, support, tuning)
        shipped = default_values(posture, support, tuning, record=record)
        for name in PARAMETER_NAMES:
            assert shipped[name] == pytest.approx(seat[name] * factor, rel=1e-8), name
    assert factors(record) == {n: 2.0 for n in PARAMETER_NAMES}  # no configuration: shared


def test_resolve_shipped_own_and_legacy_values():
    defaults = {n: 1000.0 + k for k, n in enumerate(PARAMETER_NAMES)}
    cfg = model_config({})
    assert resolve(cfg.restraint_parameters(), defaults) == defaults  # all -1: shipped
    own = model_config({"restraint.pelvis.stiffness_x": 0.0, "restraint.back.damping_z": 12.5})
    got = resolve(own.restraint_parameters(), defaults)
    assert got["restraint.pelvis.stiffness_x"] == 0.0  # 0 is a value: no restraint there
    assert got["restraint.back.damping_z"] == 12.5
    assert {k: v for k, v in got.items() if k not in ("restraint.pelvis.stiffness_x",
                                                       "restraint.back.damping_z")} == {
        k: v for k, v in defaults.items() if k not in ("restraint.pelvis.stiffness_x",
                                                        "restraint.back.damping_z")}
    # contract v1's pair: one value at every point and in-plane axis, over per-point values
    legacy = model_config({"restraint.stiffness": 20000.0, "restraint.pelvis.stiffness_x": 5.0,
                           "restraint.back.stiffness_torsion": 7.0})
    got = resolve(legacy.restraint_parameters(), defaults)
    for name in PARAMETER_NAMES:
        if name.endswith("stiffness_torsion"):
            assert got[name] == 7.0  # torsion is no in-plane axis: its own parameter
        elif ".stiffness_" in name:
            assert got[name] == 20000.0
        else:
            assert got[name] == defaults[name]


@pytest.mark.parametrize("value", [-0.5, -2.0, 2e5 + 1.0, float("nan")])
def test_restraint_values_outside_the_range_are_refused(value):
    with pytest.raises(ValueError, match="restraint.thigh.stiffness_x"):
        model_config({"restraint.thigh.stiffness_x": value})
