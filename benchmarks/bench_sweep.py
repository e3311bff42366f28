"""Throughput of ``seatmodel sweep``: cases per minute on 1 and 2 local Dask workers.

    python benchmarks/bench_sweep.py [--cases 12] [--duration 20] [--repeat 2] [--fmu PATH]

The same study (``--cases`` lab cases of equal cost: the default occupant, z axis, one
random-signal seed per case, ``--duration`` s each) runs through :func:`seatmodel.sweep.run`
on a LocalCluster of 1 worker process, then of 2, each into a fresh output folder. The
clusters are started and warmed up (imports, one throw-away case per worker) before the
clock starts, so the figures are the sweep's own: submission, the FMU reaching the workers,
the cases, the rows written as they finish, and the summary with its plot. Printed: wall
time and cases per minute for each, and the scaling ratio (2 workers over 1; 2.0 is
perfect). The runs alternate between the two clusters and the best of ``--repeat`` runs of
each is kept (the machine may be shared). Not a test: no bound is asserted.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
import warnings
from pathlib import Path


def _warm(client, spec_one: dict, fmu: Path, root: Path, n: int) -> None:
    from seatmodel import sweep

    def imports() -> None:
        import fmpy  # noqa: F401
        import scipy.signal  # noqa: F401

        import seatmodel.analysis  # noqa: F401
        import seatmodel.cosim.harness  # noqa: F401
        import seatmodel.studies  # noqa: F401

    client.run(imports)
    # a few cases per worker, so each worker has paid its first FMU load
    spec = dict(spec_one, grid={"seed": [10_000 + k for k in range(2 * n)]})
    sweep.run(spec, root / f"warm{n}", scheduler=client.scheduler.address, fmu=fmu,
              progress=False)


def bench(spec: dict, fmu: Path, root: Path, repeat: int) -> dict[int, float]:
    """Best wall time (s) of the sweep on warm LocalClusters of 1 and of 2 processes.

    Both clusters live side by side (idle workers cost nothing) and the runs alternate
    (1, 2, 1, 2, ...), so a burst of other load on a shared machine does not hit only one.
    """
    import logging
    from contextlib import ExitStack

    from distributed import Client, LocalCluster

    from seatmodel import sweep

    best = {1: float("inf"), 2: float("inf")}
    with ExitStack() as stack:
        clusters = {}
        for w in best:
            cluster = stack.enter_context(LocalCluster(
                n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.ERROR))
            client = stack.enter_context(Client(cluster, set_as_default=False))
            _warm(client, spec, fmu, root, w)
            clusters[w] = cluster
        for r in range(repeat):
            for w, cluster in clusters.items():
                out = root / f"w{w}_r{r}"
                t0 = time.perf_counter()
                sweep.run(spec, out, scheduler=cluster.scheduler_address, fmu=fmu,
                          progress=False)
                best[w] = min(best[w], time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=12, help="cases in the study (even)")
    parser.add_argument("--duration", type=float, default=20.0, help="s simulated per case")
    parser.add_argument("--repeat", type=int, default=2,
                        help="runs per worker count, alternating (best kept)")
    parser.add_argument("--fmu", type=Path, default=None, help="SeatedHuman.fmu (build/fmu)")
    args = parser.parse_args(argv)

    import matplotlib  # noqa: F401 - imported before the clock, as in a warm process

    # two clusters side by side: the second scheduler's health endpoint takes another port
    warnings.filterwarnings("ignore", message="Port .* is already in use")

    from seatmodel.fmu.project import default_fmu_dir

    fmu = args.fmu or default_fmu_dir() / "SeatedHuman.fmu"
    spec = {"case": {"kind": "lab", "duration": args.duration, "axis": "z", "rms": 0.3},
            "grid": {"seed": list(range(args.cases))}}
    print(f"{args.cases} lab cases of {args.duration:g} s (MB_shear, default occupant), "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        wall = bench(spec, fmu, root, args.repeat)
        a, b = (root / "w1_r0" / "results.csv").read_bytes(), \
            (root / "w2_r0" / "results.csv").read_bytes()
    print("| workers | wall (s) | cases per minute |")
    print("|---|---|---|")
    for w, s in wall.items():
        print(f"| {w} | {s:.1f} | {args.cases / s * 60:.1f} |")
    print(f"scaling ratio (2 workers / 1): {wall[1] / wall[2]:.2f} (target >= 1.8)")
    print(f"results.csv identical for 1 and 2 workers: {a == b}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
