"""The low-level FMI loop with fmpy's FMU2Slave: instantiate, set parameters, step, read.

    python examples/fmu2slave_loop.py [--fmu build/fmu/SeatedHuman.fmu]

:func:`loop` uses FMU2Slave's convenience methods. :func:`fast_loop` does the same through
its raw ``fmi2*`` functions with the value-reference and value arrays built once; the
convenience methods build ctypes arrays on every call, which costs more than the model
itself when many outputs are read each step (see benchmarks/bench_fmu.py).
"""

from __future__ import annotations

import argparse
import math
import shutil
from contextlib import contextmanager
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference


@contextmanager
def occupant(fmu: str | Path, contact_model: int = 2):
    """An initialised SeatedHuman FMU2Slave (80 kg) and its value references by name."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="occupant")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setInteger([vr["contact_model"]], [contact_model])   # Enumeration: 2 = MB_shear
        slave.setReal([vr["body.mass"]], [80.0])
        slave.exitInitializationMode()
        yield slave, vr
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


def loop(fmu: str | Path = "build/fmu/SeatedHuman.fmu", *, duration: float = 2.0,
         step: float = 1e-3, contact_model: int = 2) -> list[tuple[float, float, float]]:
    """Drive a 2 Hz vertical sine (0.5 m/s2) into the seat; return (t, seat.a_z, head.a_z)."""
    rows = []
    with occupant(fmu, contact_model) as (slave, vr):
        t = 0.0
        for _ in range(int(round(duration / step))):
            a = 0.5 * math.sin(2 * math.pi * 2.0 * t)
            slave.setReal([vr["seat.a_z"]], [a])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            t += step
            head = slave.getReal([vr["head.a_z"]])[0]
            rows.append((t, a, head))
    return rows


def fast_loop(fmu: str | Path = "build/fmu/SeatedHuman.fmu", *, duration: float = 2.0,
              step: float = 1e-3, outputs: tuple[str, ...] = ("head.a_z", "trunk.a_z"),
              contact_model: int = 2) -> list[tuple[float, ...]]:
    """:func:`loop`'s input through the raw FMI functions; returns (t, seat.a_z, outputs...)."""
    rows = []
    with occupant(fmu, contact_model) as (slave, vr):
        # built once: value references, the input value and the output buffer
        vr_in = (fmi2ValueReference * 1)(vr["seat.a_z"])
        vr_out = (fmi2ValueReference * len(outputs))(*(vr[n] for n in outputs))
        u, y = (fmi2Real * 1)(), (fmi2Real * len(outputs))()
        set_real, do_step, get_real = slave.fmi2SetReal, slave.fmi2DoStep, slave.fmi2GetReal
        c = slave.component
        t = 0.0
        for _ in range(int(round(duration / step))):
            u[0] = 0.5 * math.sin(2 * math.pi * 2.0 * t)
            set_real(c, vr_in, 1, u)        # fmpy raises on an error status, as above
            do_step(c, t, step, 1)
            t += step
            get_real(c, vr_out, len(outputs), y)
            rows.append((t, u[0], *y))
    return rows


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu")
    a = p.parse_args()
    rows = loop(a.fmu)
    peak = max(abs(h) for _, _, h in rows[len(rows) // 2:])
    print(f"{len(rows)} steps; head.a_z peak over the last second: {peak:.3f} m/s2")
