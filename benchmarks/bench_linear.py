"""Benchmark: the linear model against one simulated lab run, measured in the same process.

Times ``seatmodel.linearize`` plus the frequency response from the three translational seat
inputs to all 72 outputs (0.5-20 Hz, 200 points), next to one 60 s ``seatmodel.simulate`` run
of the same model (the random method's cost per axis). Both start from the settled occupant,
and both take it from the settled-state cache (``seatmodel.simulator``) when it holds the model,
so every figure is given cold (empty cache: the 14 s of simulated settling included) and warm
(settled state loaded from the cache: settling not included). The cache used is a temporary
directory, emptied before each cold run; the user's cache is not touched.

The baseline is ``simulate`` 60 s with settling, as every run paid it before the cache; all
ratios are against that baseline measured in this run, and like with like (cold / cold,
warm / warm). Target: linear / simulate < 0.1.

    .venv/bin/python benchmarks/bench_linear.py [--contact-model MB_shear] [--repeat 3]

Not a test. On a loaded machine, set ``OPENBLAS_NUM_THREADS=1``: the linear algebra is small
and threads only contend.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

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


def main(argv: list[str] | None = None) -> int:
    from seatmodel.config import CONTACT_MODELS, ModelConfig

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact-model", default=ModelConfig().contact_model,
                        choices=CONTACT_MODELS)
    parser.add_argument("--repeat", type=int, default=1, help="best of N (default 1)")
    args = parser.parse_args(argv)
    cache = Path(tempfile.mkdtemp(prefix="seatmodel-bench-settled-"))
    os.environ["SEATMODEL_SETTLED_CACHE"] = str(cache)
    try:
        return _run(args.contact_model, args.repeat, cache)
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def _run(cm: str, repeat: int, cache: Path) -> int:
    from seatmodel.interface import INPUT_NAMES, OUTPUT_NAMES
    from seatmodel.linear import linearize, linearize_mujoco, output_map_jacobians
    from seatmodel.scene import DRIVE_ACTUATORS
    from seatmodel.simulator import Simulator, simulate
    from seatmodel.studies import LabRun

    def empty_cache() -> None:
        for p in cache.glob("*"):
            p.unlink()

    f = np.linspace(0.5, 20.0, 200)
    t, acc = LabRun(cm, "z", 60.0).record()

    def linear_total():
        model = linearize(cm).select(inputs=INPUT_NAMES[:3])
        return model, model.frequency_response(f)

    # baseline: simulate as it was before the cache (settling every time)
    t_base, _ = _best(lambda: simulate(t, acc, cm, settled_cache=False), repeat)
    t_settle, _ = _best(lambda: Simulator(contact_model=cm, settled_cache=False), repeat)
    t_sim_cold, _ = _best(lambda: simulate(t, acc, cm), repeat, before=empty_cache)
    t_lin_cold, _ = _best(linear_total, repeat, before=empty_cache)
    t_sim_warm, _ = _best(lambda: simulate(t, acc, cm), repeat)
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
    print(row("simulate 60 s, no cache (baseline)", t_base, "included"))
    print(row("  of which settling the occupant", t_settle, "alone"))
    print(row("simulate 60 s, cold cache", t_sim_cold, "included"))
    print(row("simulate 60 s, warm cache", t_sim_warm, "not included"))
    print(row("linearize + 3-axis FRF, cold cache", t_lin_cold, "included", t_sim_cold))
    print(row("linearize + 3-axis FRF, warm cache", t_lin_warm, "not included", t_sim_warm))
    print(row("  of which: Simulator from the cache", t_load, "not included"))
    print(row("  output-map Jacobians", t_outj, "-"))
    print(row("  mjd_transitionFD + state space", t_fd, "-"))
    print(row("  frequency response, 3 axes x 200", t_frf, "-"))
    print(f"  ratio linear / simulate, cold / cold   {t_lin_cold / t_sim_cold:8.4f}   "
          "(target < 0.1)")
    print(f"  ratio linear / simulate, warm / warm   {t_lin_warm / t_sim_warm:8.4f}   "
          "(target < 0.1)")
    print(f"  ratio against the 3-axis random method (3 warm runs) "
          f"{t_lin_warm / (3 * t_sim_warm):8.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
