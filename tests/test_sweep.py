"""``seatmodel sweep`` / ``seatmodel.sweep.run``: parameter studies on Dask.

The sweeps here are short (3 s of simulated time per lab case) and small (2 x 2), so the file
runs in a few minutes on 2 cores; most of it is cluster start-up.
"""

from __future__ import annotations

import csv
import json
import math
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from seatmodel import sweep
from seatmodel.analysis import peak, transmissibility
from seatmodel.studies import LAB_FS_HZ, LabRun, RideCase, ride_comfort, run_lab_fmu, run_ride

pytestmark = pytest.mark.integration

DURATION_S = 3.0
#: The 2 x 2 lab sweep: two backrest heights x two postures, vertical input (occupants
#: whose settled state ships with the FMU: no settling, 0.5 s per case).
SPEC_2X2 = {"case": {"kind": "lab", "duration": DURATION_S, "axis": "z", "rms": 0.3},
            "grid": {"backrest_support": ["low", "high"], "posture": ["erect", "slouched"]}}
CASES_2X2 = [(b, p) for b in ("low", "high") for p in ("erect", "slouched")]


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _lab_reference(fmu: Path, backrest: str, posture: str) -> dict[str, float]:
    """One lab case straight through the studies and analysis functions, in this process."""
    run = run_lab_fmu(fmu, LabRun("MB_shear", "z", DURATION_S, 0.3, 0,
                                  {"backrest_support": backrest, "posture": posture}))
    out = {}
    for seg in ("pelvis", "trunk", "head"):
        f, h, _ = transmissibility(run["seat.a_z"], run[f"{seg}.a_z"], LAB_FS_HZ)
        fp, gp = peak(f, h, (0.5, 12.0))
        out[f"{seg}.a_z.peak_gain"], out[f"{seg}.a_z.peak_hz"] = gp, fp
    return out


@pytest.fixture(scope="module")
def fmu(project_fmus) -> Path:
    return project_fmus["occupant"]


@pytest.fixture(scope="module")
def local_sweep(fmu, tmp_path_factory) -> Path:
    """The 2 x 2 sweep on a LocalCluster of 2 worker processes."""
    out = tmp_path_factory.mktemp("local_sweep")
    path = sweep.run(SPEC_2X2, out, workers=2, fmu=fmu, progress=False)
    assert path == out / "results.csv"
    return out


@contextmanager
def dask_cluster(tmp_path: Path, n_workers: int, nanny: bool = True):
    """A ``dask scheduler`` and ``n_workers`` ``dask worker`` processes on 127.0.0.1.

    Yields (scheduler address, worker Popen objects); everything is killed on exit. The
    workers run in their own folder, not the test's.
    """
    sched_file = tmp_path / "scheduler.json"
    procs = []
    log = open(tmp_path / "dask.log", "w")
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(sched_file)],
            stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path))
        deadline = time.monotonic() + 60
        while not sched_file.is_file() or not sched_file.read_text().strip():
            assert time.monotonic() < deadline, "dask scheduler did not start"
            assert procs[0].poll() is None, (tmp_path / "dask.log").read_text()
            time.sleep(0.2)
        time.sleep(0.2)  # the file is written in one go, but be safe about reading it
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        workers = []
        for i in range(n_workers):
            wdir = tmp_path / f"worker{i}"
            wdir.mkdir()
            workers.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--host", "127.0.0.1",
                 "--nthreads", "1", "--no-dashboard", "--name", f"w{i}",
                 "--local-directory", str(wdir), "--nanny" if nanny else "--no-nanny"],
                stdout=log, stderr=subprocess.STDOUT, cwd=wdir))
        procs += workers
        yield address, workers
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.kill()
        for p in procs:
            p.wait(timeout=30)
        log.close()


