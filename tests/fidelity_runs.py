"""Helpers of the fidelity tests (tests/test_reduction*.py): the session's lab runs of one
configuration in x, y and z, and the assertion that every measure of
:func:`seatmodel.reduction.fidelity` meets its limit."""

from __future__ import annotations


def lab_runs_xyz(lab_runs, contact_model: str, posture: str, support: str, rms: float) -> dict:
    """The session's lab runs in x, y, z (the default occupant's shared with other tests)."""
    params = {} if (posture, support) == ("erect", "high") else {
        "posture": posture, "backrest_support": support}
    return {axis: lab_runs(contact_model, axis, rms=rms, **params) for axis in "xyz"}


def assert_fidelity(result: dict) -> None:
    """Translations within 15 %, pitch and roll within 25 % (mean relative |H| difference,
    0.5-8 Hz, FE coherent), vertical seat-to-head and apparent-mass peaks within 10 % and
    0.5 Hz: every measure of ``result`` passes; else the failing ones are named."""
    failed = {k: (result["errors"].get(k), result["vertical"].get(k))
              for k, ok in result["passes"].items() if not ok}
    assert not failed, failed
