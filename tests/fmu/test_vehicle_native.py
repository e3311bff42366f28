"""The native VehicleRide FMU (plain C, fmu_src/vehicle_ride/vehicle_ride.c) against the Python
model it replaces (seatmodel.vehicles): numpy's default_rng, the road, the matrix exponential,
the outputs of whole rides, the error statuses, FMU states, and a run with no Python at all."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from seatmodel.vehicles.full_car import INPUT_NAMES, OUTPUT_NAMES, FullCarModel
from seatmodel.vehicles.road import RoadParams, RoadProfile
from seatmodel.vehicles.variables import VEHICLE_VARIABLES, make_model

from .conftest import Instance, sandbox_rows

ERROR = 3
F_STATIC = np.array([0.0, 0.0, -75.0 * 9.80665, 0.0, 0.0, 0.0])
D = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def vehicle_native(tmp_path_factory) -> Path:
    """The unzipped native VehicleRide.fmu (linux64, and win64 with mingw-w64)."""
    pytest.importorskip("fmpy")
    if shutil.which("gcc") is None:
        pytest.skip("gcc not available")
    from fmpy import extract

    from seatmodel.fmu.vehicle_ride import build_vehicle_ride

    fmu = build_vehicle_ride(tmp_path_factory.mktemp("vehicle_native"))
    return Path(extract(str(fmu), str(tmp_path_factory.mktemp("vehicle_unzipped"))))


@pytest.fixture(scope="module")
def lib(vehicle_native) -> ctypes.CDLL:
    """The library itself, for its test exports (seatmodel_rng_uniform, ...)."""
    so = ctypes.CDLL(str(vehicle_native / "binaries" / "linux64" / "VehicleRide.so"))
    so.seatmodel_rng_uniform.argtypes = [ctypes.c_uint32, ctypes.c_double, ctypes.c_double,
                                         ctypes.c_size_t, D]
    so.seatmodel_road_tracks.argtypes = [ctypes.c_int, ctypes.c_uint32, ctypes.c_double,
                                         ctypes.c_double, D, D]
    so.seatmodel_expm.argtypes = [D, D, ctypes.c_int]
    return so


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(D)


# ------------------------------------------------------------------ numerics
@pytest.mark.parametrize("seeds", [range(0, 300), [2 ** 31 - 1, 2 ** 31 - 2, 123456789,
                                                   2 ** 16, 2 ** 24 + 3, 4294967295]])
def test_rng_uniform_is_numpys_default_rng_bit_for_bit(lib, seeds):
    for seed in seeds:
        out = np.empty(2 * (2 ** 16 + 1) if seed in (0, 2 ** 31 - 1) else 257)
        assert lib.seatmodel_rng_uniform(seed, 0.0, 2.0 * np.pi, out.size, _ptr(out)) == 0
        want = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, out.size)
        np.testing.assert_array_equal(out, want, err_msg=f"seed {seed}")


@pytest.mark.parametrize("road_class, seed, track, decay", [
    (3, 0, 1.54, 2.0), (1, 1, 1.54, 2.0), (5, 12345, 1.6, 0.5), (8, 2 ** 31 - 1, 1.2, 0.0),
    (4, 99, 0.3, 100.0)])
def test_road_tracks_are_road_profiles(lib, road_class, seed, track, decay):
    n = RoadParams().n_samples
    left, right = np.empty(n), np.empty(n)
    assert lib.seatmodel_road_tracks(road_class, seed, track, decay, _ptr(left),
                                     _ptr(right)) == 0
    ref = RoadProfile(RoadParams(road_class=road_class, seed=seed, track_m=track,
                                 coherence_decay=decay))
    for got, want in ((left, ref.left), (right, ref.right)):
        assert np.max(np.abs(got - want)) <= 1e-13 * np.max(np.abs(want))
        assert np.corrcoef(got, want)[0, 1] > 1 - 1e-12  # the same road, not just as rough


def _aug(h: float) -> np.ndarray:
    m = FullCarModel()
    aug = np.zeros((42, 42))
    aug[:14, :14], aug[:14, 14:28], aug[14:28, 28:] = m._a, m._b, np.eye(14)
    return aug * h


@pytest.mark.parametrize("which", ["h=1e-5", "h=1e-3", "h=3.7e-4", "h=1e-2", "random small",
                                   "random large"])
def test_expm_is_scipys(lib, which):
    rng = np.random.default_rng(5)
    a = {"random small": rng.normal(size=(9, 9)) * 0.01,
         "random large": rng.normal(size=(12, 12)) * 4.0}.get(which)
    if a is None:
        a = _aug(float(which[2:]))
    a = np.ascontiguousarray(a)
    e = np.empty_like(a)
    assert lib.seatmodel_expm(_ptr(a), _ptr(e), a.shape[0]) == 0
    want = scipy.linalg.expm(a)
    assert np.max(np.abs(e - want)) <= 5e-14 * np.max(np.abs(want))


# ------------------------------------------------------------------ whole rides
def _reference(params: dict, steps, inputs) -> np.ndarray:
    model = make_model(params)
    rows = [model.outputs()]
    for h, u in zip(steps, inputs):
        model.advance(u, h)
        rows.append(model.outputs())
    return np.array(rows)


def _native(unzip_dir: Path, params: dict, steps, inputs) -> np.ndarray:
    inst = Instance(unzip_dir, "ride").init(**params)
    vr_in = [inst.vr[n] for n in INPUT_NAMES]
    rows = [inst.get(*OUTPUT_NAMES)]
    t = 0.0
    for h, u in zip(steps, inputs):
        inst.fmu.setReal(vr_in, list(u))
        inst.fmu.doStep(t, h)
        t += h
        rows.append(inst.get(*OUTPUT_NAMES))
    inst.free()
    return np.array(rows)


RIDES = {
    "default, 1 ms steps": ({}, [0.001] * 4000),
    "class E, awkward steps (shorter last steps, steps below solver.dt)": (
        {"road.class": 5, "road.seed": 12345, "vehicle.speed": 30.0},
        [float(x) for x in np.random.default_rng(3).choice(
            [0.001, 0.0025, 0.0007, 0.01, 0.00333, 1e-4], 1500)]),
    "class H, 0.5 ms internal step, moved seat, other car": (
        {"road.class": 8, "road.seed": 2 ** 31 - 1, "road.coherence_decay": 0.3,
         "solver.dt": 0.0005, "seat.pos_x": 1.0, "seat.pos_y": -0.4, "seat.pos_z": 0.1,
         "seat.F_static_z": -900.0, "vehicle.c_susp_front": 3000.0, "vehicle.I_pitch": 2500.0,
         "vehicle.k_tyre_rear": 250000.0, "vehicle.track_rear": 1.6, "vehicle.a": 1.4},
        [0.002] * 1500),
    "empty seat, slow": ({"seat.F_static_z": 0.0, "vehicle.speed": 2.0, "road.seed": 7},
                         [0.004] * 600),
}


@pytest.mark.parametrize("ride", list(RIDES))
def test_outputs_equal_the_python_model(vehicle_native, ride):
    params, steps = RIDES[ride]
    rng = np.random.default_rng(len(ride))
    f_static = F_STATIC.copy()
    f_static[2] = params.get("seat.F_static_z", F_STATIC[2])
    inputs = f_static + rng.normal(size=(len(steps), 6)) * [50, 50, 300, 20, 20, 5]
    want = _reference(params, steps, inputs)
    got = _native(vehicle_native, params, steps, inputs)
    scale = np.max(np.abs(want), axis=0)
    moving = scale > 0
    rel = np.max(np.abs(got - want), axis=0)[moving] / scale[moving]
    assert rel.max() <= 1e-9, dict(zip(np.array(OUTPUT_NAMES)[moving], rel))
    np.testing.assert_array_equal(got[:, ~moving], 0.0)  # seat.alpha_z: exactly zero
    assert np.ptp(got[:, OUTPUT_NAMES.index("seat.a_z")]) > 0.1  # the road shakes the seat


def test_at_t0_every_motion_is_zero_and_the_tyres_carry_the_static_loads(vehicle_native):
    got = _native(vehicle_native, {}, [0.001] * 50, np.tile(F_STATIC, (50, 1)))
    motion = [i for i, n in enumerate(OUTPUT_NAMES) if not n.startswith("tyre.")]
    assert np.max(np.abs(got[0, motion])) == 0.0
    tyre = [OUTPUT_NAMES.index(f"tyre.F_{c}") for c in ("fl", "fr", "rl", "rr")]
    np.testing.assert_allclose(got[0, tyre], FullCarModel().outputs()[tyre], rtol=1e-12)


def test_state_set_back_continues_bit_for_bit(vehicle_native):
    inst = Instance(vehicle_native, "state").init(**{"road.class": 6})
    vz = inst.vr["seat.F_z"]

    def run(t0: float, n: int) -> np.ndarray:
        rows = []
        for k in range(n):
            inst.fmu.setReal([vz], [-700.0 + 50.0 * np.sin(k)])
            inst.fmu.doStep(t0 + k * 0.0013, 0.0013)
            rows.append(inst.get(*OUTPUT_NAMES))
        return np.array(rows)

    run(0.0, 300)
    state = inst.fmu.getFMUstate()
    blob = inst.fmu.serializeFMUstate(state)
    first = run(300 * 0.0013, 200)
    inst.fmu.setFMUstate(state)
    again = run(300 * 0.0013, 200)
    inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
    third = run(300 * 0.0013, 200)
    inst.fmu.freeFMUstate(state)
    inst.free()
    np.testing.assert_array_equal(again, first)
    np.testing.assert_array_equal(third, first)


# ------------------------------------------------------------------ errors
def _expect_error(inst: Instance, call, *args, match: str) -> None:
    from fmpy.fmi1 import FMICallException

    n = len(inst.messages)
    with pytest.raises(FMICallException) as info:
        call(*args)
    assert info.value.status == ERROR
    errors = "\n".join(m for s, m in inst.messages[n:] if s == ERROR)
    assert match in errors, errors


def test_bad_values_and_calls_are_errors_with_a_message(vehicle_native):
    inst = Instance(vehicle_native, "bad")
    var = {v.name: v for v in VEHICLE_VARIABLES}
    _expect_error(inst, inst.fmu.doStep, 0.0, 0.001, match="fmi2DoStep called in mode")
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    speed = inst.vr["vehicle.speed"]
    _expect_error(inst, inst.fmu.setReal, [speed], [71.0], match="vehicle.speed")
    _expect_error(inst, inst.fmu.setReal, [speed], [float("nan")], match="vehicle.speed")
    _expect_error(inst, inst.fmu.setReal, [inst.vr["solver.dt"]], [0.02], match="solver.dt")
    _expect_error(inst, inst.fmu.setInteger, [inst.vr["road.class"]], [9], match="RoadClass")
    _expect_error(inst, inst.fmu.setInteger, [inst.vr["road.seed"]], [-1], match="road.seed")
    _expect_error(inst, inst.fmu.getReal, [len(VEHICLE_VARIABLES) + 5], match="value reference")
    assert inst.fmu.getReal([speed]) == [var["vehicle.speed"].start]  # old value kept
    inst.fmu.exitInitializationMode()
    fz = inst.vr["seat.F_z"]
    _expect_error(inst, inst.fmu.setReal, [fz], [float("nan")], match="seat.F_z")
    _expect_error(inst, inst.fmu.setReal, [inst.vr["seat.a_z"]], [1.0], match="cannot set output")
    _expect_error(inst, inst.fmu.setReal, [speed], [10.0], match="vehicle.speed")  # fixed
    _expect_error(inst, inst.fmu.doStep, 0.5, 0.001, match="does not match the FMU time")
    _expect_error(inst, inst.fmu.doStep, 0.0, -0.001, match="step size must be finite and > 0")
    _expect_error(inst, inst.fmu.doStep, 0.0, float("nan"), match="step size")
    inst.fmu.doStep(0.0, 0.001)  # still usable
    inst.fmu.setReal([fz], [-900.0])
    inst.fmu.doStep(0.001, 0.01)
    assert inst.get("seat.a_z")[0] != 0.0
    inst.fmu.reset()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.fmu.exitInitializationMode()
    inst.fmu.doStep(0.0, 0.001)  # fmi2Reset: the start values again, seat.F_z = -75 g
    want = _reference({}, [0.001], [F_STATIC])[1]
    np.testing.assert_allclose(inst.get(*OUTPUT_NAMES), want, rtol=1e-9, atol=1e-15)
    inst.free()


# ------------------------------------------------------------------ no Python at all
def test_the_fmu_runs_in_a_sandbox_without_python(vehicle_native, c_host):
    so = vehicle_native / "binaries" / "linux64" / "VehicleRide.so"
    inst = Instance(vehicle_native, "vr")
    vr = inst.vr
    inst.fmu.freeInstance()
    picks = ["seat.a_z", "seat.alpha_y", "road.z_fl", "tyre.F_rr"]
    n, h, load, t_switch = 400, 0.001, -600.0, 0.1
    rows = sandbox_rows(c_host, vehicle_native, so, "VehicleRide", str(n), str(h),
                        str(vr["seat.F_z"]), str(load), str(t_switch),
                        *[str(vr[p]) for p in picks], forbidden=("python", "mujoco"))
    # the c_host input: 0 before t_switch, `load` after (seat.F_z only)
    inputs = np.zeros((n, 6))
    inputs[:, 2] = [load if k * h >= t_switch - 1e-12 else 0.0 for k in range(n)]
    want = _reference({}, [h] * n, inputs)[:, [OUTPUT_NAMES.index(p) for p in picks]]
    assert rows.shape == (n + 1, 1 + len(picks))
    scale = np.max(np.abs(want), axis=0)
    assert np.all(np.max(np.abs(rows[:, 1:] - want), axis=0) <= 1e-9 * scale)
    assert np.ptp(rows[:, 1]) > 1.0  # the step in the seat load moves the seat


def test_win64_binary_under_wine_gives_the_linux64_numbers(vehicle_native, tmp_path, wine_env):
    from seatmodel.fmu import wine

    assert (vehicle_native / "binaries" / "win64" / "VehicleRide.dll").is_file()
    inst = Instance(vehicle_native, "vr")
    vr = inst.vr
    inst.fmu.freeInstance()
    host = wine.build_c_host(tmp_path / "c_host.exe", "win64")
    picks = ["seat.a_z", "seat.a_x", "body.theta", "road.z_rr"]
    args = ["300", "0.001", str(vr["seat.F_z"]), "-500.0", "0.05", *[str(vr[p]) for p in picks]]
    res = subprocess.run(["wine", str(host), wine.win_path(vehicle_native), "VehicleRide",
                          *args], capture_output=True, text=True, timeout=600,
                         env=wine_env, cwd=tmp_path)
    assert res.returncode == 0, (res.stdout[-3000:], res.stderr[-3000:])
    rows = np.array([[float(x) for x in ln.split()] for ln in res.stdout.splitlines()
                     if ln[:1].isdigit()])
    inputs = np.zeros((300, 6))
    inputs[:, 2] = [-500.0 if k * 0.001 >= 0.05 - 1e-12 else 0.0 for k in range(300)]
    want = _reference({}, [0.001] * 300, inputs)[:, [OUTPUT_NAMES.index(p) for p in picks]]
    scale = np.max(np.abs(want), axis=0)
    assert rows.shape == (301, 1 + len(picks))
    assert np.all(np.max(np.abs(rows[:, 1:] - want), axis=0) <= 1e-9 * scale)
