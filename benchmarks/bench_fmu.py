"""Cost of the native SeatedHuman.fmu per 1 ms communication step, against a bare mj_step loop
of the same model in the same run, and its start-up cost.

    python benchmarks/bench_fmu.py [--fmu build/fmu/SeatedHuman.fmu] [--seconds 35]

Per contact model:
- ``C host``: ``benchmarks/fmu_c_host.c``, a plain C master as a native tool drives the FMU:
  fmi2SetReal of the six seat inputs, fmi2DoStep(1 ms), fmi2GetReal of all 72 outputs;
- ``bare``: ``benchmarks/bare_step.c``, the same MJCF and settled state stepped with mj_step
  and the same controls, with no FMI, outputs or checks (the baseline);
- ``fmpy raw``: the same loop through fmpy's FMU2Slave raw ``fmi2*`` functions, arrays
  built once (a Python master that cares about speed);
- ``simulate``: ``seatmodel.simulate`` of the same record (the Python API on the FMU's own C
  core), per step as (long run - short run) / (extra steps), so that start-up cancels;
  ``sim/C`` is its ratio to the C host;
- ``init``: fmi2Instantiate to fmi2ExitInitializationMode in the C host, for the default
  occupant (shipped settled state) and for a 90 kg one (settled in the binary), also as a
  multiple of 1,000 communication steps.

Both C programs are compiled here with gcc against the mujoco wheel's libmujoco. Printed:
microseconds per step (real-time factor), ratios; minimum of ``--repeat`` runs. Not a test:
no bound is asserted.
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import fmpy
import mujoco
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from seatmodel.config import CONTACT_MODELS
from seatmodel.interface import INPUT_NAMES, enum_value
from seatmodel.simulator import Simulator
from seatmodel.studies import LabRun

HERE = Path(__file__).resolve().parent
FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"  # fmi2FunctionTypes.h
MUJOCO = Path(mujoco.__file__).parent


def compile_hosts(out_dir: Path) -> tuple[Path, Path]:
    """Compile ``fmu_c_host.c`` and ``bare_step.c``."""
    host, bare = out_dir / "fmu_c_host", out_dir / "bare_step"
    subprocess.run(["gcc", "-O2", "-Wall", f"-I{FMI_HEADERS}", "-o", str(host),
                    str(HERE / "fmu_c_host.c"), "-ldl"], check=True)
    lib = next(MUJOCO.glob("libmujoco.so*"))
    subprocess.run(["gcc", "-O2", "-Wall", f"-I{MUJOCO / 'include'}", "-o", str(bare),
                    str(HERE / "bare_step.c"), str(lib), f"-Wl,-rpath,{MUJOCO}"], check=True)
    return host, bare


def c_host(exe: Path, unzip_dir: str, contact_model: str, inputs: Path, n: int,
           parameter: tuple[int, float] | None = None) -> tuple[float, float]:
    """(init us, us per step) of the FMU in the C host."""
    md = read_model_description(unzip_dir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    extra = ["-r", str(parameter[0]), repr(parameter[1])] if parameter else []
    res = subprocess.run([str(exe), *extra, unzip_dir,
                          str(enum_value("ContactModel", contact_model)), str(inputs), str(n),
                          "0.001", str(vr["contact_model"]), *(str(vr[k]) for k in INPUT_NAMES),
                          *(str(o) for o in outs)], capture_output=True, text=True, check=True)
    values = dict(line.split()[:2] for line in res.stdout.splitlines() if line.strip())
    return float(values["init_us"]), float(values["us_per_step"])


def bare_us(exe: Path, contact_model: str, inputs: Path, n: int, work: Path) -> float:
    sim = Simulator({"contact_model": contact_model})
    xml, state = work / f"{contact_model}.xml", work / f"{contact_model}.state"
    xml.write_text(sim.xml)
    # the settled state, controls and drive bias the FMU starts from (its .settled file)
    np.concatenate([sim._state0, sim._ctrl0, sim._bias]).astype("<f8").tofile(state)
    res = subprocess.run([str(exe), str(xml), str(state), str(inputs), str(n), "1"],
                         capture_output=True, text=True, check=True)
    return float(res.stdout.split("us_per_step")[1].split()[0])


def fmpy_raw_us(unzip_dir: str, contact_model: str, acc: np.ndarray) -> float:
    """The loop through FMU2Slave's raw ``fmi2*`` functions with arrays built once."""
    md = read_model_description(unzip_dir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip_dir, modelIdentifier="SeatedHuman",
                    instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["contact_model"]], [enum_value("ContactModel", contact_model)])
    fmu.exitInitializationMode()
    vr_in = (fmi2ValueReference * 6)(*(vr[k] for k in INPUT_NAMES))
    vr_out = (fmi2ValueReference * len(outs))(*outs)
    u = np.ascontiguousarray(acc, dtype=np.float64)
    y = (fmi2Real * len(outs))()
    rows = [ctypes.cast(u.ctypes.data + k * u.strides[0], ctypes.POINTER(fmi2Real))
            for k in range(len(u))]
    c, n_out = fmu.component, len(outs)
    t0 = time.perf_counter()
    for k, row in enumerate(rows):
        fmu.fmi2SetReal(c, vr_in, 6, row)
        fmu.fmi2DoStep(c, k * 1e-3, 1e-3, 1)
        fmu.fmi2GetReal(c, vr_out, n_out, y)
    us = (time.perf_counter() - t0) / len(rows) * 1e6
    fmu.terminate()
    fmu.freeInstance()
    return us


