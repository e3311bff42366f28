"""The FMI 3.0 SeatedHuman FMU (``<build>/fmi3/SeatedHuman.fmu``, contract v3): the same C
model and data as the FMI 2.0 FMU behind ``fmu_src/seated_human/fmi3_glue.c``.

Checked as a user would: fmpy validates and simulates it; driven like the FMI 2.0 FMU it
gives the same outputs; bad input is fmi3Error with a message, never a crash; FMU states
round-trip; variable communication steps work.
"""

from __future__ import annotations

import ctypes
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from .conftest import sandbox_rows
from .fmu_runs import Run

pytestmark = pytest.mark.integration
ERROR = 3


@pytest.fixture(scope="session")
def fmi3_fmu(built) -> Path:
    return built / "fmi3" / "SeatedHuman.fmu"


@pytest.fixture(scope="session")
def fmi3_dir(fmi3_fmu, tmp_path_factory) -> Path:
    from fmpy import extract

    return Path(extract(str(fmi3_fmu), str(tmp_path_factory.mktemp("SeatedHuman3_unzipped"))))


class Fmi3:
    """An fmpy FMU3Slave of the FMI 3.0 SeatedHuman whose messages are recorded."""

    def __init__(self, unzip_dir: Path, name: str = "inst") -> None:
        from fmpy import read_model_description
        from fmpy.fmi3 import FMU3Slave

        self.md = read_model_description(str(unzip_dir))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.outs = [v.valueReference for v in self.md.modelVariables
                     if v.causality == "output"]
        self.messages: list[tuple[int, str]] = []
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=str(unzip_dir),
                             modelIdentifier="SeatedHuman", instanceName=name)
        self.fmu.instantiate(logMessage=self._log)
        self.t = 0.0

    def _log(self, env, status, category, message) -> None:
        self.messages.append((int(status), message.decode("utf-8")))

    def init(self, **params) -> "Fmi3":
        self.fmu.enterInitializationMode(startTime=0.0)
        for name, x in params.items():
            name = name.replace("__", ".")
            if self.var[name].type == "Enumeration":
                self.fmu.setInt64([self.vr[name]], [int(x)])
            else:
                self.fmu.setFloat64([self.vr[name]], [float(x)])
        self.fmu.exitInitializationMode()
        self.t = 0.0
        return self

    def step(self, u: np.ndarray, h: float = 0.001) -> np.ndarray:
        self.fmu.setFloat64(INPUT_VRS, list(map(float, u)))
        self.fmu.doStep(self.t, h)
        self.t += h
        return np.array(self.fmu.getFloat64(self.outs))

    def errors_since(self, n: int) -> str:
        return "\n".join(m for s, m in self.messages[n:] if s == ERROR)

    def expect_error(self, call, *args, match: str) -> None:
        n = len(self.messages)
        with pytest.raises(FMICallException) as info:
            call(*args)
        assert info.value.status == ERROR
        assert match in self.errors_since(n), self.errors_since(n)

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


INPUT_VRS = list(range(6))  # seat.a_x .. seat.alpha_z: value references 0..5 in both FMUs


def _fmi2_rows(human_dir: Path, contact_model: int, acc: np.ndarray,
               steps: list[float]) -> np.ndarray:
    run = Run(human_dir, "SeatedHuman", "fmi2", contact_model)
    rows, t = [], 0.0
    for u, h in zip(acc, steps):
        run.fmu.setReal(INPUT_VRS, list(map(float, u)))
        run.fmu.doStep(t, h)
        t += h
        rows.append(run.fmu.getReal(run.outs))
    run.free()
    return np.array(rows)


def _fmi3_rows(fmi3_dir: Path, contact_model: int, acc: np.ndarray,
               steps: list[float]) -> np.ndarray:
    inst = Fmi3(fmi3_dir, "fmi3").init(contact_model=contact_model)
    rows = [inst.step(u, h) for u, h in zip(acc, steps)]
    inst.free()
    return np.array(rows)


