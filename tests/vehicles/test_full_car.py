"""7-DOF full car: natural frequencies, exact statics with the preload, exact stepping."""

from dataclasses import fields

import numpy as np
import pytest

from seatmodel.interface import G_STANDARD
from seatmodel.vehicles import variables as vtab
from seatmodel.vehicles.full_car import (FullCarModel, FullCarParams, SeatMount,
                                         natural_frequencies, second_order_matrices, state_space,
                                         static_tyre_loads)
from seatmodel.vehicles.road import RoadParams

REST = np.array([0.0, 0.0, -75.0 * G_STANDARD, 0.0, 0.0, 0.0])


def test_natural_frequencies_plausible():
    f = natural_frequencies(FullCarParams())
    # textbook ranges for a passenger car: body 1-1.5 Hz, wheel hop 10-12 Hz
    assert 1.0 < f["heave"] < 1.5
    assert 1.0 < f["pitch"] < 1.5
    assert 1.3 < f["roll"] < 2.0
    hops = [v for k, v in f.items() if k.startswith("wheel")]
    assert len(hops) == 4 and all(10.0 < v < 12.5 for v in hops)
    a, _ = state_space(FullCarParams(), SeatMount())
    lam = np.linalg.eigvals(a)
    assert np.all(lam.real < 0)  # damped, stable
    body = sorted(abs(lam.imag[lam.imag > 0]) / (2 * np.pi))[:3]
    assert all(0.9 < x < 1.8 for x in body)


def test_static_equilibrium_with_resting_occupant_is_exact():
    m = FullCarModel(road=None)
    for _ in range(500):
        m.advance(REST, 0.004)
    assert m.time == pytest.approx(2.0)
    out = m.outputs()
    names = list(m.output_names)
    moving = np.delete(out, [names.index(f"tyre.F_{c}") for c in ("fl", "fr", "rl", "rr")])
    assert np.all(moving == 0.0)


def test_zero_speed_road_is_flat():
    m = FullCarModel(road=RoadParams(road_class="H"), speed_m_s=0.0)
    for _ in range(100):
        m.advance(REST, 0.01)
    assert np.all(m.outputs()[:18] == 0.0)


def test_empty_seat_settles_to_static_deflection_of_the_removed_preload():
    car, seat = FullCarParams(), SeatMount()
    m = FullCarModel(car, seat)
    for _ in range(60):
        m.advance(np.zeros(6), 0.5)  # occupant gone: +75 g relative to the preload
    mm, _, k, e = second_order_matrices(car, seat)
    u = np.zeros(14)
    u[10] = -seat.static_force_z_n
    q = np.linalg.solve(k, e @ u)
    names = list(m.output_names)
    out = m.outputs()
    assert out[names.index("body.z")] == pytest.approx(q[0], rel=1e-6)
    assert out[names.index("body.phi")] == pytest.approx(q[1], rel=1e-6)
    assert out[names.index("body.theta")] == pytest.approx(q[2], rel=1e-6)
    assert q[0] > 0.005  # ~ 1 cm lift: 735 N on ~80 kN/m


def test_any_step_partition_gives_the_same_trajectory():
    # linear + exact discretisation: with a held load and flat road the state at 0.3 s does
    # not depend on how the 0.3 s are cut (1 ms internal steps plus shorter last steps)
    f = np.array([50.0, -20.0, 300.0, 10.0, -15.0, 0.0]) + REST
    ref = FullCarModel()
    for _ in range(300):
        ref.advance(f, 0.001)
    for cuts in ([0.3], [0.00025] * 1200, [0.0007] * 428 + [0.3 - 0.0007 * 428], [0.1234, 0.1766]):
        m = FullCarModel()
        for dt in cuts:
            m.advance(f, dt)
        assert m.time == pytest.approx(0.3, abs=1e-12)
        assert np.allclose(m.outputs(), ref.outputs(), rtol=1e-9, atol=1e-12), cuts


def test_seat_kinematics_and_signs():
    m = FullCarModel()
    names = list(m.output_names)
    # extra downward 500 N at the seat (y > 0 left, x < 0 behind the CG)
    m.advance(REST + np.array([0, 0, -500.0, 0, 0, 0]), 0.001)
    o = dict(zip(names, m.outputs()))
    assert o["seat.a_z"] < 0 and o["body.a_z"] < 0
    assert o["seat.alpha_x"] < 0  # left side pushed down: negative roll
    assert o["seat.alpha_y"] < 0  # load behind the CG: tail down = nose up = negative pitch
    s = m.seat
    assert o["seat.a_z"] == pytest.approx(o["body.a_z"] + s.y_m * o["seat.alpha_x"]
                                          - s.x_m * o["seat.alpha_y"], rel=1e-12)
    assert o["seat.a_x"] == pytest.approx(s.z_m * o["seat.alpha_y"], rel=1e-12)
    assert o["seat.a_y"] == pytest.approx(-s.z_m * o["seat.alpha_x"], rel=1e-12)
    assert o["seat.alpha_z"] == 0.0


def test_static_tyre_loads_carry_everything():
    car, seat = FullCarParams(), SeatMount()
    loads = static_tyre_loads(car, seat)
    total = (car.sprung_mass_kg + 2 * car.unsprung_mass_front_kg + 2 * car.unsprung_mass_rear_kg
             + 75.0) * G_STANDARD
    assert loads.sum() == pytest.approx(total, rel=1e-12)
    assert loads[0] > loads[1]  # driver on the left loads the left wheels more
    m = FullCarModel(road=None)
    m.advance(REST, 0.01)
    assert np.allclose(m.outputs()[18:22], loads)


def test_bad_inputs_and_state_round_trip():
    m = FullCarModel()
    with pytest.raises(ValueError, match="seat.F_y"):
        m.advance(np.array([0, np.nan, 0, 0, 0, 0.0]), 0.001)
    with pytest.raises(ValueError):
        m.advance(REST, 0.0)
    for _ in range(50):
        m.advance(REST, 0.001)
    st = m.get_state()
    for _ in range(50):
        m.advance(REST, 0.001)
    y1 = m.outputs()
    m.set_state(st)
    for _ in range(50):
        m.advance(REST, 0.001)
    assert np.array_equal(m.outputs(), y1)
    m.reset()
    assert m.time == 0.0 and np.all(m.outputs()[:18] == 0.0)


def test_variable_table_covers_every_parameter():
    covered = {f for _, f in vtab._FIELD_OF.values()}
    assert covered == {f.name for f in fields(FullCarParams)} | {f.name for f in fields(SeatMount)}
    names = [v.name for v in vtab.VEHICLE_VARIABLES]
    assert len(set(names)) == len(names)
    for n in ("seat.F_x", "seat.M_z", "seat.a_z", "seat.alpha_z", "road.class", "road.seed",
              "vehicle.speed", "seat.F_static_z"):
        assert n in names
    for v in vtab.VEHICLE_VARIABLES:
        assert v.kind != "Real" or v.unit in vtab.VEHICLE_UNITS
        if v.causality == "parameter":
            assert v.min <= v.start <= v.max, v.name
    m = vtab.make_model({"road.class": 5, "vehicle.speed": 10.0, "seat.pos_y": -0.37})
    assert m.road.params.road_class == "E" and m.speed_m_s == 10.0 and m.seat.y_m == -0.37
    with pytest.raises(ValueError, match="unknown VehicleRide parameter"):
        vtab.make_model({"vehicle.mass": 1.0})
    with pytest.raises(ValueError, match="outside"):
        vtab.make_model({"vehicle.speed": 500.0})
