"""SeatedHuman's native step path (fmu_src/native/fmu_kernel.c): set inputs, step and read
outputs in the FMU binary. It must give the numbers of the Python path, hand every
unusual call to Python, and report a model that goes unstable."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from seatmodel.fmu.slave_base import ENV_NATIVE
from seatmodel.interface import INPUT_NAMES, OUTPUT_NAMES, enum_value
from seatmodel.errors import SimulationError
from seatmodel.simulator import Simulator, simulate

from .conftest import ERROR, Logged, _errors

pytestmark = pytest.mark.integration

H = 0.001
ON = "native step path on"


def _init(run: Logged, contact_model: str = "MB_shear") -> None:
    run.fmu.setDebugLogging(True, [])
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    run.fmu.setInteger([run.vr["contact_model"]],
                       [enum_value("ContactModel", contact_model)])
    run.fmu.exitInitializationMode()


def _inputs(k: int) -> list[float]:
    """Seat input during step k: x, y, z sines of different frequencies, a small pitch."""
    t = k * H
    return [1.2 * math.sin(2 * math.pi * 3.1 * t), 0.6 * math.sin(2 * math.pi * 5.3 * t),
            1.5 * math.sin(2 * math.pi * 7.0 * t), 0.0, 0.3 * math.sin(2 * math.pi * 1.7 * t),
            0.0]


def _run(run: Logged, steps: list[float]) -> np.ndarray:
    """Outputs after each step of ``steps`` (s), inputs set before each step."""
    ins = [run.vr[n] for n in INPUT_NAMES]
    outs = [run.vr[n] for n in OUTPUT_NAMES]
    t, rows = 0.0, []
    for k, h in enumerate(steps):
        run.fmu.setReal(ins, _inputs(k))
        run.fmu.doStep(t, h)
        t += h
        rows.append(run.fmu.getReal(outs))
    return np.array(rows)


# 1 ms steps (native) mixed with 0.5 ms and 1.5 ms steps (Python: not whole physics steps)
STEPS = [H] * 150 + [0.0005, 0.0015] * 20 + [H] * 150


def test_native_path_gives_the_python_paths_numbers(human_dir, monkeypatch):
    native = Logged(human_dir, "native")
    _init(native)
    assert any(ON in m for _, m in native.messages), native.messages
    y_native = _run(native, STEPS)
    native.free()

    monkeypatch.setenv(ENV_NATIVE, "0")
    python = Logged(human_dir, "python")
    _init(python)
    assert not any(ON in m for _, m in python.messages)
    y_python = _run(python, STEPS)
    python.free()

    # the same MuJoCo calls; only the force sums are written differently (1 ulp)
    np.testing.assert_allclose(y_native, y_python, rtol=1e-12, atol=1e-12)
    sim = Simulator({"contact_model": "MB_shear"})
    rows = []
    for k, h in enumerate(STEPS):
        sim.advance(np.array(_inputs(k)), h)
        rows.append(sim.outputs())
    np.testing.assert_allclose(y_native, np.array(rows), rtol=1e-12, atol=1e-12)
    assert np.ptp(y_native[:, OUTPUT_NAMES.index("head.a_z")]) > 0.5  # the input moved it


def test_inputs_written_natively_are_what_the_slave_sees(human_dir):
    run = Logged(human_dir, "inputs")
    _init(run)
    ins = [run.vr[n] for n in INPUT_NAMES]
    run.fmu.setReal(ins, [0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    # a mixed read (input + parameter) goes through Python, which holds the same values
    mass = run.vr["body.mass"]
    assert run.fmu.getReal(ins + [mass])[:6] == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    state = run.fmu.getFMUstate()
    run.fmu.setReal(ins, [0.0] * 6)
    run.fmu.setFMUstate(state)
    assert run.fmu.getReal(ins) == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    run.free()


@pytest.mark.parametrize("value", [1000.5, -2e3, math.nan, math.inf])
def test_out_of_range_input_is_rejected_and_the_old_value_kept(human_dir, value):
    run = Logged(human_dir, "range")
    _init(run)
    vr = run.vr["seat.a_z"]
    run.fmu.setReal([vr], [1000.0])  # the limit itself is accepted
    match = "non-finite value" if not math.isfinite(value) else "is outside [-1000.0, 1000.0]"
    run.expect_error(run.fmu.setReal, [vr], [value], match=match)
    assert run.fmu.getReal([vr]) == [1000.0]
    run.free()


def test_native_step_that_goes_unstable_is_reported(human_dir):
    run = Logged(human_dir, "unstable")
    _init(run)
    ins = [run.vr[n] for n in INPUT_NAMES]
    outs = [run.vr[n] for n in OUTPUT_NAMES]
    run.fmu.doStep(0.0, H)
    good = run.fmu.getFMUstate()
    # the largest accepted pitch acceleration, held: the model breaks within 0.5 s, at
    # the same step as simulate's
    run.fmu.setReal(ins, [0.0, 0.0, 0.0, 0.0, 1000.0, 0.0])
    n = len(run.messages)
    t = H
    with pytest.raises(FMICallException) as info:
        for _ in range(500):
            run.fmu.doStep(t, H)
            t += H
    assert info.value.status == ERROR
    time = np.arange(502) * H
    acc = np.zeros((502, 6))
    acc[1:, 4] = 1000.0
    with pytest.raises(SimulationError) as whole:
        simulate(time, acc, "MB_shear")
    assert str(whole.value) in _errors(run.messages, n)
    assert not any(ON in m for _, m in run.messages[n:])  # it was the native step
    run.expect_error(run.fmu.doStep, t + H, H, match="in the error state")
    run.fmu.setFMUstate(good)  # back to the good state: the native path resumes
    assert any(ON in m for _, m in run.messages[n:])
    run.fmu.setReal(ins, [0.0] * 6)
    run.fmu.doStep(H, H)
    assert np.all(np.isfinite(run.fmu.getReal(outs)))
    run.free()
