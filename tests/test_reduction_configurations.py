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
    ("slouched", "low"),     # prediction: a configuration left out of the identification
    ("erect", "low"),        # prediction: another, since MB_shear settles on FE's floor load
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