def simulate_us(contact_model: str, acc: np.ndarray, repeat: int,
                parameters: dict | None = None) -> float:
    """``seatmodel.simulate`` per 1 ms step (``parameters``: e.g. posture and backrest
    support): (long - short run) / extra steps, best of ``repeat``."""
    from seatmodel.simulator import simulate

    n = acc.shape[0] + 1
    t = np.arange(n) * 1e-3
    u = np.vstack([acc, acc[-1:]])
    n_short = min(2001, n // 4)
    simulate(t[:n_short], u[:n_short], contact_model, parameters)  # model files and core, once
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(t, u, contact_model, parameters)
        t1 = time.perf_counter()
        simulate(t[:n_short], u[:n_short], contact_model, parameters)
        t2 = time.perf_counter()
        best = min(best, ((t1 - t0) - (t2 - t1)) / (n - n_short) * 1e6)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu")
    parser.add_argument("--seconds", type=float, default=35.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--models", nargs="*", default=list(CONTACT_MODELS))
    args = parser.parse_args(argv)
    if shutil.which("gcc") is None:
        raise SystemExit("bench_fmu needs gcc for its C hosts")
    acc = LabRun("MB_shear", "z", args.seconds).record()[1][:-1]  # an input per step
    n = acc.shape[0]
    print(f"{args.seconds:g} s of 0.3 m/s2 rms vertical input at 1 ms communication steps; "
          f"minimum of {args.repeat} runs; us per step (real-time factor)")
    print(f"{'model':12s} {'bare mj_step':>14s} {'C host':>14s} {'C/bare':>7s} "
          f"{'simulate':>14s} {'sim/C':>6s} {'fmpy raw':>14s} {'init default':>13s} "
          f"{'init 90 kg':>11s} {'init/1000 steps':>16s}")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        host, bare = compile_hosts(work)
        unzip_dir = extract(args.fmu, str(work / "fmu"))
        inputs = work / "inputs.f64"
        np.ascontiguousarray(acc, dtype="<f8").tofile(inputs)
        md = read_model_description(unzip_dir)
        vr_mass = next(v.valueReference for v in md.modelVariables if v.name == "body.mass")
        for cm in args.models:
            runs = [c_host(host, unzip_dir, cm, inputs, n) for _ in range(args.repeat)]
            init_default = min(r[0] for r in runs)
            host_us = min(r[1] for r in runs)
            init_other = min(c_host(host, unzip_dir, cm, inputs, 10, (vr_mass, 90.0))[0]
                             for _ in range(args.repeat))
            base = min(bare_us(bare, cm, inputs, n, work) for _ in range(args.repeat))
            raw = min(fmpy_raw_us(unzip_dir, cm, acc) for _ in range(args.repeat))
            sim = simulate_us(cm, acc, args.repeat)

            def cell(us: float) -> str:
                return f"{us:6.1f} ({1e3 / us:4.1f})"

            print(f"{cm:12s} {cell(base):>14s} {cell(host_us):>14s} {host_us / base:7.2f} "
                  f"{cell(sim):>14s} {sim / host_us:6.2f} {cell(raw):>14s} "
                  f"{init_default / 1e3:10.1f} ms {init_other / 1e3:8.0f} ms "
                  f"{init_default / (1000 * host_us):16.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
