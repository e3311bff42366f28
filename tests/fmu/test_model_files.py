"""The data the native FMU and the Python API run on, as the builder writes it: the output
program the C core executes (at each communication point and on given sensor rows, for the
linear model), and the ``.settled`` layout, written and read from one place."""

from __future__ import annotations

import numpy as np
import pytest

import mujoco

from seatmodel.fmu.model_files import SETTLED_MAGIC, read_settled, settled_from_state
from seatmodel.interface import OUTPUT_NAMES
from seatmodel.outputs import OutputProgram
from seatmodel.simulator import Simulator


def _last_step_sensors(sim: Simulator) -> np.ndarray:
    """The sensors after mj_step2 of the last physics step, from the core's state."""
    nstate = mujoco.mj_stateSize(sim.model, mujoco.mjtState.mjSTATE_INTEGRATION)
    values = np.frombuffer(sim.get_state(), dtype="<f8", offset=24)
    return values[nstate:nstate + sim.model.nsensordata].copy()


def _recorded_rows(sim: Simulator, n: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sensor rows (positions/velocities, last step's accelerations) and the Simulator's
    outputs at n communication points of a moving run."""
    pv, acc, out = [], [], []
    for k in range(n):
        u = np.array([0.8 * np.sin(0.21 * k), 0.4 * np.cos(0.17 * k), 1.5 * np.sin(0.3 * k),
                      0.2 * np.sin(0.1 * k), 0.1 * np.cos(0.13 * k), 0.05 * np.sin(0.07 * k)])
        sim.advance(u, 1e-3)
        pv.append(sim.data.sensordata.copy())
        acc.append(_last_step_sensors(sim))
        out.append(sim.outputs())
    return np.array(pv), np.array(acc), np.array(out)


@pytest.mark.parametrize("config", [
    {"contact_model": "MB_friction"},
    {"contact_model": "MB_shear", "posture": "slouched", "backrest_support": "low"},
    {"contact_model": "FE", "backrest_support": "middle"},
])
def test_written_output_program_is_the_one_the_core_runs(tmp_path, config):
    """The .out text, parsed back, is the program of the compiled model; the core's outputs
    of recorded sensor rows (the linear model's path) are its outputs at those communication
    points, bit for bit."""
    sim = Simulator(config)
    path = tmp_path / "model.out"
    path.write_text(OutputProgram.of(sim.model).text(), encoding="ascii")
    program = OutputProgram.parse(path.read_text(encoding="ascii"))
    assert program == sim.outmap.program
    pv, acc, out = _recorded_rows(sim)
    assert sim.outmap.outputs(pv, acc).tobytes() == out.tobytes()
    assert np.ptp(out[:, OUTPUT_NAMES.index("head.a_z")]) > 0.0  # the run moved
    # every output is written exactly once
    dst = ([d for _, d, _ in program.acc] + [d for _, d in program.disp + program.vel]
           + [d for r in program.rot for d in r[1:]] + [d for r in program.parts for d in r[3:]]
           + list(program.totals))
    assert sorted(dst) == list(range(len(OUTPUT_NAMES)))


def test_output_program_parser_rejects_what_the_c_parser_rejects():
    text = OutputProgram.of(Simulator({"contact_model": "MB_shear"}).model).text()
    with pytest.raises(ValueError, match="seatmodel-outputs 2"):
        OutputProgram.parse(text.replace("seatmodel-outputs 2", "seatmodel-outputs 1"))
    with pytest.raises(ValueError, match="after 'totals'"):
        OutputProgram.parse(text + "extra\n")
    lines = text.splitlines()
    k = lines.index(next(ln for ln in lines if ln.startswith("disp "))) + 1
    lines[k] += " 7"
    with pytest.raises(ValueError, match="'disp' line"):
        OutputProgram.parse("\n".join(lines) + "\n")


def test_settled_file_round_trips_field_by_field():
    sim = Simulator({"contact_model": "MB_shear"})
    data = settled_from_state(sim.get_state())
    assert data.startswith(SETTLED_MAGIC)
    got = read_settled(data)
    for name, want in (("state", sim._state0), ("ctrl0", sim._ctrl0), ("bias", sim._bias),
                       ("sd0", sim._sd0)):
        assert got[name].tobytes() == np.ascontiguousarray(want, dtype="<f8").tobytes(), name
    with pytest.raises(ValueError, match="SMSETTL1"):
        read_settled(b"SMSETTL2" + data[8:])
    with pytest.raises(ValueError, match="size"):
        read_settled(data[:-8])
