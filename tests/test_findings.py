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
    "three quarters hold (one seat, MB backrest from FE's patch, MB_shear identified from FE, "
    "2026-12-18): MB_friction's trunk pitch (1.00e-3 against MB_shear 2.27e-3 and FE 2.39e-3 "
    "rad/(m/s2)), trunk roll (0.87e-3 against 3.03e-3 and 2.93e-3) and head roll (0.0174 "
    "against 0.0267 and 0.0266) are the lowest, its head pitch in fore-aft is not (0.0176 "
    "against 0.0145 and 0.0144)"))
def test_finding_1_friction_restricts_rotation(paper_findings):
    assert paper_findings[1]["holds"], paper_findings[1]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one seat, MB backrest from FE's patch, 2026-12-18): FE's vertical "
    "seat-to-head peak is 1.34 at 6.15 Hz, MB_shear's 1.43 at 5.90 Hz (7 % above)"))
def test_finding_2_fe_raises_vertical_head_transmissibility(paper_findings):
    assert paper_findings[2]["holds"], paper_findings[2]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one seat, MB backrest from FE's patch, 2026-12-18): MB_shear's "
    "seat-to-head peak (1.43 at 5.90 Hz) is 21 % above MB_friction's (1.19 at 3.15 Hz), and "
    "2.75 Hz apart (stated: 15 %, 0.75 Hz)"))
def test_finding_3_shear_and_friction_comparable_vertically(paper_findings):
    assert paper_findings[3]["holds"], paper_findings[3]["values"]


def test_finding_4_shear_close_to_fe_horizontally(paper_findings):
    """Holds (2026-12-18): the head differs by 3.9 % in fore-aft and 1.9 % in lateral
    excitation (stated: 25 %)."""
    assert paper_findings[4]["holds"], paper_findings[4]["values"]


def test_lateral_half_of_finding_1(paper_findings):
    """What holds: in lateral excitation MB_friction gives the lowest trunk and head roll,
    and in fore-aft the lowest trunk pitch."""
    v1 = paper_findings[1]["values"]
    for name in ("trunk.r_x / a_y", "head.r_x / a_y", "trunk.r_y / a_x"):
        g = v1[name]
        assert g["MB_friction"] < g["MB_shear"] and g["MB_friction"] < g["FE"], (name, g)


def test_lateral_half_of_finding_4(paper_findings):
    """In lateral excitation MB_shear's head follows FE within 25 %."""
    assert paper_findings[4]["values"]["head"]["y"] < 0.25


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced (one seat, MB backrest from FE's patch, 2026-12-18): a low "
    "backrest gives 4.6 times the head pitch of a high one in fore-aft excitation (0.067 "
    "against 0.0145 rad/(m/s2)); "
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
