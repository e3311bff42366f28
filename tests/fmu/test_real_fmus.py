"""The real FMUs (native SeatedHuman, native VehicleRide): several instances
in one process, repeated instantiation, reset/state bit-exactness, native hosts, errors.

The FMUs are built once per session with ``python build_fmu.py --out <tmp>``.
"""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from .conftest import Logged, clean_env
from .fmu_runs import H, Run, run_together

pytestmark = pytest.mark.integration

ERROR = 3
RUNS_SCRIPT = Path(__file__).with_name("fmu_runs.py")


def fresh_process_run(unzip_dir: Path, model: str, cm: int | None, n: int, out: Path):
    """Outputs (n, outputs) of a single instance in a new Python process."""
    res = subprocess.run([sys.executable, str(RUNS_SCRIPT), str(unzip_dir), model, str(out),
                          str(n), "-" if cm is None else str(cm)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    return np.load(out)[0]


# ------------------------------------------------------------------ several instances
def test_four_instances_equal_separate_runs(human_dir, tmp_path):
    n = 200
    together = run_together(human_dir, "SeatedHuman", [1, 2, 3, 2], n)
    assert together.shape == (4, n, 72)
    assert np.all(np.isfinite(together))
    # the same contact model in two live instances: bit-identical
    assert np.array_equal(together[1], together[3])
    # each equals a single-instance run in a fresh process; same code and inputs, so
    # bit-identical is expected and 1e-12 (of outputs of order 0.01..1000) only absorbs
    # nothing but rounding-order accidents
    for i, cm in enumerate([1, 2, 3]):
        solo = fresh_process_run(human_dir, "SeatedHuman", cm, n, tmp_path / f"cm{cm}.npy")
        np.testing.assert_allclose(together[i], solo, rtol=0, atol=1e-12)
    # the contact models really differ (else "independent" would prove nothing)
    for a, b in ((0, 1), (1, 2), (0, 2)):
        assert np.max(np.abs(together[a] - together[b])) > 1e-6
    # and the input moved the body
    assert np.ptp(together[1][:, 0]) > 1e-3


def test_two_different_fmus_in_one_process_do_not_collide(human_dir, vehicle_dir):
    n = 50
    solo_vehicle = run_together(vehicle_dir, "VehicleRide", [None], n)[0]
    solo_human = run_together(human_dir, "SeatedHuman", [2], n)[0]
    human, vehicle = Run(human_dir, "SeatedHuman", "h", 2), Run(vehicle_dir, "VehicleRide", "v")
    rows_h, rows_v = [], []
    for _ in range(n):
        rows_v.append(vehicle.step())
        rows_h.append(human.step())
    human.free()
    vehicle.free()
    assert np.array_equal(np.array(rows_h), solo_human)
    assert np.array_equal(np.array(rows_v), solo_vehicle)
    assert np.ptp(solo_vehicle[:, 0]) > 0


def test_fmpy_runs_in_one_process_use_each_fmus_own_files(built, tmp_path):
    """fmpy deletes each extraction after simulate_fmu; later runs in the process must still
    get the calibrated model (not silently the starting values) and their submodules."""
    from seatmodel.interface import OUTPUT_NAMES
    from seatmodel.simulator import simulate

    out = tmp_path / "twice.npy"
    res = subprocess.run([sys.executable, str(Path(__file__).with_name("simulate_twice.py")),
                          str(built / "SeatedHuman.fmu"), str(built / "VehicleRide.fmu"),
                          str(out)], capture_output=True, text=True, timeout=600,
                         cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    first, second = np.load(out)
    t = np.arange(0, 1.0005, 0.001)
    acc = np.zeros((t.size, 6))
    acc[:, 2] = np.sin(2 * np.pi * 4.0 * t)
    ref = simulate(t, acc, "MB_shear")["head.a_z"]  # this process: the repository's package
    assert "head.a_z" in OUTPUT_NAMES
    np.testing.assert_array_equal(first, second)
    np.testing.assert_allclose(first, ref[:first.size], rtol=0, atol=1e-9)
    # VehicleRide twice with other parameters: the second run, after the first extraction
    # was deleted, equals a run of its own in this process
    from fmpy import simulate_fmu

    rides = np.load(str(out) + ".vehicle.npy")
    alone = simulate_fmu(str(built / "VehicleRide.fmu"), stop_time=0.2, step_size=0.001,
                         output=["seat.a_z"], start_values={"road.class": 5})["seat.a_z"]
    # bit for bit: the native VehicleRide is the same C code in both processes; another
    # model or stale files differ by far more (the two road classes: > 1e-3)
    np.testing.assert_array_equal(rides[1], alone)
    assert np.max(np.abs(rides[0] - rides[1])) > 1e-3


def test_twenty_sequential_instances(human_dir, vehicle_dir):
    """Each FMU instantiated, stepped and freed 20 times: the same numbers every time
    (SeatedHuman's memory: test_native_fmu)."""
    for model, unzip_dir in (("SeatedHuman", human_dir), ("VehicleRide", vehicle_dir)):
        first = None
        for cycle in range(20):
            run = Run(unzip_dir, model, f"cycle{cycle}")
            rows = np.array([run.step() for _ in range(5)])
            run.free()
            if first is None:
                first = rows
            assert np.array_equal(rows, first), (model, cycle)
        assert np.ptp(first[:, 0]) > 0


# ------------------------------------------------------------------ reset and FMU state
def test_reset_then_rerun_is_bit_identical(human_dir):
    run = Run(human_dir, "SeatedHuman", "reset", 1)
    first = np.array([run.step() for _ in range(30)])
    run.fmu.reset()
    assert run.fmu.getInteger([run.vr["contact_model"]]) == [2]  # start value again
    run.init(1)
    second = np.array([run.step() for _ in range(30)])
    run.free()
    assert np.array_equal(first, second)
    assert np.ptp(first[:, 0]) > 0


def test_get_set_and_serialized_state_are_bit_identical(human_dir):
    a = Run(human_dir, "SeatedHuman", "a", 2)
    for _ in range(20):
        a.step()
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    assert blob.startswith(b"SMFMUST1")
    k_saved = a.k
    expected = np.array([a.step() for _ in range(15)])
    a.fmu.setFMUstate(state)
    a.k = k_saved
    again = np.array([a.step() for _ in range(15)])
    assert np.array_equal(expected, again)
    a.fmu.freeFMUstate(state)
    # a second instance with another contact model takes the serialized state
    b = Run(human_dir, "SeatedHuman", "b", 1)
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    b.fmu.freeFMUstate(restored)
    b.k = k_saved
    got = np.array([b.step() for _ in range(15)])
    assert np.array_equal(expected, got)
    assert b.fmu.getInteger([b.vr["contact_model"]]) == [2]
    a.free()
    b.free()


# ------------------------------------------------------------------ native hosts
SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<ecos:Scenario xmlns:ecos="http://github.com/Ecos-platform/libecos/resources/schema/Scenario">
  <ecos:action t="{t}">
    <ecos:variable id="instance::seat.a_x"><ecos:real value="{u}"/></ecos:variable>
  </ecos:action>
</ecos:Scenario>
"""
N_HOST, T_SWITCH, U = 100, 0.02, 2.0  # steps of H (0.1 s), input step time (s), m/s2


def fmpy_step_reference(unzip_dir: Path, u: float = U) -> tuple[list[str], np.ndarray]:
    """Output names and rows (t, outputs...) after init and each step of a step input."""
    run = Run(unzip_dir, "SeatedHuman", "ref")
    names = [v.name for v in run.md.modelVariables if v.causality == "output"]
    rows = [np.r_[0.0, run.fmu.getReal(run.outs)]]
    for k in range(N_HOST):
        x = u if k * H >= T_SWITCH - 1e-12 else 0.0
        run.fmu.setReal([run.vr["seat.a_x"]], [x])
        run.fmu.doStep(k * H, H)
        rows.append(np.r_[(k + 1) * H, run.fmu.getReal(run.outs)])
    run.free()
    return names, np.array(rows)


def test_ecos_runs_seated_human_like_fmpy(ecos_exe, built, human_dir, tmp_path):
    (tmp_path / "scenario.xml").write_text(SCENARIO.format(t=T_SWITCH, u=U))
    res = subprocess.run([str(ecos_exe), "simulate", "--path", str(built / "SeatedHuman.fmu"),
                          "--stopTime", str(N_HOST * H), "--stepSize", str(H),
                          "--scenarioConfig", str(tmp_path / "scenario.xml"), "-l", "warn"],
                         cwd=tmp_path, env=clean_env(), capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, (res.returncode, res.stdout[-3000:], res.stderr[-3000:])
    with open(tmp_path / "SeatedHuman.csv") as f:
        rows = list(csv.reader(f, skipinitialspace=True))
    head, data = rows[0], rows[1:]
    names, ref = fmpy_step_reference(human_dir)
    assert len(data) >= N_HOST - 1
    assert any(float(r[head.index("instance::seat.a_x[REAL]")]) == U for r in data)
    moved = 0
    for r in data:
        k = int(r[0])
        for j, name in enumerate(names):
            # ecos prints "{:f}" (6 decimals): the same double gives the same text
            assert r[head.index(f"instance::{name}[REAL]")] == f"{ref[k, j + 1]:f}", (k, name)
        moved += r[head.index("instance::pelvis.a_x[REAL]")] != f"{ref[0, 1]:f}"
    assert moved > 10  # the comparison covers a moving response, not only the rest state


def test_c_host_runs_two_seated_humans_at_once(c_host, human_dir):
    from fmpy import read_model_description

    md = read_model_description(str(human_dir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    picks = ["pelvis.a_x", "head.a_x", "seat.F_z"]
    res = subprocess.run([str(c_host), "-i", "2", str(human_dir), "SeatedHuman", str(N_HOST),
                          str(H), str(vr["seat.a_x"]), str(U), str(T_SWITCH),
                          *[str(vr[p]) for p in picks]],
                         env=clean_env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, (res.stdout[-3000:], res.stderr[-3000:])
    lines = res.stdout.splitlines()
    inst0 = np.array([[float(x) for x in ln.split()] for ln in lines
                      if ln[:1].isdigit()])
    inst1 = np.array([[float(x) for x in ln.split()[1:]] for ln in lines
                      if ln.startswith("I1 ")])
    names, ref1 = fmpy_step_reference(human_dir, U)
    _, ref2 = fmpy_step_reference(human_dir, 2 * U)  # instance 1 gets twice the input
    cols = [1 + names.index(p) for p in picks]
    assert inst0.shape == inst1.shape == (N_HOST + 1, 1 + len(picks))
    # same code, same doubles: identical up to 1e-12 (outputs of order 0.1..1000)
    np.testing.assert_allclose(inst0[:, 1:], ref1[:, cols], rtol=0, atol=1e-12)
    np.testing.assert_allclose(inst1[:, 1:], ref2[:, cols], rtol=0, atol=1e-12)
    assert np.max(np.abs(inst1[:, 1] - inst0[:, 1])) > 1e-3  # they really differ


# ------------------------------------------------------------------ errors
def test_seated_human_error_paths_give_fmi2error_and_a_message(human_dir):
    run = Logged(human_dir, "errors")
    run.expect_error(run.fmu.doStep, 0.0, H,
                     match="call fmi2EnterInitializationMode and fmi2ExitInitializationMode")
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    run.expect_error(run.fmu.setInteger, [run.vr["contact_model"]], [4],
                     match="invalid value 4 for enumeration parameter 'contact_model'")
    p = next(v for v in run.md.modelVariables
             if v.causality == "parameter" and v.type == "Real" and v.max is not None)
    run.expect_error(run.fmu.setReal, [p.valueReference], [float(p.max) * 10 + 1],
                     match=f"parameter '{p.name}' = ")
    run.fmu.exitInitializationMode()
    run.step()
    run.expect_error(run.fmu.setReal, [run.vr["seat.a_x"]], [math.nan],
                     match="input 'seat.a_x' set to non-finite value nan")
    run.step()  # the instance goes on
    assert np.all(np.isfinite(run.fmu.getReal(run.outs)))
    # unsupported functions: fmi2Error (or fmi2Discard for status queries) with a message
    with pytest.raises(FMICallException) as info:
        run.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime
    assert info.value.status == 2
    assert "fmi2GetRealStatus is not supported" in run.messages[-1][1]
    run.free()


def test_vehicle_outputs_declare_no_dependencies_and_no_input_moves_one(vehicle_dir):
    """VehicleRide has no direct feedthrough either: declared in <ModelStructure>, and held:
    the occupant's seat load set between steps changes no output until the next
    fmi2DoStep."""
    import xml.etree.ElementTree as ET

    root = ET.parse(vehicle_dir / "modelDescription.xml").getroot()
    unknowns = root.findall("ModelStructure/Outputs/Unknown")
    assert unknowns and all(u.get("dependencies") == "" for u in unknowns)
    assert all(u.get("dependencies") == ""
               for u in root.findall("ModelStructure/InitialUnknowns/Unknown"))
    run = Run(vehicle_dir, "VehicleRide", "feedthrough")
    loads = [run.vr[n] for n in ("seat.F_x", "seat.F_y", "seat.F_z", "seat.M_x", "seat.M_y",
                                 "seat.M_z")]
    t = 0.0
    for _ in range(20):
        run.fmu.doStep(t, H)
        t += H
    before = run.fmu.getReal(run.outs)
    run.fmu.setReal(loads, [500.0, 300.0, -2000.0, 50.0, 80.0, 20.0])
    assert run.fmu.getReal(run.outs) == before
    run.fmu.doStep(t, H)
    assert run.fmu.getReal(run.outs) != before
    run.free()
