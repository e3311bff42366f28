"""The virtual tests of the FE foam under the FE occupant's back, and the table they write."""

import math

import numpy as np
import pytest

from seatmodel.control import model_tuning
from seatmodel.interface import OUTPUT_NAMES
from seatmodel.scene import BACKREST_HEIGHT_M
from seatmodel.seat.foam import FoamParams
from seatmodel.seat.indentation import (PAN_SHEAR_SHARES, STORED, contact_patch, load_table,
                                        pan_shear, patch_test, shear_ratios, table_entry)
from seatmodel.simulator import Simulator


def _foam(posture, support, scale=1.0):
    e = model_tuning(posture, "FE", support).foam_young_modulus_pa
    return FoamParams(height_m=BACKREST_HEIGHT_M[support], young_modulus_pa=scale * e)


@pytest.fixture(scope="module")
def erect_high():
    sim = Simulator({"contact_model": "FE"})
    return sim, contact_patch("erect", "high", sim)


def test_the_patch_is_where_the_fe_occupant_rests(erect_high):
    sim, patch = erect_high
    # on the high backrest only the upper back touches the foam (the lumbar lordosis keeps
    # the lower back away), pushed by the foam towards the occupant
    assert [p.name for p in patch] == ["upperback"]
    p = patch[0]
    out = dict(zip(OUTPUT_NAMES, sim.outputs()))
    backrest = np.array([out[f"contact.backrest.F_{a}"] for a in "xyz"])
    # the occupant's force on the backrest is the foam's on the shape, reversed
    assert -backrest == pytest.approx(p.force_n, abs=1e-6 * np.linalg.norm(p.force_n))
    assert p.load_n == pytest.approx(float(p.force_n @ p.normal), rel=0.02)
    assert np.linalg.norm(p.normal) == pytest.approx(1.0) and p.normal[1] == 0.0
    assert float(p.normal @ p.up) == pytest.approx(0.0, abs=1e-12)
    assert 0.0 < np.linalg.norm(p.shift_m) < 0.02  # the occupant sank a few mm


def test_the_shipped_table_is_what_the_test_measures(erect_high):
    _, patch = erect_high
    entry = table_entry("erect", "high")
    e = entry["young_modulus_pa"]
    test = patch_test(patch, _foam("erect", "high"))
    assert list(test.names) == list(entry["shapes"])
    for name in test.names:
        stored = entry["shapes"][name]
        for key in STORED:
            assert test.value(name, key) / e == pytest.approx(
                stored["stiffness_per_pa"][key], rel=1e-5), key
            assert test.value(name, key, "damping") / e == pytest.approx(
                stored["damping_per_pa"][key], rel=1e-5), key
        # the indenter carries the FE occupant's load
        assert test.reaction[0, 0] == pytest.approx(stored["load_n"], rel=2e-3)


def test_foam_stiffness_is_proportional_to_its_modulus_and_shear_is_softer(erect_high):
    _, patch = erect_high
    a = patch_test(patch, _foam("erect", "high"))
    b = patch_test(patch, _foam("erect", "high", 2.0))
    for key in STORED:  # stiffness per Pa: the same within the contact's nonlinearity, and
        # in torsion within the friction contact's impedance, which the modulus does not scale
        # (measured: -1.4 % normal, -2.3 % tilt, -3 % in plane, -10 % torsion)
        rel = 0.15 if key == "torsion" else 0.05
        assert b.value("upperback", key) / 2 == pytest.approx(a.value("upperback", key),
                                                             rel=rel), key
    # a block bonded at its rear face is softer in shear than in compression
    k = {key: a.value("upperback", key) for key in STORED}
    assert 0.1 < k["up"] / k["normal"] < 0.8 and 0.1 < k["lateral"] / k["normal"] < 0.8
    # Kelvin-Voigt foam: the normal damping is about the foam's damping_s times stiffness
    c = a.value("upperback", "normal", "damping")
    assert c / k["normal"] == pytest.approx(FoamParams().damping_s, rel=0.25)


def test_every_configuration_has_a_patch_with_physical_numbers():
    table = load_table()
    assert len(table["entries"]) == 6
    for key, e in table["entries"].items():
        assert e["shapes"], key
        for name, s in e["shapes"].items():
            assert s["load_n"] > 20.0, (key, name)
            k = s["stiffness_per_pa"]
            assert k["normal"] > max(k["up"], k["lateral"]) > 0.0, (key, name)
            assert k["tilt"] > 0.0 and k["torsion"] > 0.0, (key, name)
            assert all(v > 0.0 for v in s["damping_per_pa"].values()), (key, name)
        if len(e["shapes"]) > 1:  # the foam's coupled matrix: symmetric, positive definite
            k = np.array(e["coupled"]["stiffness_per_pa"])
            assert k.shape == (4 * len(e["shapes"]),) * 2, key
            assert np.allclose(k, k.T, rtol=0.0, atol=0.05 * np.max(np.abs(k))), key
            assert np.min(np.linalg.eigvalsh(0.5 * (k + k.T))) > 0.0, key
        else:
            assert e["coupled"] is None, key


def test_pan_shear_is_the_pans_cushion_times_the_foams_ratio():
    tuning = model_tuning("erect", "FE", "high")
    ratios = shear_ratios()
    s = table_entry("erect", "high")["shapes"]["upperback"]["stiffness_per_pa"]
    assert ratios == pytest.approx({"x": s["up"] / s["normal"], "y": s["lateral"] / s["normal"]})
    shear = pan_shear(tuning.cushion_pan)
    for axis in ("x", "y"):
        assert shear[axis] == pytest.approx((tuning.cushion_pan[0] * ratios[axis],
                                             tuning.cushion_pan[1] * ratios[axis]))
    assert math.isclose(sum(s for _, s in PAN_SHEAR_SHARES), 1.0)