# --------------------------------------------------------------------------- the spec
def test_spec_full_factorial_columns_and_dotted_keys():
    spec = sweep.load_spec({"case": {"kind": "lab", "duration": 2},
                            "grid": {"body": {"mass": [60, 80]}, "posture": ["erect",
                                                                             "slouched"],
                                     "axis": ["x", "z"]}})
    cases = spec.cases()
    assert len(cases) == 8
    # the last grid name varies fastest; fixed settings and defaults follow the grid
    assert [dict(c.values)["axis"] for c in cases[:2]] == ["x", "z"]
    assert dict(cases[0].values) == {"body.mass": 60, "posture": "erect", "axis": "x",
                                     "kind": "lab", "duration": 2.0, "rms": 0.3, "seed": 0}
    assert spec.parameters == ["body.mass", "posture", "axis", "kind", "duration", "rms", "seed"]
    # metrics of both excitation axes, then error
    assert spec.columns[len(spec.parameters):] == [
        f"{s}.a_{a}.{m}" for a in "xz" for s in ("pelvis", "trunk", "head")
        for m in ("peak_gain", "peak_hz")] + ["error"]
    assert len({c.key for c in cases}) == 8
    ride = sweep.load_spec({"case": {"kind": "ride", "duration": 8, "road": {"class": "D"}},
                            "grid": {"vehicle.speed": [10.0, 20.0]}})
    assert ride.metrics == ["seat.a_z.a_w", "seat.a_z.vdv", "head.a_z.a_w", "head.a_z.vdv"]
    assert dict(ride.cases()[1].values)["road.class"] == "D"
    assert dict(ride.cases()[1].values)["road.seed"] == 0


@pytest.mark.parametrize("spec, match", [
    ({"case": {"duration": 2}}, "kind"),
    ({"case": {"kind": "lab"}, "grid": {"rms": 0.3}}, "non-empty list"),
    ({"case": {"kind": "lab", "rms": 0.3}, "grid": {"rms": [0.3]}}, "both in"),
    ({"case": {"kind": "lab"}, "grid": {"rms": [0.3, 0.3]}}, "twice"),
    ({"case": {"kind": "lab", "axis": "q"}}, "axis"),
    ({"case": {"kind": "lab", "duration": 1.0005}}, "1 ms"),
    ({"case": {"kind": "ride", "duration": 5}}, ">= 6"),
    ({"case": {"kind": "ride", "duration": 8, "axis": "z"}}, "setting of lab"),
    ({"case": {"kind": "lab", "duration": 8}, "grid": {"road.class": ["A"]}}, "setting of rides"),
    ({"case": {"kind": "lab"}, "table": {}}, "unknown table"),
])
def test_spec_errors_name_the_problem(spec, match):
    with pytest.raises(ValueError, match=match):
        sweep.load_spec(spec)


def test_spec_names_and_levels_are_checked_against_the_fmu(fmu):
    with pytest.raises(ValueError, match="'body.weight' is not a parameter of SeatedHuman"):
        sweep.check_spec(sweep.load_spec({"case": {"kind": "lab"},
                                          "grid": {"body.weight": [70.0]}}), fmu)
    with pytest.raises(ValueError, match="unknown item 'MB_glue'"):
        sweep.check_spec(sweep.load_spec({"case": {"kind": "lab"},
                                          "grid": {"contact_model": ["FE", "MB_glue"]}}), fmu)


# --------------------------------------------------------------------------- local cluster
def test_local_cluster_sweep_equals_the_cases_run_one_by_one(local_sweep, fmu):
    rows = _rows(local_sweep / "results.csv")
    assert [(r["backrest_support"], r["posture"]) for r in rows] == CASES_2X2
    for row, (backrest, posture) in zip(rows, CASES_2X2):
        assert row["error"] == ""
        assert (row["kind"], row["duration"], row["axis"], row["rms"], row["seed"]) == (
            "lab", "3.0", "z", "0.3", "0")
        ref = _lab_reference(fmu, backrest, posture)
        got = {k: float(row[k]) for k in ref}
        assert got == ref, (backrest, posture)  # exactly: the same computation, repr round-trip
    # the four cases really differ
    assert len({r["head.a_z.peak_gain"] for r in rows}) == 4


