"""Several SeatedHuman runs in one fresh process, as users' study scripts make them:

    python many_runs.py <SeatedHuman.fmu> <work dir> <out.npz>

1. ``fmpy.simulate_fmu`` with ``contact_model`` 2, then 3 (fmpy deletes each extraction);
2. two FMU2Slave instances, MB_shear then FE, the first one's extraction deleted before the
   second is instantiated, stepped alternately;
3. 20 create/step/free cycles of FE, with the resident memory after each cycle.

Saves head.a_z of the runs and the memory record. Imports only numpy and fmpy.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

H, N = 0.001, 500


def signal() -> np.ndarray:
    t = np.arange(N + 1) * H
    sig = np.zeros(t.size, dtype=[("time", "f8"), ("seat.a_z", "f8")])
    sig["time"], sig["seat.a_z"] = t, np.sin(2 * np.pi * 4.0 * t)
    return sig


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class Slave:
    def __init__(self, unzip_dir: str, name: str, contact_model: int) -> None:
        md = read_model_description(unzip_dir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip_dir,
                             modelIdentifier="SeatedHuman", instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setInteger([self.vr["contact_model"]], [contact_model])
        self.fmu.exitInitializationMode()
        self.k = 0

    def step(self, u: float) -> float:
        self.fmu.setReal([self.vr["seat.a_z"]], [u])
        self.fmu.doStep(self.k * H, H)
        self.k += 1
        return self.fmu.getReal([self.vr["head.a_z"]])[0]

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def main(fmu: str, work: str, out: str) -> int:
    sig = signal()
    runs = [simulate_fmu(fmu, stop_time=N * H, step_size=H, output_interval=H, input=sig,
                         output=["head.a_z"], start_values={"contact_model": cm})["head.a_z"]
            for cm in (2, 3)]
    first = extract(fmu, str(Path(work) / "first"))
    a = Slave(first, "shear", 2)
    shutil.rmtree(first)
    b = Slave(extract(fmu, str(Path(work) / "second")), "fe", 3)
    rows = [(a.step(u), b.step(u)) for u in sig["seat.a_z"][:-1]]
    a.free()
    b.free()
    cycles = extract(fmu, str(Path(work) / "cycles"))
    rss = []
    for _ in range(20):
        s = Slave(cycles, "cycle", 3)
        for u in sig["seat.a_z"][:20]:
            s.step(u)
        s.free()
        rss.append(rss_bytes())
    np.savez(out, simulate_fmu=np.array(runs), alternating=np.array(rows).T,
             rss=np.array(rss))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(*sys.argv[1:4]))