def _deviation(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a - b| of an output relative to that output's rms (in b)."""
    rms = np.sqrt(np.mean(b ** 2, axis=0))
    return float(np.max(np.abs(a - b) / np.where(rms > 0, rms, 1.0)))


# ------------------------------------------------------------------ the FMU
def test_fmi3_fmu_validates_and_holds_the_fmi2_fmus_model(built, fmi3_fmu):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmi3_fmu)) == []
    md3 = read_model_description(str(fmi3_fmu))
    md2 = read_model_description(str(built / "SeatedHuman.fmu"))
    assert md3.fmiVersion == "3.0" and md3.coSimulation.modelIdentifier == "SeatedHuman"
    from xml.etree import ElementTree

    with zipfile.ZipFile(fmi3_fmu) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    assert root.get("instantiationToken", "").startswith("{")
    texts = [c.get("description") for c in root.iter("Category")]
    assert "Log messages with fmi3Error status." in texts  # its own statuses, not 2.0's
    assert not any("fmi2" in t for t in texts)
    cs = root.find("CoSimulation").attrib
    assert {k: cs[k] for k in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUState",
                               "canSerializeFMUState", "hasEventMode")} == {
        "canHandleVariableCommunicationStepSize": "true", "canGetAndSetFMUState": "true",
        "canSerializeFMUState": "true", "hasEventMode": "false"}
    # the same variables: names, value references, units, starts, ranges, causalities
    kinds = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Enumeration"}

    def row(v, fmi3):
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        return (v.name, v.valueReference, v.type if fmi3 else kinds[v.type], unit,
                v.causality, v.variability, v.description,
                *(None if x is None else float(x) for x in (v.start, v.min, v.max)),
                v.declaredType.name if v.type == "Enumeration" else None)

    vars3 = [v for v in md3.modelVariables if v.causality != "independent"]
    assert [row(v, True) for v in vars3] == [row(v, False) for v in md2.modelVariables]
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.valueReference, time.unit) == ("time", len(vars3), "s")
    items = {t.name: [(i.name, i.value) for i in t.items] for t in md3.typeDefinitions}
    assert items == {t.name: [(i.name, i.value) for i in t.items]
                     for t in md2.typeDefinitions}
    assert all(u.dependencies == [] for u in md3.outputs)
    assert md3.defaultExperiment.stepSize == md2.defaultExperiment.stepSize
    # binaries in the FMI 3.0 platform folders, the same resources
    with zipfile.ZipFile(fmi3_fmu) as z3, zipfile.ZipFile(built / "SeatedHuman.fmu") as z2:
        names3, names2 = set(z3.namelist()), set(z2.namelist())
        assert "binaries/x86_64-linux/SeatedHuman.so" in names3
        assert any(n.startswith("binaries/x86_64-linux/libmujoco.so.") for n in names3)
        if "binaries/win64/SeatedHuman.dll" in names2:  # built where mingw-w64 is
            assert {"binaries/x86_64-windows/SeatedHuman.dll",
                    "binaries/x86_64-windows/mujoco.dll"} <= names3
        res3 = sorted(n for n in names3 if n.startswith("resources/"))
        assert res3 == sorted(n for n in names2 if n.startswith("resources/"))
        assert all(z3.read(n) == z2.read(n) for n in res3)
        assert not any(n.startswith("binaries/linux64") or n.endswith(".py") for n in names3)


def test_only_fmi3_and_test_functions_are_exported(fmi3_dir):
    import subprocess

    out = subprocess.run(["objdump", "-T", str(fmi3_dir / "binaries" / "x86_64-linux" /
                                               "SeatedHuman.so")],
                         capture_output=True, text=True, check=True).stdout
    names = {ln.split()[-1] for ln in out.splitlines() if " DF .text" in ln}
    assert names, out
    assert {n for n in names if not n.startswith(("fmi3", "seatmodel_"))} == set()
    header = Path(__import__("fmpy").__file__).parent / "c-code" / "fmi3Functions.h"
    import re

    declared = set(re.findall(r"^#define (fmi3\w+)\s+fmi3FullName", header.read_text(),
                              re.MULTILINE))
    assert declared - names == set()  # every function of fmi3Functions.h


def test_fmpy_simulates_the_fmi3_fmu_at_rest(fmi3_fmu):
    from fmpy import simulate_fmu

    res = simulate_fmu(str(fmi3_fmu), stop_time=0.05, step_size=0.001,
                       output=["head.a_z", "seat.F_z"], start_values={"contact_model": 1})
    assert len(res) == 51 and abs(res["time"][-1] - 0.05) < 1e-12
    assert np.max(np.abs(res["head.a_z"])) < 0.01
    assert res["seat.F_z"][-1] == pytest.approx(-75.0 * 9.81, rel=0.02)


# ------------------------------------------------------------------ same model as FMI 2.0
@pytest.mark.parametrize("contact_model", [1, 2, 3], ids=["MB_friction", "MB_shear", "FE"])
def test_fmi3_gives_the_fmi2_outputs_for_the_reference_input(human_dir, fmi3_dir,
                                                             contact_model):
    from seatmodel.fmu.reference import STEP_S, reference_input

    _, acc = reference_input()  # 1 s at 1 ms
    steps = [STEP_S] * (len(acc) - 1)
    rows2 = _fmi2_rows(human_dir, contact_model, acc[:-1], steps)
    rows3 = _fmi3_rows(fmi3_dir, contact_model, acc[:-1], steps)
    assert np.all(np.isfinite(rows3))
    assert _deviation(rows3, rows2) <= 1e-12