def test_summary_holds_the_main_effects_and_their_plot(local_sweep):
    rows = _rows(local_sweep / "results.csv")
    spec = sweep.load_spec(SPEC_2X2)
    effects = sweep.main_effects(spec, [list(r.values()) for r in rows])
    assert list(effects) == ["backrest_support", "posture"]
    for level, n, means in effects["backrest_support"]:
        sel = [r for r in rows if r["backrest_support"] == level]
        assert n == len(sel) == 2
        for m, v in means.items():
            assert v == pytest.approx(sum(float(r[m]) for r in sel) / 2, rel=1e-12)
    text = (local_sweep / "summary.md").read_text()
    assert "4 lab cases, 0 failed" in text
    mean_low = effects["backrest_support"][0][2]["head.a_z.peak_gain"]
    assert "| low | 2 | " in text and f"{mean_low:.4g}" in text
    png = local_sweep / "main_effects.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_complete_folder_runs_nothing_again(local_sweep, fmu, tmp_path):
    import shutil

    out = tmp_path / "again"
    shutil.copytree(local_sweep, out)
    before = (out / "results.csv").read_bytes()
    # nothing is missing: no cluster is even contacted (this address has no scheduler)
    sweep.run(SPEC_2X2, out, scheduler="tcp://127.0.0.1:9", fmu=fmu, progress=False)
    assert (out / "results.csv").read_bytes() == before


def test_parquet_holds_the_same_rows_typed(local_sweep):
    pq = pytest.importorskip("pyarrow.parquet")
    table = pq.read_table(local_sweep / "results.parquet").to_pylist()
    rows = _rows(local_sweep / "results.csv")
    assert [t["posture"] for t in table] == [r["posture"] for r in rows]
    assert [t["head.a_z.peak_gain"] for t in table] == [float(r["head.a_z.peak_gain"])
                                                       for r in rows]
    assert all(t["duration"] == DURATION_S and t["seed"] == 0 for t in table)


def test_two_sweeps_never_write_one_folder(fmu, tmp_path):
    with sweep._DirLock(tmp_path):
        with pytest.raises(RuntimeError, match="another sweep is writing"):
            sweep.run(SPEC_2X2, tmp_path, workers=1, fmu=fmu, progress=False)
    assert not (tmp_path / "results.csv").exists()


# --------------------------------------------------------------------------- dask cluster
def test_external_scheduler_and_worker_give_identical_rows(local_sweep, fmu, tmp_path):
    import hashlib
    import shutil

    from distributed import Client

    with dask_cluster(tmp_path, n_workers=1) as (address, _):
        # the FMU travels as bytes: its file is gone before the worker runs a case
        gone = tmp_path / "client_only" / "SeatedHuman.fmu"
        gone.parent.mkdir()
        shutil.copy(fmu, gone)
        plugin = sweep._FmuFiles({"occupant": (gone.name, gone.read_bytes())})
        digest = hashlib.sha256(gone.read_bytes()).hexdigest()
        shutil.rmtree(gone.parent)
        case = sweep.load_spec(SPEC_2X2).cases()[0]
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=120)
            client.register_plugin(plugin, name=plugin.name)
            row = client.submit(sweep._run_on_worker, case, plugin.name).result()

            def worker_copy(dask_worker):
                path = Path(dask_worker.plugins[plugin.name].paths["occupant"])
                return (str(path), dask_worker.local_directory,
                        hashlib.sha256(path.read_bytes()).hexdigest())

            (path, local_dir, copied), = client.run(worker_copy).values()
            client.unregister_worker_plugin(plugin.name)
        assert path.startswith(local_dir) and copied == digest and not gone.exists()
        assert Path(local_dir).is_relative_to(tmp_path / "worker0")
        assert row["error"] == "" and row["head.a_z.peak_gain"] > 1
        assert not Path(path).parent.exists()  # teardown removed the copy and extraction
        path = sweep.run(SPEC_2X2, tmp_path / "out", scheduler=address, workers=1, fmu=fmu,
                         progress=False)
    # one worker instead of two, another scheduler: the same file, byte for byte
    assert path.read_bytes() == (local_sweep / "results.csv").read_bytes()


