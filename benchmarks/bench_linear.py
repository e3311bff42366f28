"""Benchmark: the linear model against one simulated lab run, measured in the same process.

Times ``seatmodel.linearize`` plus the frequency response from the three translational seat
inputs to all 72 outputs (0.5-20 Hz, 200 points), next to one 60 s ``seatmodel.simulate`` run
of the same model (the random method's cost per axis), and prints the ratio (target < 0.1).
Both start by settling the occupant (``Simulator``); that shared cost is timed on its own too.

    .venv/bin/python benchmarks/bench_linear.py [--contact-model MB_shear] [--repeat 3]

Not a test. On a loaded machine, set ``OPENBLAS_NUM_THREADS=1``: the linear algebra is small
and threads only contend.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _best(fn, repeat: int) -> tuple[float, object]:
    best, value = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def main(argv: list[str] | None = None) -> int:
    from seatmodel.excitation import lab_input, random_noise
    from seatmodel.interface import INPUT_NAMES
    from seatmodel.linear import linearize
    from seatmodel.simulator import Simulator, simulate

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact-model", default="MB_shear",
                        choices=["MB_friction", "MB_shear", "FE"])
    parser.add_argument("--repeat", type=int, default=1, help="best of N (default 1)")
    args = parser.parse_args(argv)
    cm = args.contact_model
    f = np.linspace(0.5, 20.0, 200)

    t_settle, _ = _best(lambda: Simulator(contact_model=cm), args.repeat)
    t_lin, model = _best(lambda: linearize(cm), args.repeat)
    translational = model.select(inputs=INPUT_NAMES[:3])
    t_frf, h = _best(lambda: translational.frequency_response(f), args.repeat)
    n = 60001
    t = np.arange(n) / 1000.0
    acc = lab_input(random_noise(60.001, 1000.0, rms=0.3, seed=0)[:n], "z")
    t_sim, _ = _best(lambda: simulate(t, acc, cm), args.repeat)

    linear_total = t_lin + t_frf
    print(f"contact model {cm}: {model.n_states} states, frequency response {h.shape} "
          f"(frequencies, outputs, inputs), best of {args.repeat}")
    print(f"  settle the occupant (Simulator)    {t_settle:8.3f} s   (inside both below)")
    print(f"  linearize                          {t_lin:8.3f} s")
    print(f"  frequency response, 3 axes x 200   {t_frf:8.3f} s")
    print(f"  linear model total                 {linear_total:8.3f} s")
    print(f"  simulate 60 s (one axis)           {t_sim:8.3f} s")
    print(f"  ratio linear / simulate            {linear_total / t_sim:8.3f}   (target < 0.1)")
    print(f"  ratio without the shared settling  "
          f"{(linear_total - t_settle) / (t_sim - t_settle):8.3f}")
    print(f"  ratio against the 3-axis random method (3 runs) "
          f"{linear_total / (3 * t_sim):8.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
