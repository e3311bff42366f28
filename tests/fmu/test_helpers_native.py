"""The native helper FMUs RigidOccupant and SeatSignal (plain C) against their Python models
in seatmodel.fmu.helpers: bit-identical outputs, error statuses, FMU states."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from seatmodel.fmu.helpers import (LOAD_NAMES, SEAT_SIGNAL_VARIABLES, RigidOccupantModel,
                                   SignalModel, make_rigid_occupant)
from seatmodel.interface import INPUT_NAMES

from .conftest import Instance

ERROR = 3


@pytest.fixture(scope="module")
def signal_csv(tmp_path_factory) -> Path:
    t = np.arange(0.0, 2.0005, 0.001)
    rng = np.random.default_rng(4)
    data = np.column_stack([t, rng.normal(size=(t.size, 6))])
    path = tmp_path_factory.mktemp("signal") / "record.csv"
    np.savetxt(path, data, delimiter=",", header="time," + ",".join(INPUT_NAMES), comments="",
               fmt="%.17g")
    return path


@pytest.fixture(scope="module")
def helpers_dir(tmp_path_factory, signal_csv) -> dict[str, Path]:
    pytest.importorskip("fmpy")
    if shutil.which("gcc") is None:
        pytest.skip("gcc not available")
    from fmpy import extract

    from seatmodel.fmu.helper_fmus import build_rigid_occupant, build_seat_signal

    out = tmp_path_factory.mktemp("helpers")
    fmus = {"RigidOccupant": build_rigid_occupant(out, platforms=["linux64"]),
            "SeatSignal": build_seat_signal(out, signal_csv, platforms=["linux64"])}
    return {k: Path(extract(str(f), str(tmp_path_factory.mktemp(k)))) for k, f in fmus.items()}


@pytest.mark.parametrize("params", [{}, {"body.mass": 92.5, "body.pos_x": 0.2, "body.pos_y": -0.1,
                                         "body.pos_z": 0.45}, {"body.mass": 0.0}])
def test_rigid_occupant_equals_the_python_model_bit_for_bit(helpers_dir, params):
    inst = Instance(helpers_dir["RigidOccupant"], "ro").init(**params)
    model = make_rigid_occupant(params)
    assert isinstance(model, RigidOccupantModel)
    rng = np.random.default_rng(9)
    vr_in = [inst.vr[n] for n in INPUT_NAMES]
    np.testing.assert_array_equal(inst.get(*LOAD_NAMES), model.outputs())
    t = 0.0
    for h in rng.choice([0.001, 0.0005, 0.0033], 300):
        u = rng.normal(size=6) * [3, 3, 3, 10, 10, 10]
        inst.fmu.setReal(vr_in, list(u))
        inst.fmu.doStep(t, float(h))
        t += float(h)
        model.advance(u, float(h))
        np.testing.assert_array_equal(inst.get(*LOAD_NAMES), model.outputs())
    inst.free()


def test_seat_signal_equals_the_python_model_bit_for_bit(helpers_dir, signal_csv):
    unzip = helpers_dir["SeatSignal"]
    assert (unzip / "resources" / "signal.csv").read_bytes() == signal_csv.read_bytes()
    for gain in (1.0, -2.5):
        inst = Instance(unzip, "sig").init(**{"signal.gain": gain})
        model = SignalModel(signal_csv, gain)
        names = [v.name for v in SEAT_SIGNAL_VARIABLES if v.causality == "output"]
        np.testing.assert_array_equal(inst.get(*names), model.outputs())
        t = 0.0
        for h in [0.001] * 500 + [0.0007] * 300 + [0.01] * 200:  # past the record's end too
            inst.fmu.doStep(t, h)
            t += h
            model.advance(np.zeros(0), h)
            np.testing.assert_array_equal(inst.get(*names), model.outputs())
        inst.free()


def test_states_continue_bit_for_bit(helpers_dir):
    for name, vr_name in (("RigidOccupant", "seat.F_z"), ("SeatSignal", "seat.a_z")):
        inst = Instance(helpers_dir[name], "st").init()
        set_in = (lambda k: inst.fmu.setReal([inst.vr["seat.a_z"]], [np.sin(k)])) \
            if name == "RigidOccupant" else (lambda k: None)

        def run(k0: int, n: int) -> list[float]:
            rows = []
            for k in range(k0, k0 + n):
                set_in(k)
                inst.fmu.doStep(k * 0.001, 0.001)
                rows.append(inst.get(vr_name)[0])
            return rows

        run(0, 40)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)
        first = run(40, 30)
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        assert run(40, 30) == first
        inst.fmu.freeFMUstate(state)
        inst.free()


def test_errors_are_fmi2error_with_a_message(helpers_dir, tmp_path):
    from fmpy.fmi1 import FMICallException

    inst = Instance(helpers_dir["RigidOccupant"], "bad")
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        inst.fmu.setReal([inst.vr["body.mass"]], [-1.0])
    assert "body.mass" in inst.text()
    inst.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        inst.fmu.setReal([inst.vr["seat.a_z"]], [float("nan")])
    inst.free()
    # a SeatSignal whose record is broken: no model, an error naming the file and line
    broken = tmp_path / "broken"
    shutil.copytree(helpers_dir["SeatSignal"], broken)
    (broken / "resources" / "signal.csv").write_text("time,a\n0,1,2\n")
    inst = Instance(broken, "broken")
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with pytest.raises(FMICallException) as info:
        inst.fmu.exitInitializationMode()
    assert info.value.status == ERROR
    assert "signal.csv line 2: need columns time + 6 seat accelerations" in inst.text()
    inst.fmu.freeInstance()


def test_the_libraries_need_no_python(helpers_dir):
    for name, unzip in helpers_dir.items():
        so = unzip / "binaries" / "linux64" / f"{name}.so"
        out = subprocess.run(["objdump", "-p", str(so)], capture_output=True, text=True,
                             check=True).stdout
        needed = sorted(ln.split()[1] for ln in out.splitlines()
                        if ln.strip().startswith("NEEDED"))
        assert set(needed) <= {"libc.so.6", "libm.so.6"}, (name, needed)
