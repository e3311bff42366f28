"""fmpy runs of the real FMUs, importable by the tests and runnable in a fresh process.

    python fmu_runs.py <unzipped FMU dir> <model identifier> <out.npy> <steps> <cm>...

runs one instance per contact model *at the same time* (interleaved steps; ``-`` means
no contact model, for VehicleRide) and saves the outputs as an array of shape
(instances, steps, outputs). Only numpy and fmpy are imported, so a subprocess run is a
clean single-FMU process.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

H = 0.001  # communication step (s)
#: Input signal (m/s2 for SeatedHuman's seat.a_x, N for VehicleRide's seat.F_z).
INPUT = {"SeatedHuman": ("seat.a_x", 1.5), "VehicleRide": ("seat.F_z", 300.0)}


def input_value(model: str, k: int) -> float:
    """Input during step ``k`` (from t = k H): a 7 Hz sine of the model's amplitude."""
    return INPUT[model][1] * float(np.sin(2.0 * np.pi * 7.0 * k * H))


class Run:
    """One fmpy FMU2Slave of a real FMU, initialised with ``contact_model`` if given."""

    def __init__(self, unzip_dir: Path, model: str, name: str,
                 contact_model: int | None = None) -> None:
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(unzip_dir))
        self.model = model
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.outs = [v.valueReference for v in self.md.modelVariables
                     if v.causality == "output"]
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=str(unzip_dir),
                             modelIdentifier=model, instanceName=name)
        self.fmu.instantiate()
        self.init(contact_model)

    def init(self, contact_model: int | None = None) -> None:
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if contact_model is not None:
            self.fmu.setInteger([self.vr["contact_model"]], [int(contact_model)])
        self.fmu.exitInitializationMode()
        self.k = 0

    def step(self) -> np.ndarray:
        """One step of H with the model's input signal; returns all outputs after it."""
        name = INPUT[self.model][0]
        self.fmu.setReal([self.vr[name]], [input_value(self.model, self.k)])
        self.fmu.doStep(self.k * H, H)
        self.k += 1
        return np.array(self.fmu.getReal(self.outs))

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def run_together(unzip_dir: Path, model: str, contact_models: list[int | None],
                 n_steps: int) -> np.ndarray:
    """Instances stepped in lockstep; outputs, shape (instances, n_steps, outputs)."""
    runs = [Run(unzip_dir, model, f"inst{i}", cm) for i, cm in enumerate(contact_models)]
    rows = [[r.step() for r in runs] for _ in range(n_steps)]
    for r in runs:
        r.free()
    return np.array(rows).transpose(1, 0, 2)


def main(argv: list[str]) -> int:
    unzip_dir, model, out = Path(argv[0]), argv[1], Path(argv[2])
    cms = [None if c == "-" else int(c) for c in argv[4:]]
    np.save(out, run_together(unzip_dir, model, cms, int(argv[3])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
