"""Cost of SeatedHuman.fmu per 1 ms communication step through fmpy's FMU2Slave,
against seatmodel.simulate for the same run.

    python benchmarks/bench_fmu.py [--fmu build/fmu/SeatedHuman.fmu] [--seconds 35]

The FMU loop is what a co-simulation master does each step: setReal of the six seat inputs,
doStep(1 ms), getReal of all outputs (and, separately, of 12 outputs). It runs in fmpy's
``FMU2Slave`` (Python master: its convenience methods, and its raw ``fmi2*`` functions with
arrays built once) and in ``benchmarks/fmu_c_host.c`` (a plain C master,
as a native tool would drive it; compiled here with gcc, skipped without it). The baseline
is ``seatmodel.simulate`` of the same input in the same run. Printed: microseconds per step,
ratio, and real-time factors (35 s: the seed paper's case). Minimum of ``--repeat`` runs.
Not a test: no bound is asserted.
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import subprocess
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from seatmodel.excitation import lab_input, random_noise
from seatmodel.interface import INPUT_NAMES, enum_value
from seatmodel.simulator import simulate


@contextmanager
def started(path: str, contact_model: str, name: str):
    """An initialised FMU2Slave of ``path`` and its value references (name -> vr, outputs),
    freed and its extraction removed afterwards."""
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    d = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SeatedHuman",
                    instanceName=name)
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["contact_model"]], [enum_value("ContactModel", contact_model)])
        fmu.exitInitializationMode()
        yield fmu, vr, outs
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(d, ignore_errors=True)


def fmu_loop_us(path: str, contact_model: str, acc: np.ndarray, n_outputs: int | None) -> float:
    with started(path, contact_model, "bench") as (fmu, vr, outs):
        outs = outs if n_outputs is None else outs[:n_outputs]
        ins = [vr[n] for n in INPUT_NAMES]
        rows = acc.tolist()
        t0 = time.perf_counter()
        for k in range(len(rows) - 1):
            fmu.setReal(ins, rows[k])
            fmu.doStep(k * 1e-3, 1e-3)
            fmu.getReal(outs)
        return (time.perf_counter() - t0) / (len(rows) - 1) * 1e6


HERE = Path(__file__).resolve().parent
NATIVE = HERE.parent / "fmu_src" / "native"


def compile_c_host(out_dir: Path) -> Path | None:
    """Compile ``fmu_c_host.c``; None when gcc is missing."""
    if shutil.which("gcc") is None:
        return None
    exe = out_dir / "fmu_c_host"
    subprocess.run(["gcc", "-O2", "-Wall", f"-I{NATIVE}", "-o", str(exe),
                    str(HERE / "fmu_c_host.c"), "-ldl"], check=True)
    return exe


def c_host_us(exe: Path, path: str, contact_model: str, acc: np.ndarray,
              work: Path) -> float:
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    d = extract(path)
    inputs = work / "inputs.f64"
    np.ascontiguousarray(acc[:-1], dtype="<f8").tofile(inputs)
    try:
        res = subprocess.run([str(exe), d, str(enum_value("ContactModel", contact_model)),
                              str(inputs), str(len(acc) - 1), "0.001",
                              str(vr["contact_model"]), *(str(vr[n]) for n in INPUT_NAMES),
                              *(str(o) for o in outs)],
                             capture_output=True, text=True, check=True)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    return float(res.stdout.split("us_per_step")[1].split()[0])


def fmu_raw_loop_us(path: str, contact_model: str, acc: np.ndarray) -> float:
    """The same loop through FMU2Slave's raw ``fmi2*`` functions with value-reference and
    value arrays built once (what a master that cares about speed does; the convenience
    methods build ctypes arrays on every call)."""
    with started(path, contact_model, "bench-raw") as (fmu, vr, outs):
        vr_in = (fmi2ValueReference * 6)(*(vr[n] for n in INPUT_NAMES))
        vr_out = (fmi2ValueReference * len(outs))(*outs)
        u = np.ascontiguousarray(acc, dtype=np.float64)
        y = (fmi2Real * len(outs))()
        rows = [ctypes.cast(u.ctypes.data + k * u.strides[0], ctypes.POINTER(fmi2Real))
                for k in range(len(u) - 1)]
        set_real, do_step, get_real = fmu.fmi2SetReal, fmu.fmi2DoStep, fmu.fmi2GetReal
        c, n_out = fmu.component, len(outs)
        t0 = time.perf_counter()
        for k, row in enumerate(rows):
            set_real(c, vr_in, 6, row)
            do_step(c, k * 1e-3, 1e-3, 1)
            get_real(c, vr_out, n_out, y)
        return (time.perf_counter() - t0) / len(rows) * 1e6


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
    print(f"{args.seconds:g} s at 1 ms communication steps; minimum of {args.repeat} runs; "
          "us per step (real-time factor)")
    print(f"{'model':12s} {'simulate':>14s} {'fmpy, all out':>15s} {'fmpy, 12 out':>14s} "
          f"{'fmpy raw, all':>14s} {'C host, all':>14s} {'fmpy/simulate':>14s} "
          f"{'C/simulate':>11s}")
    with tempfile.TemporaryDirectory() as tmp:
        exe = compile_c_host(Path(tmp))
        for cm in args.models:
            sim_us = min(simulate_us(cm, t, acc) for _ in range(args.repeat))
            all_us = min(fmu_loop_us(args.fmu, cm, acc, None) for _ in range(args.repeat))
            few_us = min(fmu_loop_us(args.fmu, cm, acc, 12) for _ in range(args.repeat))
            raw_us = min(fmu_raw_loop_us(args.fmu, cm, acc) for _ in range(args.repeat))
            c_us = (min(c_host_us(exe, args.fmu, cm, acc, Path(tmp)) for _ in range(args.repeat))
                    if exe else float("nan"))

            def cell(us: float) -> str:
                return f"{us:6.1f} ({1e3 / us:4.1f})"

            print(f"{cm:12s} {cell(sim_us):>14s} {cell(all_us):>15s} {cell(few_us):>14s} "
                  f"{cell(raw_us):>14s} {cell(c_us):>14s} {all_us / sim_us:14.2f} "
                  f"{c_us / sim_us:11.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