def test_variable_communication_steps_follow_fmi2(human_dir, fmi3_dir):
    steps = [0.001, 0.0025, 0.0005, 0.002, 0.0015, 1e-3 * (1 + 1e-12), 0.003] * 4
    t = np.cumsum(steps)
    acc = np.zeros((len(steps), 6))
    acc[:, 0] = 1.5 * np.sin(2 * np.pi * 7.0 * t)
    acc[:, 2] = 0.8 * np.cos(2 * np.pi * 3.0 * t)
    rows2 = _fmi2_rows(human_dir, 2, acc, steps)
    inst = Fmi3(fmi3_dir).init()
    rows3, times = [], []
    for u, h in zip(acc, steps):
        rows3.append(inst.step(u, h))
        times.append(inst.fmu.getFloat64([inst.vr["time"]])[0])
    assert _deviation(np.array(rows3), rows2) <= 1e-12
    assert np.allclose(times, t, rtol=0, atol=1e-12)
    out = inst.fmu.doStep(inst.t, 0.004)  # (eventHandlingNeeded, terminate, early, last)
    assert out[:3] == (False, False, False) and out[3] == pytest.approx(inst.t + 0.004)
    inst.free()


# ------------------------------------------------------------------ bad input
def test_nan_input_and_out_of_range_parameters_are_errors_not_crashes(fmi3_dir):
    inst = Fmi3(fmi3_dir)
    inst.expect_error(inst.fmu.doStep, 0.0, 0.001,
                      match="fmi3DoStep called in mode 'instantiated': call "
                      "fmi3EnterInitializationMode and fmi3ExitInitializationMode first")
    inst.fmu.enterInitializationMode(startTime=0.0)
    inst.expect_error(inst.fmu.setFloat64, [inst.vr["body.mass"]], [500.0],
                      match="parameter 'body.mass' = 500.0 kg is outside [45.0, 120.0]; "
                      "rejected")
    inst.expect_error(inst.fmu.setInt64, [inst.vr["contact_model"]], [7],
                      match="invalid value 7 for enumeration parameter 'contact_model' "
                      "(ContactModel); allowed: 1 MB_friction, 2 MB_shear, 3 FE; rejected")
    inst.expect_error(inst.fmu.setInt32, [inst.vr["contact_model"]], [1],
                      match="variable 'contact_model' (value reference "
                      f"{inst.vr['contact_model']}) is of type Enumeration, not Int32")
    inst.expect_error(inst.fmu.setFloat64, [inst.vr["body.stature"]], [math.nan],
                      match="parameter 'body.stature' set to non-finite value nan; rejected")
    assert inst.fmu.getFloat64([inst.vr["body.mass"]]) == [75.0]  # the old value kept
    inst.fmu.setInt64([inst.vr["contact_model"]], [1])
    assert inst.fmu.getInt64([inst.vr["contact_model"]]) == [1]
    inst.fmu.exitInitializationMode()
    inst.expect_error(inst.fmu.setInt64, [inst.vr["contact_model"]], [2],
                      match="parameter 'contact_model' (variability fixed) can only be set "
                      "before fmi3ExitInitializationMode; value 2 rejected")
    inst.expect_error(inst.fmu.setFloat64, [inst.vr["seat.a_x"]], [math.nan],
                      match="input 'seat.a_x' set to non-finite value nan; value rejected")
    inst.expect_error(inst.fmu.setFloat64, [inst.vr["time"]], [1.0],
                      match="cannot set the independent variable 'time'")
    inst.expect_error(inst.fmu.doStep, 0.5, 0.001,
                      match="fmi3DoStep: currentCommunicationPoint 0.5 s does not match the "
                      "FMU time 0.0 s")
    inst.expect_error(inst.fmu.doStep, 0.0, -1.0,
                      match="fmi3DoStep: communication step size must be finite and > 0, got "
                      "-1.0 s")
    inst.expect_error(inst.fmu.getBoolean, [0], match="this FMU has no Boolean variables "
                      "(vr [0])")
    inst.expect_error(inst.fmu.getFloat32, [0], match="this FMU has no Float32 variables")
    inst.expect_error(inst.fmu.enterEventMode,
                      match="fmi3EnterEventMode (hasEventMode=false) is not supported")
    inst.expect_error(inst.fmu.getFloat64, [100000], match="unknown value reference 100000")
    row = inst.step(np.zeros(6))  # the instance goes on: the old values stay
    assert np.all(np.isfinite(row)) and abs(row[inst.outs.index(inst.vr["seat.F_z"])]
                                             + 75.0 * 9.81) < 0.02 * 75.0 * 9.81
    inst.free()


