"""Every failure returns fmi2Error with a message naming the problem; the host goes on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

pytestmark = pytest.mark.integration

ERROR = 3


def expect_error(inst, call, *args, match: str):
    n = len(inst.messages)
    with pytest.raises(FMICallException) as info:
        call(*args)
    assert info.value.status == ERROR
    new = "\n".join(m for s, m in inst.messages[n:] if s == ERROR)
    assert match in new, new


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_rejected(make_instance, value):
    inst = make_instance().init()
    inst.run([0.001] * 3, u=1.0)
    expect_error(inst, inst.fmu.setReal, [inst.vr["seat.a_z"]], [value],
                 match="input 'seat.a_z' set to non-finite value")
    assert inst.get("seat.a_z")[0] == 1.0  # the old value is kept
    inst.fmu.doStep(inst.t, 0.001)          # and the instance still works


def test_parameter_outside_min_max_is_rejected(make_instance):
    inst = make_instance()
    expect_error(inst, inst.fmu.setReal, [inst.vr["mass"]], [1000.0],
                 match="parameter 'mass' = 1000.0 kg is outside [0.1, 200.0]")
    assert inst.get("mass")[0] == 10.0
    expect_error(inst, inst.fmu.setInteger, [inst.vr["substeps"]], [0],
                 match="parameter 'substeps' = 0")
    inst.init(mass=50.0)
    assert inst.get("mass")[0] == 50.0


def test_invalid_enumeration_value_is_rejected(make_instance):
    inst = make_instance()
    expect_error(inst, inst.fmu.setInteger, [inst.vr["damping_law"]], [3],
                 match="invalid value 3 for enumeration parameter 'damping_law' "
                       "(DampingLaw); allowed: 1 viscous, 2 undamped")
    assert inst.fmu.getInteger([inst.vr["damping_law"]]) == [1]


def test_fixed_parameter_cannot_change_after_initialisation(make_instance):
    inst = make_instance().init()
    expect_error(inst, inst.fmu.setReal, [inst.vr["stiffness"]], [10.0],
                 match="can only be set before fmi2ExitInitializationMode")
    assert inst.get("stiffness")[0] == 4000.0


def test_do_step_before_initialisation(make_instance):
    inst = make_instance()
    expect_error(inst, inst.fmu.doStep, 0.0, 0.001,
                 match="call fmi2EnterInitializationMode and fmi2ExitInitializationMode")
    expect_error(inst, inst.fmu.getReal, [inst.vr["mass.a_z"]],
                 match="outputs are computed when the FMU leaves initialization mode")
    inst.init()
    inst.fmu.doStep(0.0, 0.001)


@pytest.mark.parametrize("h", [0.0, -0.001, math.nan, math.inf])
def test_bad_step_size_is_rejected(make_instance, h):
    inst = make_instance().init()
    expect_error(inst, inst.fmu.doStep, 0.0, h,
                 match="communication step size must be finite and > 0")
    inst.fmu.doStep(0.0, 0.001)  # not in the error state: the bad call changed nothing


def test_wrong_communication_point_is_rejected(make_instance):
    inst = make_instance().init()
    inst.run([0.001] * 2)
    expect_error(inst, inst.fmu.doStep, 0.5, 0.001,
                 match="currentCommunicationPoint 0.5 s does not match the FMU time")


def z_unstable(t: float) -> float:
    """Exact z(t) (m) for m = 10 kg, k = 4000 N/m, c = -1000 N.s/m, z(0) = 0.01 m at rest."""
    s1, s2 = 50.0 + math.sqrt(2100.0), 50.0 - math.sqrt(2100.0)  # roots of s2 - 100 s + 400
    a = 0.01 * -s2 / (s1 - s2)
    return a * math.exp(s1 * t) + (0.01 - a) * math.exp(s2 * t)


def test_unstable_model_reports_an_error_not_nan(make_instance):
    inst = make_instance().init(damping=-1000.0)  # self-excited: grows like exp(50 t)
    inst.run([0.001] * 100)
    saved, t_saved = inst.fmu.getFMUstate(), inst.t
    with pytest.raises(FMICallException) as info:
        inst.run([0.001] * 900)
    assert info.value.status == ERROR
    # the failing step is the one in which the exact |z| passes the 1e3 m limit
    assert abs(z_unstable(inst.t)) < 1e3 < abs(z_unstable(inst.t + 0.001))
    assert "SimulationError: oscillator diverged" in inst.text()
    y = inst.get(*inst.OUT)
    assert np.all(np.isfinite(y))  # outputs stay at the last good step
    expect_error(inst, inst.fmu.doStep, inst.t, 0.001, match="in the error state")
    inst.fmu.setFMUstate(saved)  # a saved state brings the instance back
    inst.t = t_saved
    inst.run([0.001] * 5)
