"""MB_shear as FE's reduced model beyond the default occupant: the other postures and
backrest heights, on the shared factors (predictions) or on factors of their own
(``seatmodel.reduction.OWN_FACTORS_ON``). A file of its own so that these FE runs share no
worker with the default occupant's (tests/test_reduction.py)."""

from __future__ import annotations

import pytest

from seatmodel.reduction import IDENTIFIED_ON, fidelity

from fidelity_runs import assert_fidelity, lab_runs_xyz


@pytest.mark.slow
@pytest.mark.parametrize("posture,support", [
    ("erect", "low"),        # prediction: a configuration left out of the identification
    ("slouched", "low"),     # identified on its own (its plates slide in-plane)
    ("slouched", "middle"),  # identified on its own
    ("slouched", "high"),    # identified on its own
])
def test_mb_shear_is_fes_reduced_model(lab_runs, posture, support):
    """With the shipped defaults (the shared factors, or the configuration's own) MB_shear
    gives FE's transmissibility at 0.3 m/s2 (the limits of
    :func:`fidelity_runs.assert_fidelity`)."""
    assert (posture, support) not in IDENTIFIED_ON  # the shared set was not fitted here
    assert_fidelity(fidelity(lab_runs_xyz(lab_runs, "FE", posture, support, 0.3),
                             lab_runs_xyz(lab_runs, "MB_shear", posture, support, 0.3)))


@pytest.mark.slow
def test_erect_middle_misses_only_its_seat_to_head_peak(lab_runs):
    """Erect / middle (identified on its own, its plates slide in-plane with the foam's
    coupling): every measure within its limit but the vertical seat-to-head peak, which is
    12 % low (measured; docs/one_seat.md): no restraint factor raises it."""
    result = fidelity(lab_runs_xyz(lab_runs, "FE", "erect", "middle", 0.3),
                      lab_runs_xyz(lab_runs, "MB_shear", "erect", "middle", 0.3))
    failed = {k for k, ok in result["passes"].items() if not ok}
    assert failed <= {"vz_stht_peak"}, failed
    fe_peak, mb_peak, _ = result["vertical"]["vz_stht_peak"]
    assert 0.85 < mb_peak / fe_peak < 1.0


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="erect / middle's seat-to-head peak is 12 % below FE's "
                                       "(limit 10 %): issue 25, docs/one_seat.md")
def test_erect_middle_is_fes_reduced_model(lab_runs):
    assert_fidelity(fidelity(lab_runs_xyz(lab_runs, "FE", "erect", "middle", 0.3),
                             lab_runs_xyz(lab_runs, "MB_shear", "erect", "middle", 0.3)))