def test_a_worker_loads_the_fmu_once_and_reuses_it_across_cases(fmu):
    """One worker runs cases one after the other, a failing one among them: it extracts the
    FMU once and resets one instance from case to case (a new one only after the failure),
    and every row, the error row included, is the row of that case run alone on a new
    instance."""
    import logging

    from distributed import Client, LocalCluster

    cases = sweep.load_spec(SPEC_2X2).cases()
    # 500 m/s2 rms: the input leaves the FMU's accepted range mid-run (fmi2Error)
    bad = sweep.load_spec({"case": {"kind": "lab", "duration": DURATION_S,
                                    "rms": 500.0}}).cases()[0]
    order = [cases[3], cases[0], bad, cases[1], cases[2]]
    plugin = sweep._FmuFiles({"occupant": (fmu.name, fmu.read_bytes())})
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.register_plugin(plugin, name=plugin.name)
        rows = [client.submit(sweep._run_on_worker, case, plugin.name, pure=False).result()
                for case in order]  # one at a time: this order on the worker

        def pool_counts(dask_worker):
            return dict(dask_worker.plugins[plugin.name].pool.counts)

        (counts,) = client.run(pool_counts).values()
        client.unregister_worker_plugin(plugin.name)
    assert counts == {"extractions": 1, "instantiations": 2, "resets": 3, "freed": 1}
    assert rows[2]["error"].startswith("FmuError: ") and "is outside" in rows[2]["error"]
    assert all(row["error"] == "" for k, row in enumerate(rows) if k != 2)
    for case, row in zip(order, rows):
        assert row == sweep.run_case(case, fmu), case  # exactly, the error text included


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_no_case(local_sweep, fmu, tmp_path):
    from distributed import Client

    with dask_cluster(tmp_path, n_workers=2, nanny=False) as (address, workers):
        victim = workers[1]
        killed = threading.Event()

        def kill_when_busy():
            with Client(address, timeout="30s") as client:
                client.wait_for_workers(2, timeout=120)
                deadline = time.monotonic() + 300
                while time.monotonic() < deadline:
                    busy = {a: ts for a, ts in client.processing().items() if ts}
                    names = {a: w["name"] for a, w in
                             client.scheduler_info()["workers"].items()}
                    if any(names.get(a) == "w1" for a in busy):
                        victim.send_signal(signal.SIGKILL)
                        killed.set()
                        return
                    time.sleep(0.05)

        killer = threading.Thread(target=kill_when_busy, daemon=True)
        killer.start()
        path = sweep.run(SPEC_2X2, tmp_path / "out", scheduler=address, workers=2, fmu=fmu,
                         progress=False)
        killer.join(timeout=30)
        assert killed.is_set() and victim.wait(timeout=30) == -signal.SIGKILL
        assert workers[0].poll() is None  # the other worker finished the sweep
    assert path.read_bytes() == (local_sweep / "results.csv").read_bytes()


