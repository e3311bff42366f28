"""Benchmark: the linear model against one simulated lab run, measured in the same run.

Times ``seatmodel.linearize`` plus the frequency response from the three translational seat
inputs to all 72 outputs (0.5-20 Hz, 200 points), next to one 60 s ``seatmodel.simulate`` run
of the same model (the random method's cost per axis).

``fresh``: a new Python process with an empty user cache (``SEATMODEL_CACHE``: no model files,
no settled states; the C core library already built, as after installation), timing the first
``linearize`` + frequency response of the default occupant, which starts from the settled
state that ships with the package, and then one 60 s ``simulate`` in the same process.
``warm``: this process, everything cached. The ratios are linear / simulate (target < 0.1).

    .venv/bin/python benchmarks/bench_linear.py [--contact-model MB_shear] [--repeat 3]

Not a test. On a loaded machine, set ``OPENBLAS_NUM_THREADS=1``: the linear algebra is small
and threads only contend.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def _best(fn, repeat: int, before=None) -> tuple[float, object]:
    """Best wall time of ``repeat`` calls of ``fn`` (``before()`` untimed before each)."""
    best, value = float("inf"), None
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


FRESH = """
import sys, time
import numpy as np
from seatmodel.interface import INPUT_NAMES
from seatmodel.linear import linearize
from seatmodel.simulator import simulate
from seatmodel.studies import LabRun
cm = sys.argv[1]
f = np.linspace(0.5, 20.0, 200)
t0 = time.perf_counter()
linearize(cm).select(inputs=INPUT_NAMES[:3]).frequency_response(f)
t1 = time.perf_counter()
t, acc = LabRun(cm, "z", 60.0).record()
t2 = time.perf_counter()
simulate(t, acc, cm)
t3 = time.perf_counter()
print(t1 - t0, t3 - t2)
"""


def fresh_process(cm: str) -> tuple[float, float]:
    """(first linearize + FRF, then simulate 60 s) in a new process with an empty cache."""
    import subprocess
    import sys

    from seatmodel.core import _library_path

    with tempfile.TemporaryDirectory(prefix="seatmodel-bench-fresh-") as tmp:
        env = dict(os.environ, SEATMODEL_CACHE=tmp, SEATMODEL_CORE_LIB=str(_library_path()))
        env.pop("SEATMODEL_SETTLED_CACHE", None)
        out = subprocess.run([sys.executable, "-c", FRESH, cm], env=env, check=True,
                             capture_output=True, text=True).stdout.split()
    return float(out[-2]), float(out[-1])


def main(argv: list[str] | None = None) -> int:
    from seatmodel.config import CONTACT_MODELS, ModelConfig

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact-model", default=ModelConfig().contact_model,
                        choices=CONTACT_MODELS)
    parser.add_argument("--repeat", type=int, default=1, help="best of N (default 1)")
    args = parser.parse_args(argv)
    return _run(args.contact_model, args.repeat)


def _run(cm: str, repeat: int) -> int:
    from seatmodel.interface import INPUT_NAMES, OUTPUT_NAMES
    from seatmodel.linear import linearize, linearize_mujoco, output_map_jacobians
    from seatmodel.scene import DRIVE_ACTUATORS
    from seatmodel.simulator import Simulator, simulate
    from seatmodel.studies import LabRun

    f = np.linspace(0.5, 20.0, 200)
    t, acc = LabRun(cm, "z", 60.0).record()

    def linear_total():
        model = linearize(cm).select(inputs=INPUT_NAMES[:3])
        return model, model.frequency_response(f)

    fresh = [fresh_process(cm) for _ in range(repeat)]
    t_lin_fresh = min(lin for lin, _ in fresh)
    t_sim_fresh = min(sim for _, sim in fresh)
    t_base, _ = _best(lambda: simulate(t, acc, cm), repeat)  # warm: the baseline
    t_settle, _ = _best(lambda: Simulator(contact_model=cm, xml=Simulator(contact_model=cm).xml,
                                          settled_cache=False), repeat)
    t_lin_warm, (model, h) = _best(linear_total, repeat)
    assert Simulator(contact_model=cm).settled_from_cache

    # the warm linear model's parts
    t_load, sim = _best(lambda: Simulator(contact_model=cm), repeat)
    m, d = sim.model, sim.data
    t_outj, outs = _best(lambda: output_map_jacobians(sim.outmap, d.sensordata.copy(),
                                                      OUTPUT_NAMES), repeat)
    drive = [m.actuator(name).id for name in DRIVE_ACTUATORS]
    t_fd, _ = _best(lambda: linearize_mujoco(m, d, drive, outs, input_names=INPUT_NAMES),
                    repeat)
    t_frf, _ = _best(lambda: model.frequency_response(f), repeat)

    def row(label: str, seconds: float, settling: str, ratio_to: float | None = None) -> str:
        text = f"  {label:<44} {seconds:8.3f} s  {seconds / t_base:7.4f}  settling {settling}"
        if ratio_to is not None:
            text += f"   (/ like for like {seconds / ratio_to:.4f})"
        return text

    print(f"contact model {cm}: {model.n_states} states, frequency response {h.shape} "
          f"(frequencies, outputs, inputs), best of {repeat}")
    print(f"  {'':<44} {'wall':>10}  {'/ base':>7}")
    print(row("simulate 60 s, warm (baseline)", t_base, "not included"))
    print(row("simulate 60 s, fresh process and cache", t_sim_fresh, "not included"))
    print(row("settling the occupant in the core", t_settle, "alone"))
    print(row("linearize + 3-axis FRF, fresh process and cache", t_lin_fresh, "shipped"))
    print(row("linearize + 3-axis FRF, warm", t_lin_warm, "not included"))
    print(row("  of which: Simulator from the cache", t_load, "not included"))
    print(row("  output-map Jacobians", t_outj, "-"))
    print(row("  mjd_transitionFD + state space", t_fd, "-"))
    print(row("  frequency response, 3 axes x 200", t_frf, "-"))
    print(f"  ratio first linearize (fresh) / simulate 60 s   {t_lin_fresh / t_base:8.4f}   "
          "(target < 0.1)")
    print(f"  ratio linear / simulate, warm / warm            {t_lin_warm / t_base:8.4f}   "
          "(target < 0.1)")
    print(f"  ratio against the 3-axis random method (3 warm runs) "
          f"{t_lin_warm / (3 * t_base):8.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
