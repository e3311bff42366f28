"""The seed paper's findings and the reference experiments' directions, with the shipped
(calibrated) parameters: one occupant on one seat for all three contact models. Measures: see seatmodel/validation.py. A finding the calibrated
model contradicts is marked xfail(strict=True) with the reason, never tuned in by hand."""

from __future__ import annotations

import pytest

from seatmodel.validation import findings, rotation_gain

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def paper_findings(lab_runs):
    return {f["claim"]: f for f in findings(lambda cm, ax: lab_runs(cm, ax))}


@pytest.mark.xfail(strict=True, reason=(
    "half contradicted (one occupant on one seat, calibrated on FE, 2026-12-15): in lateral "
    "excitation MB_friction's trunk and head roll are the lowest (trunk 5.2e-5 against "
    "MB_shear 1.36e-3 and FE 3.39e-3 rad/(m/s2)), but in fore-aft its head pitch is not "
    "(0.0207 against MB_shear 0.0228 and FE 0.0150) nor its trunk pitch (2.30e-3 against FE "
    "1.93e-3 and MB_shear 2.53e-3)"))
def test_finding_1_friction_restricts_rotation(paper_findings):
    assert paper_findings[1]["holds"], paper_findings[1]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, calibrated on FE, 2026-12-15): FE's vertical "
    "seat-to-head peak is 1.33 at 5.35 Hz, MB_shear's 1.77 at 5.80 Hz"))
def test_finding_2_fe_raises_vertical_head_transmissibility(paper_findings):
    assert paper_findings[2]["holds"], paper_findings[2]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, calibrated on FE, 2026-12-15): MB_shear's "
    "seat-to-head peak (1.77 at 5.80 Hz) is 49 % above MB_friction's (1.19 at 7.35 Hz), and "
    "1.55 Hz apart (stated: 15 %, 0.75 Hz)"))
def test_finding_3_shear_and_friction_comparable_vertically(paper_findings):
    assert paper_findings[3]["holds"], paper_findings[3]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, calibrated on FE, MB_shear's restraints "
    "identified from FE, 2026-12-15): the head differs by 44 % in lateral and 35 % in "
    "fore-aft excitation (stated: 25 %), although the lateral head peaks are alike (FE 3.40, "
    "MB_shear 3.07, both at 2.95 Hz)"))
def test_finding_4_shear_close_to_fe_horizontally(paper_findings):
    assert paper_findings[4]["holds"], paper_findings[4]["values"]


def test_lateral_half_of_finding_1(paper_findings):
    """What holds: in lateral excitation MB_friction gives the lowest trunk and head roll."""
    v1 = paper_findings[1]["values"]
    for name in ("trunk.r_x / a_y", "head.r_x / a_y"):
        g = v1[name]
        assert g["MB_friction"] < g["MB_shear"] and g["MB_friction"] < g["FE"], (name, g)


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, calibrated on FE, 2026-12-15): MB_shear's "
    "lateral head differs from FE's by 44 %, mean relative difference over 0.5-8 Hz; the "
    "peaks are alike (FE 3.40, MB_shear 3.07 at 2.95 Hz)"))
def test_lateral_half_of_finding_4(paper_findings):
    """In lateral excitation MB_shear's head follows FE within 25 %."""
    assert paper_findings[4]["values"]["head"]["y"] < 0.25


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced (one occupant on one seat, calibrated on FE, 2026-12-15): a low "
    "backrest gives 2.8 times the head pitch of a high one in fore-aft excitation (0.063 "
    "against 0.023 rad/(m/s2)); "
    "the postural gains, which no fore-aft human data calibrate, are those of the high one"))
def test_lower_back_support_reduces_head_motion_fore_aft(lab_runs):
    """Reference experiments (Mirakhorlo et al. 2022): a lower back support reduces head
    motion in fore-aft excitation."""
    high = lab_runs("MB_shear", "x", backrest_support="high")
    low = lab_runs("MB_shear", "x", backrest_support="low")
    assert rotation_gain(low, "x", "head") < rotation_gain(high, "x", "head")


def test_posture_changes_the_response(lab_runs):
    erect = lab_runs("MB_shear", "x")
    slouched = lab_runs("MB_shear", "x", posture="slouched")
    a, b = rotation_gain(erect, "x", "trunk"), rotation_gain(slouched, "x", "trunk")
    assert abs(a - b) > 0.05 * a