def test_other_interface_types_refuse_without_an_instance(fmi3_dir):
    lib = ctypes.CDLL(str(fmi3_dir / "binaries" / "x86_64-linux" / "SeatedHuman.so"))
    messages = []
    logger_t = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p,
                                ctypes.c_char_p)
    logger = logger_t(lambda env, status, cat, msg: messages.append((status, msg.decode())))
    lib.fmi3InstantiateModelExchange.restype = ctypes.c_void_p
    lib.fmi3InstantiateModelExchange.argtypes = [ctypes.c_char_p] * 3 + [ctypes.c_bool] * 2 + [
        ctypes.c_void_p, logger_t]
    assert lib.fmi3InstantiateModelExchange(b"me", b"", str(fmi3_dir / "resources").encode(),
                                            False, False, None, logger) is None
    assert messages == [(ERROR, "this FMU supports co-simulation only "
                                "(fmi3InstantiateModelExchange)")]
    lib.fmi3EnterStepMode.argtypes = [ctypes.c_void_p]
    assert lib.fmi3EnterStepMode(None) == ERROR  # not an instance: fmi3Error, no crash
    lib.fmi3GetVersion.restype = ctypes.c_char_p
    assert lib.fmi3GetVersion() == b"3.0"


# ------------------------------------------------------------------ FMU states
def test_fmu_state_and_its_serialization_continue_bit_for_bit(fmi3_dir):
    rng = np.random.default_rng(5)
    acc = rng.normal(0.0, 0.5, (150, 6)) * [1, 1, 1, 0.1, 0.1, 0.1]
    inst = Fmi3(fmi3_dir, "a").init(contact_model=3)
    for u in acc[:100]:
        inst.step(u)
    t0 = inst.t
    state = inst.fmu.getFMUState()
    data = inst.fmu.serializeFMUState(state)
    first = np.array([inst.step(u) for u in acc[100:]])
    inst.fmu.setFMUState(state)
    inst.t = t0
    again = np.array([inst.step(u) for u in acc[100:]])
    assert np.array_equal(first, again)
    # the state itself where a pointer to it belongs (the Reference-FMUs' fmusim v0.0.39
    # frees states so): an error, nothing freed, no crash; the state still works
    import ctypes

    inst.expect_error(inst.fmu.fmi3FreeFMUState, inst.fmu.component,
                      ctypes.cast(state, ctypes.POINTER(ctypes.c_void_p)),
                      match="fmi3FreeFMUState: got the state itself where a pointer to it is "
                      "expected")
    inst.fmu.setFMUState(state)
    inst.t = t0
    assert np.array_equal(np.array([inst.step(u) for u in acc[100:]]), first)
    inst.fmu.freeFMUState(state)
    inst.expect_error(inst.fmu.setFMUState, state,  # freed: no longer a state of the FMU
                      match="fmi3SetFMUState: not a state of this FMU")
    # a fresh instance (other contact model) continues from the serialized state
    other = Fmi3(fmi3_dir, "b").init(contact_model=1)
    restored = other.fmu.deserializeFMUState(data)
    other.fmu.setFMUState(restored)
    other.fmu.freeFMUState(restored)
    assert other.fmu.getInt64([other.vr["contact_model"]]) == [3]
    other.t = t0
    assert np.array_equal(np.array([other.step(u) for u in acc[100:]]), first)
    other.expect_error(other.fmu.deserializeFMUState, b"not a state" * 10,
                       match="fmi3DeserializeFMUState: not a state of this FMU (bad header "
                       "or size)")
    inst.free()
    other.free()


# ------------------------------------------------------------------ a plain C FMI 3.0 host
# fmu_src/seated_human/c_host3.c, built by seatmodel.fmu.wine.build_c_host
PICKS = ("pelvis.a_x", "head.a_z", "seat.F_z", "trunk.r_y")
N_HOST, U_HOST = 200, 1.5  # steps of 1 ms, seat.a_x (m/s2)


def _host_args(inst_vr: dict, contact_model: int) -> list[str]:
    return [str(N_HOST), "0.001", str(contact_model), str(inst_vr["seat.a_x"]), str(U_HOST),
            *[str(inst_vr[p]) for p in PICKS]]


