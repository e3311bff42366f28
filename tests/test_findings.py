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
    "half contradicted (one occupant on one seat, FE on discrete, recalibrated, 2026-12-15): "
    "in lateral excitation MB_friction's trunk and head roll are the lowest (trunk 4.0e-5 "
    "against MB_shear 1.2e-3 and FE 4.4e-3 rad/(m/s2)), but in fore-aft its head pitch is "
    "not (0.021 against MB_shear 0.027 and FE 0.015) and its trunk pitch only just (2.195e-3 "
    "against FE 2.212e-3 and MB_shear 3.7e-3)"))
def test_finding_1_friction_restricts_rotation(paper_findings):
    assert paper_findings[1]["holds"], paper_findings[1]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, FE on discrete, recalibrated, 2026-12-15): FE's "
    "vertical seat-to-head peak is 1.58 at 6.15 Hz, MB_shear's 2.01 at 4.4 Hz"))
def test_finding_2_fe_raises_vertical_head_transmissibility(paper_findings):
    assert paper_findings[2]["holds"], paper_findings[2]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, FE on discrete, recalibrated, 2026-12-15): "
    "MB_shear's seat-to-head peak (2.01 at 4.4 Hz) is 51 % above MB_friction's (1.33 at "
    "7.35 Hz), and 2.95 Hz apart (stated: 15 %, 0.75 Hz)"))
def test_finding_3_shear_and_friction_comparable_vertically(paper_findings):
    assert paper_findings[3]["holds"], paper_findings[3]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted (one occupant on one seat, FE on discrete, recalibrated, MB_shear's "
    "restraints identified from FE, 2026-12-15): the head differs by 62 % in lateral and 58 % "
    "in fore-aft excitation (stated: 25 %; before the recalibration 23 % and 54 %); FE's "
    "lateral sway mode (2.97 Hz, head peak 7.5 by the linear model) is far less damped than "
    "MB_shear's"))
def test_finding_4_shear_close_to_fe_horizontally(paper_findings):
    assert paper_findings[4]["holds"], paper_findings[4]["values"]


def test_lateral_half_of_finding_1(paper_findings):
    """What holds: in lateral excitation MB_friction gives the lowest trunk and head roll."""
    v1 = paper_findings[1]["values"]
    for name in ("trunk.r_x / a_y", "head.r_x / a_y"):
        g = v1[name]
        assert g["MB_friction"] < g["MB_shear"] and g["MB_friction"] < g["FE"], (name, g)


@pytest.mark.xfail(strict=True, reason=(
    "contradicted since the recalibration with FE on discrete (2026-12-15): MB_shear's "
    "lateral head differs from FE's by 62 % (it was 23 %); FE's lateral sway mode is lightly "
    "damped at the new optimum (foam 40.5 kPa, spine damping ratio 0.058)"))
def test_lateral_half_of_finding_4(paper_findings):
    """In lateral excitation MB_shear's head follows FE within 25 %."""
    assert paper_findings[4]["values"]["head"]["y"] < 0.25


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced (one occupant on one seat, FE on discrete, recalibrated, 2026-12-15): a "
    "low backrest gives 2.4 times the head pitch of a high one in fore-aft excitation (0.065 "
    "against 0.027 rad/(m/s2)); "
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
