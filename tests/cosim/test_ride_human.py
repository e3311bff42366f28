"""VehicleRide coupled two-way with SeatedHuman (the product case), short rides."""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.cosim import simulate_system
from seatmodel.interface import G_STANDARD
from seatmodel.iso2631 import weight

pytestmark = pytest.mark.integration
DURATION = 6.0
PARAMS = {"vehicle": {"road.class": "D", "vehicle.speed": 20.0, "road.seed": 2}}


def _ride(vehicle, occupant, step=1e-3, method="gauss-seidel", duration=DURATION):
    res = simulate_system({"vehicle": vehicle, "occupant": occupant}, duration, step,
                          parameters=PARAMS, method=method, order=["vehicle", "occupant"],
                          record=["vehicle.seat.a_z", "occupant.seat.F_z"])
    fs = 1.0 / step
    aw = weight(res["vehicle.seat.a_z"], fs, "Wk")
    skip = int(2.0 * fs)  # weighting filter start-up
    return res, float(np.sqrt(np.mean(aw[skip:] ** 2)))


@pytest.fixture(scope="module")
def base_ride(project_fmus):
    return _ride(project_fmus["vehicle"], project_fmus["occupant"])


def test_step_size_and_ordering_converge(project_fmus, base_ride):
    _, aw = base_ride
    _, aw_half = _ride(project_fmus["vehicle"], project_fmus["occupant"], step=5e-4)
    _, aw_jac = _ride(project_fmus["vehicle"], project_fmus["occupant"], method="jacobi")
    assert aw > 0.1
    assert abs(aw_half - aw) < 0.02 * aw
    assert abs(aw_jac - aw) < 0.02 * aw


def test_two_way_coupling_is_real(project_fmus, fmus, base_ride):
    res, aw = base_ride
    # the occupant's static force on the vehicle equals its weight
    assert res["occupant.seat.F_z"][0] == pytest.approx(-75.0 * G_STANDARD, rel=1e-3)
    # a rigid 75 kg mass instead of the human changes the seat response
    _, aw_rigid = _ride(project_fmus["vehicle"], fmus["occupant"])
    assert abs(aw_rigid - aw) > 0.02 * aw
