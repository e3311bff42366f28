"""Capabilities declared in the modelDescription, exercised through fmpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

pytestmark = pytest.mark.integration

M, K, C, Z0 = 10.0, 4000.0, 40.0, 0.01  # the toy's defaults (kg, N/m, N.s/m, m)


def free_response(t):
    """Exact z(t) (m) of the damped oscillator released from z0 at rest."""
    w = math.sqrt(K / M)
    zeta = C / (2.0 * math.sqrt(K * M))
    wd = w * math.sqrt(1.0 - zeta ** 2)
    t = np.asarray(t, dtype=float)
    return np.exp(-zeta * w * t) * Z0 * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))


def test_fixed_steps_follow_the_exact_solution(make_instance):
    inst = make_instance().init()
    y = inst.run([0.001] * 500)
    t = 0.001 * np.arange(1, 501)
    # exact ZOH discretisation: only rounding (1e-16 relative per step) accumulates;
    # 1e-12 m is 1e-10 of z0 and 1000 times the expected error
    np.testing.assert_allclose(y[:, 2], free_response(t), rtol=0, atol=1e-12)
    assert np.ptp(y[:, 2]) > 0.01  # the response really oscillates


def test_variable_step_sizes_advance_by_exactly_dt(make_instance):
    inst = make_instance().init()
    rng = np.random.default_rng(1)
    steps = [0.0005, 0.0045] * 20 + list(rng.uniform(1e-4, 3e-3, 60)) + [1e-7, 0.0123]
    y = inst.run(steps)
    t = np.cumsum(steps)
    np.testing.assert_allclose(y[:, 2], free_response(t), rtol=0, atol=1e-12)
    # the FMU's time matches the host's float sum: one more step at t = sum is accepted
    inst.run([0.001])


def test_fmpy_simulate_with_input_events_and_odd_stop_time(toy_fmu, toy):
    inp = np.array([(0.0, 0.0), (0.0105, 0.0), (0.0105, 2.0), (1.0, 2.0)],
                   dtype=[("time", float), ("seat.a_z", float)])
    res = simulate_fmu(str(toy_fmu), stop_time=0.0237, step_size=0.002, input=inp,
                       output=["mass.d_z"])
    # reference: the model itself, stepped exactly at the input event and the stop time
    model = toy.make_model({v.name: v.start for v in toy.TOY_VARIABLES
                            if v.causality == "parameter"}, "")
    model.advance(np.array([0.0]), 0.0105)
    model.advance(np.array([2.0]), 0.0237 - 0.0105)
    assert res["time"][-1] == pytest.approx(0.0237, abs=1e-12)
    assert res["mass.d_z"][-1] == pytest.approx(model.outputs()[2], abs=1e-12)


def test_get_set_fmu_state_is_bit_exact(make_instance):
    inst = make_instance().init()
    inst.run([0.001] * 100, u=1.5)
    state = inst.fmu.getFMUstate()
    t_saved = inst.t
    first = inst.run([0.001] * 50, u=-0.7)
    inst.fmu.setFMUstate(state)
    inst.t = t_saved
    second = inst.run([0.001] * 50, u=-0.7)
    assert np.ptp(first[:, 0]) > 0.1
    assert np.array_equal(first, second)
    inst.fmu.freeFMUstate(state)


def test_serialized_state_restores_bit_exact_in_another_instance(make_instance):
    a = make_instance("a").init()
    a.run([0.001] * 80, u=1.0)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    assert isinstance(blob, bytes) and blob.startswith(b"SMFMUST1")
    expected = a.run([0.001] * 40, u=0.3)
    # b has different parameters: the state brings the model's own parameters back
    b = make_instance("b").init(mass=20.0, stiffness=100.0)
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    b.t = 0.08
    got = b.run([0.001] * 40, u=0.3)
    assert np.array_equal(expected, got)
    assert b.get("mass")[0] == 10.0


def test_reset_then_rerun_is_bit_exact(make_instance):
    inst = make_instance().init(mass=20.0)
    first = inst.run([0.001] * 200, u=0.5)
    inst.fmu.reset()
    assert inst.get("mass")[0] == 10.0  # fmi2Reset restores the start values
    inst.init(mass=20.0)
    second = inst.run([0.001] * 200, u=0.5)
    assert np.array_equal(first, second)


def test_instances_are_independent(make_instance):
    solo_a = make_instance("solo_a").init().run([0.001] * 100, u=1.0)
    solo_b = make_instance("solo_b").init(mass=20.0).run([0.001] * 100, u=-1.0)
    a = make_instance("a").init()
    b = make_instance("b").init(mass=20.0)
    rows_a, rows_b = [], []
    for _ in range(100):
        rows_a.append(a.run([0.001], u=1.0)[0])
        rows_b.append(b.run([0.001], u=-1.0)[0])
    assert np.array_equal(np.array(rows_a), solo_a)
    assert np.array_equal(np.array(rows_b), solo_b)
    assert not np.allclose(solo_a, solo_b)


def test_two_builds_of_the_same_model_do_not_collide(make_instance, toy_dir, tmp_path):
    from fmpy import extract

    from .conftest import SLAVE_SCRIPT, build_toy

    variant = tmp_path / "src" / "ToyOscillator.py"
    variant.parent.mkdir()
    text = SLAVE_SCRIPT.read_text()
    assert "OUTPUT_OFFSET = 0.0" in text
    variant.write_text(text.replace("OUTPUT_OFFSET = 0.0", "OUTPUT_OFFSET = 1.0"))
    other_dir = extract(str(build_toy(tmp_path / "out", variant)), str(tmp_path / "unz"))
    a = make_instance("orig").init()
    b = make_instance("variant", unzip_dir=other_dir).init()
    ya, yb = a.run([0.001] * 20), b.run([0.001] * 20)
    np.testing.assert_allclose(yb[:, 0] - ya[:, 0], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(yb[:, 1:], ya[:, 1:])
    assert (toy_dir / "resources" / "slavemodule.txt").read_text() != \
        (tmp_path / "unz" / "resources" / "slavemodule.txt").read_text()
