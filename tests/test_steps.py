"""seatmodel.steps: the one rule that splits a span into whole steps and a remainder."""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.interface import OUTPUT_NAMES
from seatmodel.simulator import Simulator, simulate
from seatmodel.steps import whole_steps


@pytest.mark.parametrize("span, step, split", [
    (0.003, 1e-3, (3, True)),
    (1e-3 * (1 + 1e-12), 1e-3, (1, True)),      # within 1e-9 of a step: whole
    (1e-3 * (1 - 1e-12), 1e-3, (1, True)),
    (0.0015, 1e-3, (1, False)),                 # a step and half a step
    (0.0025, 1e-3, (2, False)),                 # rounds to 2 (ties to even), not whole: floor
    (0.0035, 1e-3, (3, False)),                 # rounds to 4, not whole: floor
    (0.003 - 1e-11, 1e-3, (2, False)),          # 1e-8 of a step short: two and a remainder
    (0.003 - 1e-13, 1e-3, (3, True)),
    (1e-10, 1e-3, (0, False)),
    (0.3, 1e-3, (300, True)),                   # 0.3 / 0.001 = 299.99999999999994
    (10.0, 2e-3, (5000, True)),
])
def test_whole_steps(span, step, split):
    assert whole_steps(span, step) == split


def test_advance_by_an_awkward_span_ends_exactly_at_its_time():
    """1.5 physics steps: one step and one half step; the clock lands on the span's end."""
    a, b = Simulator({"contact_model": "MB_shear"}), Simulator({"contact_model": "MB_shear"})
    u = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    a.advance(u, 0.0015)
    b.advance(u, 0.001)
    b.advance(u, 0.0005)
    assert a.data.time == 0.0015
    np.testing.assert_array_equal(a.outputs(), b.outputs())


def test_simulate_of_a_nearly_whole_step_equals_advance_bit_for_bit():
    """A record step 1e-12 off the physics step is whole steps for simulate and for advance
    alike (one core, one rule): the same outputs to the bit."""
    dt = 1e-3 * (1 + 1e-12)
    t = np.arange(51) * dt
    acc = np.zeros((t.size, 6))
    acc[:, 2] = np.sin(2 * np.pi * 4.0 * t)
    got = simulate(t, acc, "MB_shear")
    sim = Simulator({"contact_model": "MB_shear"})
    rows = [sim.outputs()]
    step = float(np.diff(t).mean())  # simulate's communication step
    for k in range(1, t.size):
        sim.advance(acc[k - 1], step)
        rows.append(sim.outputs())
    want = np.array(rows)
    assert np.column_stack([got[n] for n in OUTPUT_NAMES]).tobytes() == want.tobytes()
    assert np.ptp(want[:, OUTPUT_NAMES.index("head.a_z")]) > 0.0
