"""Cost of SeatedHuman.fmu per 1 ms communication step through fmpy's FMU2Slave,
against seatmodel.simulate for the same run.

    python benchmarks/bench_fmu.py [--fmu build/fmu/SeatedHuman.fmu] [--seconds 35]

The FMU loop is what a co-simulation master does each step: setReal of the six seat inputs,
doStep(1 ms), getReal of all outputs (and, separately, of 12 outputs). The baseline is
``seatmodel.simulate`` of the same input in the same run. Printed: microseconds per step,
ratio, and real-time factors (35 s: the seed paper's case). Minimum of ``--repeat`` runs.
Not a test: no bound is asserted.
"""

from __future__ import annotations

import argparse
import shutil
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from seatmodel.excitation import lab_input, random_noise
from seatmodel.interface import INPUT_NAMES, enum_value
from seatmodel.simulator import simulate


def fmu_loop_us(path: str, contact_model: str, acc: np.ndarray, n_outputs: int | None) -> float:
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    outs = outs if n_outputs is None else outs[:n_outputs]
    ins = [vr[n] for n in INPUT_NAMES]
    d = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SeatedHuman",
                    instanceName="bench")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["contact_model"]], [enum_value("ContactModel", contact_model)])
        fmu.exitInitializationMode()
        rows = acc.tolist()
        t0 = time.perf_counter()
        for k in range(len(rows) - 1):
            fmu.setReal(ins, rows[k])
            fmu.doStep(k * 1e-3, 1e-3)
            fmu.getReal(outs)
        us = (time.perf_counter() - t0) / (len(rows) - 1) * 1e6
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
    return us


def simulate_us(contact_model: str, t: np.ndarray, acc: np.ndarray) -> float:
    n_short = 2001
    t0 = time.perf_counter()
    simulate(t, acc, contact_model)
    t1 = time.perf_counter()
    simulate(t[:n_short], acc[:n_short], contact_model)
    t2 = time.perf_counter()
    return ((t1 - t0) - (t2 - t1)) / (len(t) - n_short) * 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu")
    parser.add_argument("--seconds", type=float, default=35.0)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--models", nargs="*", default=["MB_shear", "MB_friction", "FE"])
    args = parser.parse_args(argv)
    n = int(round(args.seconds * 1000)) + 1
    t = np.arange(n) / 1000.0
    acc = lab_input(random_noise(args.seconds + 1e-3, 1000.0, rms=0.3, seed=0)[:n], "z")
    print(f"{args.seconds:g} s at 1 ms communication steps; minimum of {args.repeat} runs")
    print(f"{'model':12s} {'FMU all outputs':>16s} {'FMU 12 outputs':>15s} {'simulate':>9s} "
          f"{'ratio (all)':>12s} {'RT FMU':>7s} {'RT simulate':>12s}   (us per step)")
    for cm in args.models:
        all_us = min(fmu_loop_us(args.fmu, cm, acc, None) for _ in range(args.repeat))
        few_us = min(fmu_loop_us(args.fmu, cm, acc, 12) for _ in range(args.repeat))
        sim_us = min(simulate_us(cm, t, acc) for _ in range(args.repeat))
        print(f"{cm:12s} {all_us:16.1f} {few_us:15.1f} {sim_us:9.1f} {all_us / sim_us:12.2f} "
              f"{1e3 / all_us:7.1f} {1e3 / sim_us:12.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
