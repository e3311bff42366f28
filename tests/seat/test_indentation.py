"""The virtual indentation test of the FE foam, and the one seat built from its table."""

import math

import mujoco
import numpy as np
import pytest

from seatmodel.config import model_config
from seatmodel.control import model_tuning
from seatmodel.scene import build_scene
from seatmodel.seat.foam import FoamParams
from seatmodel.seat.indentation import (PAN_SHEAR_SHARES, backrest_cushion, indentation_test,
                                        load_table, pan_shear, table_entry)


def _model(contact_model, **params):
    cfg = model_config({"contact_model": contact_model, **params})
    return mujoco.MjModel.from_xml_string(build_scene(cfg).xml)


def test_the_shipped_table_is_what_the_test_measures():
    entry = table_entry("erect", "high")
    r = indentation_test("erect", "high", entry["preload_n"],
                         FoamParams(young_modulus_pa=entry["young_modulus_pa"]))
    for name, value in (("k_normal_per_pa", r.k_normal), ("k_lateral_per_pa", r.k_lateral),
                        ("k_up_per_pa", r.k_up), ("depth_m", r.depth_m)):
        assert value == pytest.approx(entry[name], rel=1e-9), name
    assert list(r.shapes) == entry["shapes"]


def test_foam_stiffness_is_proportional_to_its_modulus_and_shear_is_softer():
    e0 = 60e3
    a = indentation_test("erect", "middle", 130.0, FoamParams(young_modulus_pa=e0))
    b = indentation_test("erect", "middle", 130.0, FoamParams(young_modulus_pa=2 * e0))
    # stiffness per Pa: the same within the small geometric nonlinearity of the indentation
    assert b.k_normal == pytest.approx(a.k_normal, rel=0.03)
    assert b.depth_m == pytest.approx(a.depth_m / 2, rel=0.05)
    assert 0.0 < a.depth_m < 0.02
    # a block bonded at its rear face is softer in shear than in compression
    assert 0.1 < a.k_lateral / a.k_normal < 0.8
    assert 0.1 < a.k_up / a.k_normal < 0.8


def test_every_configuration_has_an_entry_with_physical_numbers():
    table = load_table()
    assert len(table["entries"]) == 6
    for key, e in table["entries"].items():
        assert e["preload_n"] > 20.0, key
        assert e["k_normal_per_pa"] > e["k_lateral_per_pa"] > 0.0, key


@pytest.mark.parametrize("contact_model", ["MB_friction", "MB_shear"])
@pytest.mark.parametrize("support", ["low", "high"])
def test_mb_backrest_cushion_is_the_foam_under_the_back(contact_model, support):
    m = _model(contact_model, backrest_support=support)
    tuning = model_tuning("erect", contact_model, support)
    k_expected, c_expected = backrest_cushion("erect", support, tuning.foam_young_modulus_pa)
    back = [j for j in range(m.njnt) if m.joint(j).name.startswith("back_")
            and m.joint(j).name.endswith("_tz")]
    assert back
    assert sum(m.jnt_stiffness[j] for j in back) == pytest.approx(k_expected, rel=1e-8)
    assert sum(m.dof_damping[m.jnt_dofadr[j]] for j in back) == pytest.approx(c_expected,
                                                                              rel=1e-8)
    # the Kelvin-Voigt foam: damping is the foam's damping_s times stiffness
    assert c_expected / k_expected == pytest.approx(FoamParams().damping_s)


def _pan_restraints(m):
    out = {}
    for a in range(m.nu):
        name = m.actuator(a).name
        if name.startswith("restraint_"):
            out[name] = (-m.actuator_biasprm[a, 1], -m.actuator_biasprm[a, 2])
    return out


def test_fe_pan_shear_is_the_seat_and_not_the_mb_shear_parameters():
    tuning = model_tuning("erect", "FE", "high")
    shear = pan_shear("erect", "high", tuning.cushion_pan)
    r = _pan_restraints(_model("FE"))
    assert len(r) == 2 * len(PAN_SHEAR_SHARES)
    for axis in ("x", "y"):
        k_sum = sum(v[0] for n, v in r.items() if n.endswith(f"_{axis}"))
        c_sum = sum(v[1] for n, v in r.items() if n.endswith(f"_{axis}"))
        assert k_sum == pytest.approx(shear[axis][0], rel=1e-8)
        assert c_sum == pytest.approx(shear[axis][1], rel=1e-8)
    # restraint.* are MB_shear's: they leave FE unchanged
    other = _pan_restraints(_model("FE", **{"restraint.stiffness": 1234.0,
                                            "restraint.damping": 56.0}))
    assert other == r
    assert math.isclose(sum(s for _, s in PAN_SHEAR_SHARES), 1.0)


def test_one_occupant_on_one_seat_for_all_contact_models():
    tunings = [model_tuning("erect", cm, "high") for cm in ("MB_friction", "MB_shear", "FE")]
    assert all(t.to_dict() == tunings[0].to_dict() for t in tunings[1:])
    models = {cm: _model(cm) for cm in ("MB_friction", "MB_shear", "FE")}
    for name in ("spine_tz", "viscera_tz", "l5_ry", "t12_rx", "c7_ry"):
        values = {cm: (float(m.jnt_stiffness[m.joint(name).id]),
                       float(m.dof_damping[m.joint(name).dofadr[0]])) for cm, m in models.items()}
        assert len(set(values.values())) == 1, (name, values)
    pans = {cm: tuple(float(m.jnt_stiffness[m.joint(n).id]) for n in ("pan_buttock_l_tz",
                                                                     "pan_thigh_l_tz"))
            for cm, m in models.items()}
    assert len(set(pans.values())) == 1, pans
