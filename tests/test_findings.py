"""The seed paper's findings and the reference experiments' directions, with the shipped
(calibrated) parameters. Measures: see seatmodel/validation.py. A finding the calibrated
model contradicts is marked xfail(strict=True) with the reason, never tuned in by hand."""

from __future__ import annotations

import pytest

from seatmodel.validation import findings, rotation_gain

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def paper_findings(lab_runs):
    return {f["claim"]: f for f in findings(lambda cm, ax: lab_runs(cm, ax))}


@pytest.mark.xfail(strict=True, reason=(
    "contradicted by the calibrated model: calibrating MB_friction to the vertical targets "
    "gives it soft cushions and spine, and its trunk pitches ~3x more than MB_shear in "
    "fore-aft excitation; no fore-aft/lateral human data constrain the postural gains"))
def test_finding_1_friction_restricts_rotation(paper_findings):
    assert paper_findings[1]["holds"], paper_findings[1]["values"]


def test_finding_2_fe_raises_vertical_head_transmissibility(paper_findings):
    assert paper_findings[2]["holds"], paper_findings[2]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted by the calibrated model: both meet the vertical targets, but MB_shear's "
    "seat-to-head peak (1.56 at 5.2 Hz) is ~20 % above MB_friction's (1.30 at 5.7 Hz), "
    "beyond the stated 15 %"))
def test_finding_3_shear_and_friction_comparable_vertically(paper_findings):
    assert paper_findings[3]["holds"], paper_findings[3]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "contradicted by the calibrated model in lateral excitation: MB_shear and FE differ by "
    "~10 % in fore-aft but ~34 % in lateral (stated bound 25 %)"))
def test_finding_4_shear_close_to_fe_horizontally(paper_findings):
    assert paper_findings[4]["holds"], paper_findings[4]["values"]


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced: with the uncalibrated postural gains a low backrest gives more head "
    "pitch than a high one in fore-aft excitation (no fore-aft human data calibrate them)"))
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
