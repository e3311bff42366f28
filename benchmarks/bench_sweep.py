"""Throughput of ``seatmodel sweep``: cases per minute on 1 and 2 local Dask workers.

    python benchmarks/bench_sweep.py [--cases 12] [--duration 20] [--repeat 2]
                                     [--overhead-cases 4] [--fmu PATH]

Two parts, both printed with the machine's load average (the machine may be shared: other
processes' load depresses the scaling ratio, and the figures of a loaded machine say so).

1. Per-case cost, in this process, no Dask: the same ``--overhead-cases`` lab cases run on a
   new FMU instance each (what every case cost before workers reused their instance:
   extraction, loading, fmi2Instantiate) and on one reused instance
   (:class:`seatmodel.cosim.harness.InstancePool`: fmi2Reset), each split into setup (model
   description, extraction/instantiation or reset, initialization up to the first step)
   and simulation (stepping), the two alternating case by case. Two kinds of cases: the
   default occupant with one seed per case (SeatedHuman keeps its compiled model: a reset
   only), and one occupant mass per case (the model is compiled and the occupant settled
   in every case, with or without reuse). The reused instance's first case (extraction and
   instantiation) is reported on its own, not in the mean.
2. Throughput: the study (``--cases`` lab cases of equal cost: the default occupant, z axis,
   one random-signal seed per case, ``--duration`` s each) runs through
   :func:`seatmodel.sweep.run` on a LocalCluster of 1 worker process and of 2, each into a
   fresh output folder. Both clusters are started and warmed up (imports, a throw-away
   sweep) before the clock starts, and the warm-up time is printed. Each measured sweep
   includes all of the sweep's own costs: submission, the FMU reaching the workers as bytes,
   one extraction and instantiation per worker, the cases, the rows written as they finish,
   and the summary with its plot. The runs alternate between the clusters (1, 2, 1, 2, ...)
   and the best of ``--repeat`` runs of each is kept. Printed: wall time, the workers' CPU
   share (their CPU seconds over workers x wall: how much of its cores the sweep got on a
   shared machine), cases per minute,
   the scaling ratio (2 workers over 1; 2.0 is perfect; target >= 1.8 on 2 cores), the
   efficiency against part 1's per-case time, and whether every results.csv is the same
   file.

Not a test: no bound is asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import warnings
from pathlib import Path


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} (1, 5, 15 min; {os.cpu_count()} cores)"


def _case_cost(fmu: Path, run, pool) -> tuple[float, float, float]:
    """(wall, setup, stepping) seconds of ``run``."""
    from seatmodel.studies import run_lab_fmu

    t0 = time.perf_counter()
    res = run_lab_fmu(fmu, run, pool=pool)
    wall = time.perf_counter() - t0
    tm = res["timing"]
    return wall, tm["construction_s"] + tm["initialization_s"], tm["stepping_s"]


def overhead(fmu: Path, n: int, duration: float) -> dict[str, dict]:
    """Part 1: per-case setup and stepping, new instances against one reused instance."""
    from seatmodel.cosim.harness import InstancePool
    from seatmodel.studies import LabRun

    kinds = {
        "default occupant, one seed per case":
            [LabRun("MB_shear", "z", duration, 0.3, seed) for seed in range(n)],
        "one occupant mass per case":
            [LabRun("MB_shear", "z", duration, 0.3, 0, {"body.mass": 60.0 + 5.0 * k})
             for k in range(n)],
    }
    out = {}
    for kind, runs in kinds.items():
        # the first run of the process pays imports and the first load of the binary
        _case_cost(fmu, runs[0], None)
        fresh, reused = [], []
        with InstancePool() as pool:
            for run in runs:  # alternating: a burst of outside load hits both alike
                fresh.append(_case_cost(fmu, run, None))
                reused.append(_case_cost(fmu, run, pool))
            counts = dict(pool.counts)
        out[kind] = {"fresh": fresh, "first": reused[0], "reused": reused[1:],
                     "counts": counts}
    return out


def worker_work(fmu: Path, spec: dict, n: int) -> float:
    """Mean wall (s) of ``sweep.run_case`` on a reused instance over the study's first cases
    (the first, which extracts and instantiates, left out)."""
    from seatmodel import sweep
    from seatmodel.cosim.harness import InstancePool

    cases = sweep.load_spec(spec).cases()[: n + 1]
    walls = []
    with InstancePool() as pool:
        for case in cases:
            t0 = time.perf_counter()
            row = sweep.run_case(case, fmu, pool=pool)
            walls.append(time.perf_counter() - t0)
            if row["error"]:
                raise RuntimeError(f"case {case.index} failed: {row['error']}")
    return statistics.mean(walls[1:] or walls)


def _warm(client, spec_one: dict, fmu: Path, root: Path, n: int) -> float:
    from seatmodel import sweep

    def imports() -> None:
        import fmpy  # noqa: F401
        import scipy.signal  # noqa: F401

        import seatmodel.analysis  # noqa: F401
        import seatmodel.cosim.harness  # noqa: F401
        import seatmodel.studies  # noqa: F401

    t0 = time.perf_counter()
    client.run(imports)
    # a throw-away sweep of a few cases per worker: first binary load, first plot
    spec = dict(spec_one, grid={"seed": [10_000 + k for k in range(2 * n)]})
    sweep.run(spec, root / f"warm{n}", scheduler=client.scheduler.address, fmu=fmu,
              progress=False)
    return time.perf_counter() - t0


def bench(spec: dict, fmu: Path, root: Path, repeat: int) -> tuple[dict, dict, dict, dict]:
    """Part 2: best wall time (s) of the sweep on warm LocalClusters of 1 and of 2 processes.

    Both clusters live side by side (idle workers cost nothing) and the runs alternate
    (1, 2, 1, 2, ...), so a burst of other load on a shared machine does not hit only one.
    Returns (best wall per worker count, all walls, warm-up seconds per worker count, the
    workers' CPU share of each run: their CPU seconds over workers x wall, below 1 when
    other processes take the cores).
    """
    import logging
    from contextlib import ExitStack

    from distributed import Client, LocalCluster

    from seatmodel import sweep

    walls: dict[int, list[float]] = {1: [], 2: []}
    share: dict[int, list[float]] = {1: [], 2: []}
    warm: dict[int, float] = {}
    with ExitStack() as stack:
        clusters, clients = {}, {}
        for w in walls:
            cluster = stack.enter_context(LocalCluster(
                n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.ERROR))
            client = stack.enter_context(Client(cluster, set_as_default=False))
            warm[w] = _warm(client, spec, fmu, root, w)
            clusters[w], clients[w] = cluster, client
        for r in range(repeat):
            for w, cluster in clusters.items():
                out = root / f"w{w}_r{r}"
                cpu0 = clients[w].run(time.process_time)
                t0 = time.perf_counter()
                sweep.run(spec, out, scheduler=cluster.scheduler_address, fmu=fmu,
                          progress=False)
                wall = time.perf_counter() - t0
                cpu1 = clients[w].run(time.process_time)
                walls[w].append(wall)
                share[w].append(sum(cpu1[a] - cpu0[a] for a in cpu1) / (w * wall))
    return {w: min(v) for w, v in walls.items()}, walls, warm, share


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=12, help="cases in the study (even)")
    parser.add_argument("--duration", type=float, default=20.0, help="s simulated per case")
    parser.add_argument("--repeat", type=int, default=2,
                        help="runs per worker count, alternating (best kept)")
    parser.add_argument("--overhead-cases", type=int, default=4,
                        help="cases of each kind in the per-case cost part (0: skip it)")
    parser.add_argument("--fmu", type=Path, default=None, help="SeatedHuman.fmu (build/fmu)")
    args = parser.parse_args(argv)
    for name in ("cases", "repeat"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be at least 1")
    if args.overhead_cases < 0 or args.duration <= 0:
        parser.error("--overhead-cases must be >= 0 and --duration > 0")

    import matplotlib  # noqa: F401 - imported before the clock, as in a warm process

    # two clusters side by side: the second scheduler's health endpoint takes another port
    warnings.filterwarnings("ignore", message="Port .* is already in use")

    from seatmodel.fmu.project import default_fmu_dir

    fmu = args.fmu or default_fmu_dir() / "SeatedHuman.fmu"
    if not fmu.is_file():
        parser.error(f"no SeatedHuman.fmu at {fmu}: build it (python build_fmu.py) or pass "
                     "--fmu")
    print(f"bench_sweep: {_load()} at start")

    per_case = None
    if args.overhead_cases:
        n = args.overhead_cases
        print(f"\n## Per-case cost in one process ({n} lab cases of {args.duration:g} s per "
              "kind, MB_shear, z)\n")
        cost = overhead(fmu, n, args.duration)
        print("| cases | FMU instance | setup (s/case) | simulation (s/case) | wall (s/case) |")
        print("|---|---|---|---|---|")
        for kind, c in cost.items():
            for label, rows in (("new per case", c["fresh"]),
                                ("reused: first case", [c["first"]]),
                                (f"reused: cases 2-{n}", c["reused"])):
                if not rows:
                    continue
                wall, setup, step = (statistics.mean(col) for col in zip(*rows))
                print(f"| {kind} | {label} | {setup:.3f} | {step:.3f} | {wall:.3f} |")
            print(f"pool counts ({kind}): {c['counts']}")
        seeds = cost["default occupant, one seed per case"]
        saved = (statistics.mean(r[1] for r in seeds["fresh"])
                 - statistics.mean(r[1] for r in seeds["reused"] or [seeds["first"]]))
        print(f"setup removed by reuse (default occupant): {saved:.3f} s per case")

    spec = {"case": {"kind": "lab", "duration": args.duration, "axis": "z", "rms": 0.3},
            "grid": {"seed": list(range(args.cases))}}
    if args.overhead_cases:
        per_case = worker_work(fmu, spec, args.overhead_cases)
        print(f"a worker's work per case of the study below (seatmodel.sweep.run_case with a "
              f"reused instance: simulation and metrics), in this process: {per_case:.3f} s")
        print(f"{_load()} after part 1")
    print(f"\n## Throughput: {args.cases} lab cases of {args.duration:g} s (MB_shear, default "
          f"occupant, one seed per case), best of {args.repeat}\n")
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        best, walls, warm, share = bench(spec, fmu, root, args.repeat)
        files = {(root / f"w{w}_r{r}" / "results.csv").read_bytes()
                 for w in walls for r in range(args.repeat)}
    print("| workers | warm-up (s, excluded) | wall (s), each run | workers' CPU share, each "
          "run | best (s) | cases per minute | efficiency |")
    print("|---|---|---|---|---|---|---|")
    for w, s in best.items():
        eff = (f"{args.cases * per_case / w / s:.2f}" if per_case is not None else "")
        print(f"| {w} | {warm[w]:.1f} | {', '.join(f'{x:.1f}' for x in walls[w])} | "
              f"{', '.join(f'{x:.2f}' for x in share[w])} | {s:.1f} "
              f"| {args.cases / s * 60:.1f} | {eff} |")
    print("(CPU share: the workers' CPU seconds over workers x wall; below 1 when other "
          "processes take the cores, or when the client's own work is on the critical path)")
    if per_case is not None:
        print(f"(efficiency: {args.cases} cases x {per_case:.3f} s of a worker's work per case, "
              "over workers x wall)")
    print(f"scaling ratio (2 workers / 1): {best[1] / best[2]:.2f} (target >= 1.8)")
    print(f"results.csv identical in all {len(walls) * args.repeat} runs: {len(files) == 1}")
    print(f"{_load()} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