def _rows(stdout: str) -> np.ndarray:
    return np.array([[float(x) for x in ln.split()] for ln in stdout.splitlines()
                     if ln[:1].isdigit()])


def _fmpy_rows(fmi3_dir: Path, contact_model: int) -> np.ndarray:
    inst = Fmi3(fmi3_dir, "fmpy").init(contact_model=contact_model)
    picks = [inst.vr[p] for p in PICKS]
    rows = [[0.0, *inst.fmu.getFloat64(picks)]]
    for _ in range(N_HOST):
        inst.fmu.setFloat64([inst.vr["seat.a_x"]], [U_HOST])
        inst.fmu.doStep(inst.t, 0.001)
        inst.t += 0.001
        rows.append([inst.t, *inst.fmu.getFloat64(picks)])
    inst.free()
    return np.array(rows)


@pytest.fixture(scope="session")
def host3(tmp_path_factory) -> Path:
    import shutil

    if shutil.which("gcc") is None:
        pytest.skip("gcc not available")
    from seatmodel.fmu.wine import build_c_host

    return build_c_host(tmp_path_factory.mktemp("c_host3") / "c_host3", "linux64", "3.0")


def test_a_state_of_the_fmi2_fmu_continues_in_the_fmi3_fmu(human_dir, fmi3_dir):
    """One state layout for both versions: serialized by the 2.0 FMU (FE, after 50 steps),
    deserialized by a fresh 3.0 instance (default MB_shear), the next steps bit for bit."""
    rng = np.random.default_rng(7)
    acc = rng.normal(0.0, 0.5, (80, 6)) * [1, 1, 1, 0.1, 0.1, 0.1]
    run = Run(human_dir, "SeatedHuman", "fmi2", 3)
    t = 0.0
    for u in acc[:50]:
        run.fmu.setReal(INPUT_VRS, list(map(float, u)))
        run.fmu.doStep(t, 0.001)
        t += 0.001
    blob = run.fmu.serializeFMUstate(run.fmu.getFMUstate())
    expected = []
    for u in acc[50:]:
        run.fmu.setReal(INPUT_VRS, list(map(float, u)))
        run.fmu.doStep(t, 0.001)
        t += 0.001
        expected.append(run.fmu.getReal(run.outs))
    run.free()
    inst = Fmi3(fmi3_dir, "from2").init()
    state = inst.fmu.deserializeFMUState(blob)
    inst.fmu.setFMUState(state)
    inst.fmu.freeFMUState(state)
    assert inst.fmu.getInt64([inst.vr["contact_model"]]) == [3]
    inst.t = 0.05
    assert np.array_equal(np.array([inst.step(u) for u in acc[50:]]), np.array(expected))
    inst.free()


def test_the_fmi3_fmu_alone_runs_in_a_sandbox_without_python(fmi3_dir, host3):
    so = fmi3_dir / "binaries" / "x86_64-linux" / "SeatedHuman.so"
    vr = Fmi3(fmi3_dir, "vr").vr
    rows = sandbox_rows(host3, fmi3_dir, so, "SeatedHuman", *_host_args(vr, 2))
    assert rows.shape == (N_HOST + 1, 1 + len(PICKS))
    assert np.array_equal(rows[:, 1:], _fmpy_rows(fmi3_dir, 2)[:, 1:])  # %.17g round trips
    assert np.ptp(rows[:, 1]) > 1e-3


def test_the_fmi3_windows_binary_runs_under_wine_like_linux(fmi3_dir, tmp_path, wine_env):
    import subprocess

    from seatmodel.fmu import wine

    assert (fmi3_dir / "binaries" / "x86_64-windows" / "SeatedHuman.dll").is_file()
    exe = wine.build_c_host(tmp_path / "c_host3.exe", "win64", "3.0")
    vr = Fmi3(fmi3_dir, "vr").vr
    res = subprocess.run(["wine", str(exe), wine.win_path(fmi3_dir), "SeatedHuman",
                          *_host_args(vr, 1)], capture_output=True, text=True,
                         timeout=600, env=wine_env, cwd=tmp_path)
    assert res.returncode == 0, (res.stdout[-3000:], res.stderr[-3000:])
    rows = _rows(res.stdout)
    want = _fmpy_rows(fmi3_dir, 1)
    assert rows.shape == want.shape
    # the win64 build of the same C (test_win64.py: the FMI 2.0 DLL agrees to 1e-6)
    np.testing.assert_allclose(rows[:, 1:], want[:, 1:], rtol=1e-6, atol=1e-9)