# --------------------------------------------------------------------------- resume
def test_interrupted_sweep_resumes_without_losing_or_repeating_rows(fmu, tmp_path, capfd):
    spec = tmp_path / "spec.toml"
    # long enough that the interrupt lands mid-sweep: reused instances make a short case
    # take well under a second, and six 3 s cases were over before the signal arrived
    spec.write_text('[case]\nkind = "lab"\nduration = 10.0\n\n'
                    '[grid]\n"body.mass" = [60.0, 90.0]\n'
                    'rms = [0.1, 0.15, 0.2, 0.25, 0.3, 0.35]\n')
    out = tmp_path / "out"
    results = out / "results.csv"
    cmd = [sys.executable, "-m", "seatmodel", "sweep", str(spec), "--out", str(out),
           "--fmu", str(fmu)]
    # the sweep starts as from a terminal, SIGINT at its default: a test run started in the
    # background (``cmd &`` without job control) ignores SIGINT and its children inherit that
    proc = subprocess.Popen(cmd + ["--workers", "1"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 240
        while not (results.is_file() and results.read_text().count("\n") >= 2):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no row within 240 s"
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "run the same command again" in err
    first = _rows(results)
    assert 1 <= len(first) < 12, "the sweep was not interrupted halfway"
    # a kill in the middle of writing leaves a cut-off last line: it is dropped, rerun
    with open(results, "a") as fh:
        fh.write("90.0,0.3,lab,10.0,z,0,1.88")
    capfd.readouterr()
    sweep.run(spec, out, workers=2, fmu=fmu)
    err = capfd.readouterr().err
    assert "dropped 1 incomplete" in err
    assert f"12 cases: {len(first)} done, {12 - len(first)} to run" in err
    final = _rows(results)
    keys = [(r["body.mass"], r["rms"]) for r in final]
    assert keys == [(m, r) for m in ("60.0", "90.0")
                    for r in ("0.1", "0.15", "0.2", "0.25", "0.3", "0.35")]
    assert all(r["error"] == "" and float(r["head.a_z.peak_gain"]) > 1 for r in final)
    for row in first:  # the rows from before the interruption are kept as they were
        assert row in final


# --------------------------------------------------------------------------- failures
def test_a_failing_case_becomes_an_error_row_and_the_sweep_goes_on(fmu, tmp_path):
    spec = {"case": {"kind": "lab", "duration": 2.0}, "grid": {"body.mass": [200.0, 75.0]}}
    path = sweep.run(spec, tmp_path, workers=1, fmu=fmu, progress=False)
    bad, good = _rows(path)
    assert bad["body.mass"] == "200.0"
    # the FMU's error status and its log line, on one line, no temporary paths
    assert bad["error"].startswith("FmuError: ") and "fmi2SetReal" in bad["error"]
    assert "body.mass" in bad["error"] and "\n" not in bad["error"] and "/tmp" not in bad["error"]
    assert all(bad[m] == "" for m in sweep.load_spec(spec).metrics)
    assert good["error"] == "" and float(good["head.a_z.peak_gain"]) > 1
    assert "2 lab cases, 1 failed" in (tmp_path / "summary.md").read_text()
    assert "## Failed cases" in (tmp_path / "summary.md").read_text()


def test_run_case_turns_an_fmu_error_into_a_one_line_message(fmu):
    spec = sweep.load_spec({"case": {"kind": "lab", "duration": 2.0},
                            "grid": {"solver.dt": [0.05]}})
    row = sweep.run_case(spec.cases()[0], fmu)
    assert row["error"].startswith("FmuError:") and "solver.dt" in row["error"]
    assert "\n" not in row["error"]
    assert not any(m in row for m in spec.metrics)
    assert row["solver.dt"] == 0.05


# --------------------------------------------------------------------------- rides
@pytest.mark.slow
def test_ride_sweep_rows_are_the_iso2631_values_of_run_ride(project_fmus, tmp_path):
    spec = {"case": {"kind": "ride", "duration": 6.0, "vehicle.speed": 15.0},
            "grid": {"road.class": ["B", "D"]}}
    path = sweep.run(spec, tmp_path, workers=1, fmu=project_fmus["occupant"],
                     vehicle_fmu=project_fmus["vehicle"], progress=False)
    rows = _rows(path)
    assert [r["road.class"] for r in rows] == ["B", "D"]
    for row in rows:
        assert row["error"] == ""
        run = run_ride(str(project_fmus["vehicle"]), str(project_fmus["occupant"]),
                       RideCase(road_class=row["road.class"], speed_m_s=15.0, duration_s=6.0))
        table = {(r.position, r.signal): r for r in ride_comfort(run).rows
                 if r.quantity == "axis"}
        # to 1e-12, not to the bit: Dask's nanny starts workers with one OpenBLAS thread, and
        # one thread rounds the ride's numpy linear algebra differently from two (run_ride with
        # OPENBLAS_NUM_THREADS=1 gives the worker's value to the bit; 2.8e-13 apart, class B)
        for position, signal_name in (("seat", "seat.a_z"), ("head", "head.a_z")):
            ref = table[(position, signal_name)]
            assert float(row[f"{signal_name}.a_w"]) == pytest.approx(ref.a_w, rel=1e-12)
            assert float(row[f"{signal_name}.vdv"]) == pytest.approx(ref.vdv, rel=1e-12)
    # road class D is rougher than B (ISO 8608: 4x the amplitude)
    assert float(rows[1]["seat.a_z.a_w"]) > 2 * float(rows[0]["seat.a_z.a_w"])
    assert all(math.isfinite(float(r["head.a_z.vdv"])) for r in rows)
