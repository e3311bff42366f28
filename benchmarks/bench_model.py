"""Cost of the occupant model per 1 ms step: seatmodel.simulate vs a bare mj_step loop.

    python benchmarks/bench_model.py [--seconds 35] [--repeat 3] [--baseline XML]
                                     [--posture P --support S]

For each contact model, the same generated MJCF from the same settled state is run
(a) through ``seatmodel.simulate`` (the C core's batch run: physics steps and the output
program) and (b) through a bare Python loop of ``mujoco.mj_step`` with the same controls.
Printed: microseconds per step of each, their ratio, and real-time factors for a run of
``--seconds`` (35 s: the seed paper's case). The minimum over ``--repeat`` runs is reported
(the machine may be shared). ``--baseline XML`` also times the bare loop of another MJCF of
the same configuration (``benchmarks/data/MB_shear_2026-12-17.xml``: the default occupant's
MB_shear before its backrest came from FE's patch; ``MB_shear_erect_middle_2026-12-18.xml``:
erect / middle before its plates slid in-plane, with ``--posture erect --support middle``),
settled on its own, and prints MB_shear's cost against it. Not a test: no bound is asserted.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from seatmodel.config import CONTACT_MODELS
from seatmodel.simulator import Simulator
from seatmodel.studies import LabRun

from bench_fmu import simulate_us  # the same timing of simulate as bench_fmu's


def bare_loop_us(sim: Simulator, controls: np.ndarray) -> float:
    m, d = sim.model, sim.data
    sim.reset()
    t0 = time.perf_counter()
    for row in controls:
        d.ctrl[:] = row
        mujoco.mj_step(m, d)
    return (time.perf_counter() - t0) / len(controls) * 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=35.0, help="simulated time (s)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (minimum kept)")
    parser.add_argument("--models", nargs="*", default=list(CONTACT_MODELS))
    parser.add_argument("--baseline", help="MJCF whose bare loop is timed alongside")
    parser.add_argument("--posture", default="erect")
    parser.add_argument("--support", default="high", help="backrest support")
    args = parser.parse_args(argv)
    configuration = {"posture": args.posture, "backrest_support": args.support}
    t, acc = LabRun("MB_shear", "z", args.seconds).record()
    n = t.size
    print(f"{args.seconds:g} s of vertical random input at 1 ms, {args.posture} / {args.support}; "
          f"minimum of {args.repeat} runs")
    print(f"{'model':12s} {'simulate us/step':>17s} {'bare mj_step us/step':>21s} "
          f"{'ratio':>6s} {'RT factor simulate':>19s} {'RT factor bare':>15s}")
    results = {}
    for cm in args.models:
        sim = Simulator({"contact_model": cm, **configuration})
        controls = np.tile(sim._ctrl0, (n - 1, 1))
        controls[:, sim._drive] = acc[:-1] + sim._bias
        bare = min(bare_loop_us(sim, controls) for _ in range(args.repeat))
        # per step = (long run - short run) / (extra steps): model build and settling cancel
        best = simulate_us(cm, acc[:-1], args.repeat, configuration)
        results[cm] = (best, bare)
        print(f"{cm:12s} {best:17.1f} {bare:21.1f} {best / bare:6.2f} "
              f"{1e3 / best:19.1f} {1e3 / bare:15.1f}")
    if args.baseline:
        from pathlib import Path

        sim = Simulator({"contact_model": "MB_shear", **configuration},
                        xml=Path(args.baseline).read_text(), settled_cache=False)
        controls = np.tile(sim._ctrl0, (n - 1, 1))
        controls[:, sim._drive] = acc[:-1] + sim._bias
        base = min(bare_loop_us(sim, controls) for _ in range(args.repeat))
        print(f"baseline {Path(args.baseline).name}: bare mj_step {base:.1f} us/step")
        if "MB_shear" in results:
            print(f"MB_shear / baseline (bare loop): {results['MB_shear'][1] / base:.2f}")
    if "FE" in results and "MB_shear" in results:
        print(f"FE / MB_shear cost (simulate): {results['FE'][0] / results['MB_shear'][0]:.2f}; "
              f"(bare loop): {results['FE'][1] / results['MB_shear'][1]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
