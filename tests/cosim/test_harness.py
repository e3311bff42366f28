"""Harness: coupled VehicleRide + RigidOccupant; checks before running; FMU errors with log.

pythonfmu 0.7.0 cannot host a second instance of a large FMU in one process, so every
run that instantiates VehicleRide goes through ``simulate_system(..., isolated=True)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.cosim import CoSimulation, Signal, simulate_system
from seatmodel.errors import FmuError
from seatmodel.interface import G_STANDARD

pytestmark = pytest.mark.integration

DURATION = 4.0
REC = ["vehicle.seat.a_z", "vehicle.seat.alpha_x", "vehicle.body.z", "occupant.seat.F_z"]


def _weighted_rms(x: np.ndarray, fs: float) -> float:
    try:
        from seatmodel.iso2631 import weight
        x = weight(x, fs, "Wk")
    except ImportError:  # plain rms until seatmodel.iso2631 exists
        pass
    return float(np.sqrt(np.mean(x[int(0.5 * fs):] ** 2)))


def _run(fmus, dt, method="gauss-seidel", vehicle=None, occupant=None, stop=DURATION):
    par = {"vehicle": {"road.class": "C", "road.seed": 2, **(vehicle or {})},
           "occupant": dict(occupant or {})}
    paths = {"vehicle": fmus["vehicle"], "occupant": fmus["occupant"]}
    return simulate_system(paths, stop, dt, parameters=par, method=method, record=REC,
                           order=["vehicle", "occupant"], isolated=True)


@pytest.fixture(scope="module")
def runs(fmus):
    return {
        "gs_1ms": _run(fmus, 1e-3),
        "gs_05ms": _run(fmus, 5e-4),
        "jac_1ms": _run(fmus, 1e-3, method="jacobi"),
        "empty": _run(fmus, 1e-3, vehicle={"seat.F_static_z": 0.0}, occupant={"body.mass": 0.0}),
    }


def test_result_layout(runs):
    r = runs["gs_1ms"]
    assert r.dtype.names == ("time", *REC)
    assert len(r) == int(round(DURATION / 1e-3)) + 1
    assert r["time"][0] == 0.0 and r["time"][-1] == pytest.approx(DURATION)


def test_step_size_convergence(runs):
    a = _weighted_rms(runs["gs_1ms"]["vehicle.seat.a_z"], 1e3)
    b = _weighted_rms(runs["gs_05ms"]["vehicle.seat.a_z"], 2e3)
    assert a > 0.1  # class C at 20 m/s: a real ride signal
    assert abs(a - b) / b < 0.02


def test_jacobi_and_gauss_seidel_agree(runs):
    a = _weighted_rms(runs["gs_1ms"]["vehicle.seat.a_z"], 1e3)
    b = _weighted_rms(runs["jac_1ms"]["vehicle.seat.a_z"], 1e3)
    assert abs(a - b) / b < 0.02


def test_two_way_coupling_is_real(runs):
    with_mass = _weighted_rms(runs["gs_1ms"]["vehicle.seat.a_z"], 1e3)
    empty = _weighted_rms(runs["empty"]["vehicle.seat.a_z"], 1e3)
    # 75 kg on a 1300 kg body at the seat point lowers the body frequencies a little and
    # changes the seat response by several per cent; numerical differences are < 0.5 %
    assert abs(with_mass - empty) / empty > 0.03
    assert np.all(runs["empty"]["occupant.seat.F_z"] == 0.0)
    # the occupant's force follows the seat motion: F_z = -m (g + a_z) (rigid mass at the
    # seat point, roll/pitch terms are zero for a mass straight above the reference point)
    r = runs["gs_1ms"]
    fz = r["occupant.seat.F_z"]
    assert np.allclose(fz, -75.0 * (G_STANDARD + r["vehicle.seat.a_z"]), atol=1e-9)


def test_static_force_equals_weight(fmus):
    r = _run(fmus, 1e-3, vehicle={"vehicle.speed": 0.0}, stop=0.5)
    assert np.allclose(r["occupant.seat.F_z"], -75.0 * G_STANDARD, rtol=0, atol=1e-9)
    assert np.max(abs(r["vehicle.seat.a_z"])) < 1e-9
    assert np.max(abs(r["vehicle.body.z"])) < 1e-12


def test_checks_before_running(fmus):
    paths = {"vehicle": fmus["vehicle"], "occupant": fmus["occupant"]}
    with pytest.raises(ValueError, match="has no variable 'seat.a_q'"):
        CoSimulation(paths, 1e-3, connections=[("vehicle.seat.a_q", "occupant.seat.a_z")])
    with pytest.raises(ValueError, match="unknown instance 'car'"):
        CoSimulation(paths, 1e-3, connections=[("car.seat.a_z", "occupant.seat.a_z")])
    with pytest.raises(ValueError, match="unit mismatch.*'m/s2'.*'rad/s2'"):
        CoSimulation(paths, 1e-3, connections=[("vehicle.seat.a_z", "occupant.seat.alpha_x")])
    with pytest.raises(ValueError, match="not an output"):
        CoSimulation(paths, 1e-3, connections=[("vehicle.seat.F_z", "occupant.seat.a_z")])
    with pytest.raises(ValueError, match="fed twice"):
        CoSimulation(paths, 1e-3, connections=[("vehicle.seat.a_z", "occupant.seat.a_z")],
                     auto_connect=True)
    with pytest.raises(ValueError, match="unknown item 'Z'; allowed: A \\(1\\)"):
        CoSimulation(paths, 1e-3, parameters={"vehicle": {"road.class": "Z"}})
    with pytest.raises(ValueError, match="method"):
        CoSimulation(paths, 1e-3, method="newton")
    sim = CoSimulation(paths, 1e-3, auto_connect=["seat.a_z", "seat.F_z"])
    assert sorted(str(c) for c in sim.connections) == [
        "occupant.seat.F_z -> vehicle.seat.F_z", "vehicle.seat.a_z -> occupant.seat.a_z"]
    sim.close()


def test_fmu_error_is_raised_with_its_log(fmus):
    # vehicle.speed max is 70 m/s: the FMU rejects the value and logs why
    with pytest.raises(FmuError) as info:
        simulate_system({"vehicle": fmus["vehicle"]}, 0.01, 1e-3,
                        parameters={"vehicle": {"vehicle.speed": 100.0}}, isolated=True)
    msg = str(info.value)
    assert "instance 'vehicle'" in msg and "FMU log:" in msg
    assert "vehicle.speed" in msg and "outside" in msg


def test_signals_hold_and_linear(fmus):
    t = np.array([0.0, 0.01, 0.02])
    a = np.array([0.0, 1.0, 3.0])
    for interp, expect in (("hold", [0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 3]),
                           ("linear", np.interp(np.arange(11) * 0.002, t, a))):
        with CoSimulation({"occ": fmus["occupant"]}, 0.002,
                          signals={"occ.seat.a_z": Signal(t, a, interp)},
                          record=["occ.seat.F_z"]) as sim:
            r = sim.run(0.02)
        # the FMU responds to the input held over the step: its output at t_k+1 shows the
        # value set at t_k (at t0 the initial value)
        applied = np.concatenate([[expect[0]], np.asarray(expect, float)[:-1]])
        assert np.allclose(r["occ.seat.F_z"], -75.0 * (G_STANDARD + applied), atol=1e-9), interp
