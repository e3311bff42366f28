"""Parameter studies on Dask: the full factorial of a TOML spec, one row per case.

``seatmodel sweep SPEC.toml --out DIR`` and :func:`run` run every case of a study on a Dask
cluster (a :class:`dask.distributed.LocalCluster` by default, or an existing scheduler) and
write ``DIR/results.csv`` (one row per case: its parameter values, then its metrics),
``results.parquet`` (when pyarrow is installed), ``summary.md`` (main effects) and
``main_effects.png``.

The spec
--------
A TOML file (or the same mapping) with two tables::

    [case]                      # fixed settings
    kind = "lab"                # "lab": random input in one axis through SeatedHuman.fmu
    duration = 20.0             # s, simulated time per case (default 60)
    axis = "z"                  # lab: "x", "y" or "z" (default "z")
    rms = 0.3                   # lab: input rms, m/s2 (default 0.3)

    [grid]                      # the full factorial of these lists
    "body.mass" = [55.0, 75.0, 95.0]
    backrest_support = ["low", "high"]
    contact_model = ["MB_friction", "MB_shear", "FE"]

Grid names are SeatedHuman parameter names (``interface.md``) plus, for lab cases, ``axis``,
``rms`` and ``seed`` (the random signal's seed), for rides (``kind = "ride"``, VehicleRide +
SeatedHuman on an ISO 8608 road) ``road.class``, ``vehicle.speed`` and ``road.seed``. Any
of them can instead be fixed in ``[case]``. Dotted names may be quoted or written as TOML
dotted keys.

Cases and metrics
-----------------
A lab case is :func:`seatmodel.studies.run_lab_fmu`; its metrics are
``<output>.peak_gain`` and ``<output>.peak_hz``, the largest in-line transmissibility
(H1, :func:`seatmodel.analysis.transmissibility`) from ``seat.a_<axis>`` to
``pelvis/trunk/head.a_<axis>`` in 0.5-12 Hz (:func:`seatmodel.analysis.peak`; frequency
resolution 2/duration Hz). A ride is :func:`seatmodel.studies.run_ride` (two-way coupling);
its metrics are ``<signal>.a_w`` (m/s2) and ``<signal>.vdv`` (m/s^1.75) of ISO 2631-1 for
``seat.a_z`` and ``head.a_z`` (``Wk``, first 5 s discarded, as ``seatmodel ride``), so rides
need ``duration >= 6``. Metrics are computed on the worker; only the row travels back.

Seeds come from the case's parameters, never from the order of execution: a lab case's
signal uses its ``seed`` setting, a ride its ``road.seed`` (default 0 for both, the
reference experiments' and ``seatmodel ride``'s seed). By default every case of a study
therefore sees the same input (common random numbers: differences between rows come from
the parameters, not from the noise); put ``seed`` (``road.seed``) in ``[grid]`` for
replications. A case's row is the same whatever the cluster, the number of workers or what
ran before it in the same worker: an instance is reset to its start values before each case
and the case sets all its parameters again, and for both FMUs a reset instance gives the
same bits as a new one (tests/cosim/test_pool.py, tests/test_sweep.py).

How the FMU reaches the workers
-------------------------------
The client reads the FMU files and registers a worker plugin holding their bytes; the
scheduler hands it to every worker that is, or later becomes, part of the cluster
(a restarted worker included). Each worker writes the FMU files once into its own local
directory. Workers need seatmodel installed, no shared file system and no path of the client.

Each worker loads the FMUs once and reuses them across cases: the plugin holds a
:class:`seatmodel.cosim.harness.InstancePool`, so the worker reads each model description
and extracts each FMU once, and keeps its instances (one SeatedHuman, and for rides one
VehicleRide) from case to case: ``fmi2Reset``, then as for a new instance
``fmi2SetupExperiment``, ``fmi2EnterInitializationMode``, the case's parameters,
``fmi2ExitInitializationMode``.
SeatedHuman also keeps its compiled model when the next case has the same occupant
parameters (a reset to the settled state; no compiling and settling again). After a failed
case (an error status, an unstable step) its instances are freed and the next case
instantiates new ones, so a failure never leaks into another case's row. The plugin's
teardown (end of the sweep, or the worker closing) frees the instances and removes the files.

Failures, worker deaths and resume
----------------------------------
A case whose simulation or metrics raise (an FMU error status, an unstable model, NaN)
becomes a row with its one-line error message in ``error`` and empty metrics; the sweep goes
on. A worker that dies loses nothing: Dask runs its cases again on other workers; a case
that kills ``distributed.scheduler.allowed-failures`` (3) workers becomes an error row
(``KilledWorker``). Rows are appended to ``results.csv`` and flushed as cases finish. Run
again with the same ``--out DIR`` and only the missing cases run (a row cut short by a kill
is dropped and its case runs again); at the end of a run the file is rewritten in case order,
so it is the same file whatever the number of workers. Two sweeps never write one folder
(a lock file).
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import math
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from distributed import WorkerPlugin

if TYPE_CHECKING:
    from .cosim.harness import InstancePool

__all__ = ["KINDS", "SweepSpec", "Case", "load_spec", "check_spec", "run_case", "main_effects",
           "run"]

KINDS = ("lab", "ride")
#: Settings that are not FMU parameters of SeatedHuman, with their defaults, per kind.
LAB_SETTINGS: Mapping[str, Any] = MappingProxyType({"axis": "z", "rms": 0.3, "seed": 0})
RIDE_SETTINGS: Mapping[str, Any] = MappingProxyType({"road.class": "C", "vehicle.speed": 20.0,
                                                     "road.seed": 0})
DEFAULT_DURATION_S = 60.0
#: Lab: segments whose in-line transmissibility peak is reported; the band searched (Hz).
LAB_SEGMENTS = ("pelvis", "trunk", "head")
PEAK_BAND_HZ = (0.5, 12.0)
#: Ride: (comfort-table position, signal) pairs reported; rides discard this many seconds.
RIDE_SIGNALS = (("seat", "seat.a_z"), ("head", "head.a_z"))
RIDE_SKIP_S = 5.0
RESULTS_CSV = "results.csv"
ERROR_COLUMN = "error"
_MAX_ERROR_CHARS = 1000
#: One case at a time per worker process, even on workers started with several threads.
_CASE_LOCK = threading.Lock()


# --------------------------------------------------------------------------- the spec
@dataclass(frozen=True)
class Case:
    """One case of a sweep: its position in the factorial and its parameter values.

    ``values`` are (column, value) pairs in column order: the grid parameters, then the
    fixed settings (``kind``, ``duration`` in s, the kind's settings, fixed FMU parameters).
    """

    index: int
    kind: str
    duration_s: float
    values: tuple[tuple[str, Any], ...]

    @property
    def key(self) -> tuple[str, ...]:
        """The case's identity in ``results.csv``: its parameter values as written there."""
        return tuple(_text(v) for _, v in self.values)


@dataclass(frozen=True)
class SweepSpec:
    """A checked study spec (see the module docstring); build it with :func:`load_spec`."""

    kind: str
    duration_s: float
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    fixed: tuple[tuple[str, Any], ...]
    source: str = "<mapping>"

    @property
    def parameters(self) -> list[str]:
        """Parameter columns: grid names, then fixed settings."""
        return [n for n, _ in self.grid] + [n for n, _ in self.fixed]

    def setting(self, name: str) -> tuple[Any, ...]:
        """The levels of ``name`` (one level when it is fixed)."""
        for n, levels in self.grid:
            if n == name:
                return levels
        return (dict(self.fixed)[name],)

    @property
    def metrics(self) -> list[str]:
        """Metric columns, in order."""
        if self.kind == "lab":
            return [f"{seg}.a_{ax}.{m}" for ax in self.setting("axis") for seg in LAB_SEGMENTS
                    for m in ("peak_gain", "peak_hz")]
        return [f"{sig}.{m}" for _, sig in RIDE_SIGNALS for m in ("a_w", "vdv")]

    @property
    def columns(self) -> list[str]:
        """Every column of ``results.csv``: parameters, metrics, ``error``."""
        return self.parameters + self.metrics + [ERROR_COLUMN]

    def cases(self) -> list[Case]:
        """The full factorial, the last grid name varying fastest."""
        names = [n for n, _ in self.grid]
        out = []
        for i, combo in enumerate(itertools.product(*(levels for _, levels in self.grid))):
            out.append(Case(i, self.kind, self.duration_s,
                            tuple(zip(names, combo)) + self.fixed))
        return out


def _flatten(table: Mapping[str, Any], where: str, prefix: str = "") -> dict[str, Any]:
    """TOML dotted keys (``body.mass = ...``) become the flat FMU name ``"body.mass"``."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, where, name + "."))
        elif name in out:
            raise ValueError(f"[{where}] {name!r} is given twice")
        else:
            out[name] = v
    return out


def _is_scalar(v: Any) -> bool:
    return isinstance(v, (str, int, float, bool))


def _check_setting(kind: str, name: str, value: Any) -> None:
    """Check one value of a non-FMU setting (FMU parameters are checked against the FMU)."""
    if name == "axis" and value not in ("x", "y", "z"):
        raise ValueError(f"axis {value!r}: allowed 'x', 'y', 'z'")
    if name in ("rms", "vehicle.speed"):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and value > 0):
            unit = "m/s2" if name == "rms" else "m/s"
            raise ValueError(f"{name} = {value!r}: need a positive number ({unit})")
    if name in ("seed", "road.seed") and (isinstance(value, bool) or not isinstance(value, int)
                                          or value < 0):
        raise ValueError(f"{name} = {value!r}: need a non-negative integer")


def load_spec(spec: str | os.PathLike | Mapping[str, Any] | SweepSpec, *,
              duration: float | None = None) -> SweepSpec:
    """Read and check a study spec.

    Parameters
    ----------
    spec : path, mapping or SweepSpec
        A TOML file with ``[grid]`` and ``[case]`` tables, or the same as a mapping.
    duration : float, optional
        Simulated seconds per case, overriding ``[case] duration``.

    Returns
    -------
    SweepSpec

    Raises
    ------
    ValueError
        Unknown tables or kind, a grid entry that is not a non-empty list of distinct
        scalars, a name both in ``[grid]`` and ``[case]``, a setting of the other kind, a bad
        axis, rms, speed or seed, or a duration that is not a positive whole number of
        milliseconds (rides: at least 6 s).
    """
    import tomllib

    if isinstance(spec, SweepSpec):
        if duration is None:
            return spec
        source = spec.source
        spec = {"case": {**dict(spec.fixed), "duration": duration},
                "grid": {n: list(v) for n, v in spec.grid}}
    elif isinstance(spec, Mapping):
        source = "<mapping>"
    else:
        path = Path(spec)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ValueError(f"cannot read the spec {path}: {exc}") from None
        try:
            spec = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: not valid TOML: {exc}") from None
        source = path.name
    unknown = set(spec) - {"grid", "case"}
    if unknown:
        raise ValueError(f"unknown table(s) {', '.join(sorted(unknown))}; a spec has [grid] "
                         "and [case]")
    grid = _flatten(spec.get("grid", {}), "grid")
    case = _flatten(spec.get("case", {}), "case")
    kind = case.pop("kind", None)
    if kind not in KINDS:
        raise ValueError(f"[case] kind = {kind!r}: allowed {', '.join(map(repr, KINDS))}")
    dur = case.pop("duration", DEFAULT_DURATION_S)
    if duration is not None:
        dur = duration
    if isinstance(dur, bool) or not isinstance(dur, (int, float)) or not (
            math.isfinite(dur) and dur > 0):
        raise ValueError(f"duration = {dur!r}: need a positive number of seconds")
    if abs(dur * 1000.0 - round(dur * 1000.0)) > 1e-6:
        raise ValueError(f"duration = {dur!r} s is not a whole number of 1 ms steps")
    if kind == "ride" and dur < RIDE_SKIP_S + 1.0:
        raise ValueError(f"duration = {dur!r} s: rides need >= {RIDE_SKIP_S + 1.0:g} s (the "
                         f"first {RIDE_SKIP_S:g} s are discarded by the ISO 2631-1 evaluation)")
    if "duration" in grid or "kind" in grid:
        raise ValueError("kind and duration are [case] settings, not grid parameters")
    own, other = ((LAB_SETTINGS, RIDE_SETTINGS) if kind == "lab"
                  else (RIDE_SETTINGS, LAB_SETTINGS))
    both = sorted(set(grid) & set(case))
    if both:
        raise ValueError(f"{', '.join(both)} both in [grid] and in [case]")
    levels: list[tuple[str, tuple[Any, ...]]] = []
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"[grid] {name} must be a non-empty list of values (fixed values "
                             "go into [case])")
        if not all(_is_scalar(v) for v in values):
            raise ValueError(f"[grid] {name}: every level must be a number, string or bool")
        if len({_text(v) for v in values}) != len(values):
            raise ValueError(f"[grid] {name} lists a level twice: {values!r}")
        levels.append((name, tuple(values)))
    for name, value in case.items():
        if not _is_scalar(value):
            raise ValueError(f"[case] {name} must be a number, string or bool")
    for name in list(grid) + list(case):
        if name in other and name not in own:
            raise ValueError(f"{name} is a setting of {'rides' if kind == 'lab' else 'lab'} "
                             f"cases; {kind} cases take "
                             f"{', '.join(own)} and SeatedHuman parameters")
        for v in (grid[name] if name in grid else [case[name]]):
            _check_setting(kind, name, v)
    fixed: list[tuple[str, Any]] = [("kind", kind), ("duration", float(dur))]
    fixed += list(case.items())
    fixed += [(n, v) for n, v in own.items() if n not in grid and n not in case]
    return SweepSpec(kind, float(dur), tuple(levels), tuple(fixed), source)


def _fmu_parameters(path: str | os.PathLike) -> dict[str, Any]:
    from fmpy import read_model_description

    md = read_model_description(os.fspath(path))
    return {sv.name: sv for sv in md.modelVariables if sv.causality == "parameter"}


def check_spec(spec: SweepSpec, occupant_fmu: str | os.PathLike,
               vehicle_fmu: str | os.PathLike | None = None) -> None:
    """Check every parameter name and level of ``spec`` against the FMUs' model descriptions.

    Raises
    ------
    ValueError
        A name that is not a parameter of SeatedHuman (or, for ``road.class``, of
        VehicleRide), or a level the parameter does not accept (type, enumeration item).
    """
    from .cosim.harness import CoSimulation

    occupant = _fmu_parameters(occupant_fmu)
    vehicle = _fmu_parameters(vehicle_fmu) if vehicle_fmu is not None else {}
    settings = LAB_SETTINGS if spec.kind == "lab" else RIDE_SETTINGS
    for name in spec.parameters:
        if name in ("kind", "duration"):
            continue
        if name in settings:
            if name == "road.class" and "road.class" in vehicle:
                for v in spec.setting(name):
                    CoSimulation._coerce("vehicle", vehicle["road.class"], v)
            continue
        if name not in occupant:
            hint = ""
            if name in vehicle or name.split(".")[0] in ("road", "vehicle"):
                hint = (" (of VehicleRide, rides set road.class, road.seed and vehicle.speed, "
                        "as seatmodel.studies.run_ride does)")
            raise ValueError(f"{name!r} is not a parameter of SeatedHuman.fmu{hint}; its "
                             f"parameters: {', '.join(occupant)}; {spec.kind} settings: "
                             f"{', '.join(settings)}")
        for v in spec.setting(name):
            CoSimulation._coerce("occupant", occupant[name], v)


# --------------------------------------------------------------------------- one case
def _text(v: Any) -> str:
    """A value as written in results.csv (floats round-trip exactly)."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


_UNZIPDIR = re.compile(re.escape(tempfile.gettempdir()) + r"/cosim_[A-Za-z0-9_]+"
                       r"|(?:/[^\s/'\"|]+)*/cosim_[A-Za-z0-9_]+")


def _error_text(exc: BaseException) -> str:
    """One line: the exception's first line plus the FMU log's error lines, paths removed."""
    lines = str(exc).splitlines() or [""]
    parts = [f"{type(exc).__name__}: {lines[0].strip()}".rstrip(": ")]
    parts += [ln.strip() for ln in lines[1:]
              if ln.strip().startswith(("[Error]", "[Fatal]", "[Discard]"))]
    text = " | ".join(parts)
    # FMUs are extracted into folders named cosim_* (a fresh one per run, or one per worker
    # with a pool) wherever they are: keep rows deterministic
    text = _UNZIPDIR.sub("<unzipdir>", text)
    return text if len(text) <= _MAX_ERROR_CHARS else text[:_MAX_ERROR_CHARS - 3] + "..."


def _lab_metrics(case: Case, occupant_fmu: str, pool) -> dict[str, float]:
    from .analysis import peak, transmissibility
    from .studies import LAB_FS_HZ, LabRun, run_lab_fmu

    params = dict(case.values)
    for name in ("kind", "duration"):
        params.pop(name)
    axis, rms, seed = params.pop("axis"), params.pop("rms"), params.pop("seed")
    contact_model = params.pop("contact_model", "MB_shear")
    res = run_lab_fmu(occupant_fmu, LabRun(contact_model, axis, case.duration_s, float(rms),
                                           int(seed), params), pool=pool)
    x = res[f"seat.a_{axis}"]
    out = {}
    for seg in LAB_SEGMENTS:
        name = f"{seg}.a_{axis}"
        f, h, _ = transmissibility(x, res[name], LAB_FS_HZ)
        fp, gp = peak(f, h, PEAK_BAND_HZ)
        out[f"{name}.peak_gain"] = gp
        out[f"{name}.peak_hz"] = fp
    return out


def _ride_metrics(case: Case, occupant_fmu: str, vehicle_fmu: str, pool
                  ) -> dict[str, float]:
    from .studies import RideCase, ride_comfort, run_ride

    params = dict(case.values)
    for name in ("kind", "duration"):
        params.pop(name)
    road, speed, seed = params.pop("road.class"), params.pop("vehicle.speed"), \
        params.pop("road.seed")
    contact_model = params.pop("contact_model", "MB_shear")
    res = run_ride(vehicle_fmu, occupant_fmu,
                   RideCase(road_class=road, speed_m_s=float(speed), duration_s=case.duration_s,
                            seed=int(seed), contact_model=contact_model,
                            occupant_parameters=params), pool=pool)
    table = ride_comfort(res)
    out = {}
    for position, sig in RIDE_SIGNALS:
        rows = [r for r in table.rows
                if r.position == position and r.signal == sig and r.quantity == "axis"]
        if len(rows) != 1:
            raise ValueError(f"the comfort table has {len(rows)} rows for {sig} at "
                             f"{position}, expected 1")
        out[f"{sig}.a_w"] = float(rows[0].a_w)
        out[f"{sig}.vdv"] = float(rows[0].vdv)
    return out


def run_case(case: Case, occupant_fmu: str | os.PathLike,
             vehicle_fmu: str | os.PathLike | None = None, *,
             pool: InstancePool | None = None) -> dict[str, Any]:
    """Run one case in this process and return its row (column -> value).

    Metrics are floats and ``error`` is ""; when the case fails the row has no metrics and
    ``error`` holds a one-line message (exception type, message, the FMU log's error lines).
    With ``pool`` (:class:`seatmodel.cosim.harness.InstancePool`) the FMU instances are
    taken from it and given back (freed after a failure); the row is the same as without.
    """
    row: dict[str, Any] = dict(case.values)
    try:
        if case.kind == "lab":
            metrics = _lab_metrics(case, os.fspath(occupant_fmu), pool)
        else:
            if vehicle_fmu is None:
                raise ValueError("a ride needs VehicleRide.fmu")
            metrics = _ride_metrics(case, os.fspath(occupant_fmu), os.fspath(vehicle_fmu),
                                    pool)
        row.update(metrics)
        row[ERROR_COLUMN] = ""
    except Exception as exc:  # noqa: BLE001 - every failure of a case becomes its row
        row[ERROR_COLUMN] = _error_text(exc)
    return row


# --------------------------------------------------------------------------- workers
class _FmuFiles(WorkerPlugin):
    """Brings FMU files, as bytes, to every worker of the cluster (also workers that join
    later, e.g. restarted ones); each worker writes them once into its local directory and
    keeps an :class:`~seatmodel.cosim.harness.InstancePool` over them for its cases.

    ``files``: role (``"occupant"``, ``"vehicle"``) -> (file name, bytes).
    """

    idempotent = True

    def __init__(self, files: Mapping[str, tuple[str, bytes]]) -> None:
        self.files = dict(files)
        h = hashlib.sha256()
        for role in sorted(self.files):
            h.update(role.encode())
            h.update(self.files[role][1])
        self.digest = h.hexdigest()[:16]
        # one name per sweep: two sweeps sharing a cluster never remove each other's files
        self.name = f"seatmodel-sweep-fmus-{self.digest}-{os.urandom(4).hex()}"
        self.paths: dict[str, str] = {}
        self.directory: str | None = None
        self.pool: InstancePool | None = None

    def setup(self, worker) -> None:
        from .cosim.harness import InstancePool

        d = Path(worker.local_directory) / "seatmodel-sweep-fmus" / self.name
        d.mkdir(parents=True, exist_ok=True)
        for role, (filename, data) in self.files.items():
            path = d / filename
            tmp = path.with_name(path.name + ".part")
            tmp.write_bytes(data)
            os.replace(tmp, path)
            self.paths[role] = str(path)
        self.files = {}  # the worker keeps the file, not a second copy in memory
        self.directory = str(d)
        self.pool = InstancePool(d)

    def teardown(self, worker) -> None:
        if self.pool is not None:
            # a case still running (cancelled) keeps its instance until it ends; then freed
            self.pool.close()
        if self.directory:
            shutil.rmtree(self.directory, ignore_errors=True)


def _run_on_worker(case: Case, plugin_name: str) -> dict[str, Any]:
    """The Dask task: one case on this worker with the worker's copy of the FMUs."""
    from distributed import get_worker

    plugin = get_worker().plugins.get(plugin_name)
    if plugin is None or "occupant" not in getattr(plugin, "paths", {}):
        raise RuntimeError(f"worker has no FMU files (plugin {plugin_name} missing)")
    with _CASE_LOCK:
        return run_case(case, plugin.paths["occupant"], plugin.paths.get("vehicle"),
                        pool=plugin.pool)


# --------------------------------------------------------------------------- results file
class _Results:
    """``results.csv``: rows appended and flushed as cases finish, read back on resume."""

    def __init__(self, path: Path, spec: SweepSpec) -> None:
        self.path = path
        self.columns = spec.columns
        self.n_keys = len(spec.parameters)
        self.rows: dict[tuple[str, ...], list[str]] = {}
        self.dropped = 0
        self._fh = None

    def load(self) -> None:
        """Read the rows already there; drop a cut-off last row and duplicates."""
        if not self.path.is_file() or self.path.stat().st_size == 0:
            return
        raw = self.path.read_text(encoding="utf-8")
        complete = raw if raw.endswith("\n") else raw[: raw.rfind("\n") + 1]
        if complete != raw:
            self.dropped += 1
        records = list(csv.reader(io.StringIO(complete)))
        if records and records[0] != self.columns:
            raise ValueError(f"{self.path} was written for another study (columns "
                             f"{','.join(records[0])}); this spec's columns are "
                             f"{','.join(self.columns)}: use another --out")
        for rec in records[1:]:  # (nothing when even the header was cut off)
            if len(rec) != len(self.columns):
                self.dropped += 1
                continue
            key = tuple(rec[: self.n_keys])
            if key in self.rows:
                self.dropped += 1
                continue
            self.rows[key] = rec
        if self.dropped or not records:
            self.rewrite(list(self.rows.values()))

    def rewrite(self, records: Sequence[list[str]]) -> None:
        """Replace the file (atomically) by the header and ``records``."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(self.columns)
            w.writerows(records)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)

    def append(self, row: Mapping[str, Any]) -> list[str]:
        rec = [_text(row.get(c)) for c in self.columns]
        if self._fh is None:
            new = not self.path.is_file() or self.path.stat().st_size == 0
            self._fh = open(self.path, "a", encoding="utf-8", newline="")
            if new:
                csv.writer(self._fh, lineterminator="\n").writerow(self.columns)
        csv.writer(self._fh, lineterminator="\n").writerow(rec)
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.rows[tuple(rec[: self.n_keys])] = rec
        return rec

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


class _DirLock:
    """An exclusive lock on the output folder: two sweeps never write the same results."""

    def __init__(self, out: Path) -> None:
        self.path = out / ".sweep.lock"
        self._fh = None

    def __enter__(self) -> "_DirLock":
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            return self
        self._fh = open(self.path, "w")
        try:
            fcntl.flock(self._fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._fh.close()
            self._fh = None
            raise RuntimeError(f"another sweep is writing {self.path.parent}") from None
        return self

    def __exit__(self, *exc) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


# --------------------------------------------------------------------------- summary
def _number(text: str) -> float | None:
    try:
        x = float(text)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def main_effects(spec: SweepSpec, records: Sequence[Sequence[str]]
                 ) -> dict[str, list[tuple[str, int, dict[str, float | None]]]]:
    """The mean of each metric per level of each grid parameter with more than one level.

    Returns ``{parameter: [(level text, successful cases, {metric: mean or None}), ...]}``;
    failed cases and empty metrics are left out of the means.
    """
    cols = spec.columns
    err = cols.index(ERROR_COLUMN)
    out = {}
    for name, levels in spec.grid:
        if len(levels) < 2:
            continue
        j = cols.index(name)
        rows = []
        for level in levels:
            sel = [r for r in records if r[j] == _text(level) and not r[err]]
            means: dict[str, float | None] = {}
            for m in spec.metrics:
                k = cols.index(m)
                vals = [x for x in (_number(r[k]) for r in sel) if x is not None]
                means[m] = sum(vals) / len(vals) if vals else None
            rows.append((_text(level), len(sel), means))
        out[name] = rows
    return out


def _plot_main_effects(spec: SweepSpec, effects, path: Path) -> bool:
    from .plotting import _new_figure, _save

    metrics = [m for m in spec.metrics
               if any(means[m] is not None for rows in effects.values() for _, _, means in rows)]
    if not effects or not metrics:
        return False
    params = list(effects)
    fig = _new_figure((2.6 * len(params) + 0.8, 1.7 * len(metrics) + 0.8))
    # one y scale per metric: the effects of different parameters compare by eye
    axes = fig.subplots(len(metrics), len(params), squeeze=False, sharex="col", sharey="row")
    for i, m in enumerate(metrics):
        for j, p in enumerate(params):
            ax = axes[i][j]
            levels = [lv for lv, _, _ in effects[p]]
            ys = [means[m] if means[m] is not None else float("nan")
                  for _, _, means in effects[p]]
            ax.plot(range(len(levels)), ys, "o-", color="C0")
            ax.set_xticks(range(len(levels)), levels)
            ax.tick_params(labelsize=7)
            ax.ticklabel_format(axis="y", useOffset=False)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel(m, fontsize=7)
            if i == len(metrics) - 1:
                ax.set_xlabel(p, fontsize=8)
    fig.suptitle(f"Main effects: mean of each metric per level ({spec.source})", fontsize=9)
    _save(fig, path)
    return True


def _write_summary(spec: SweepSpec, records: Sequence[list[str]], out: Path) -> None:
    cols = spec.columns
    err = cols.index(ERROR_COLUMN)
    failed = [r for r in records if r[err]]
    effects = main_effects(spec, records)
    fixed = ", ".join(f"{n} = {_text(v)}" for n, v in spec.fixed)
    lines = [f"# Sweep {spec.source}: {len(records)} {spec.kind} cases, {len(failed)} failed", "",
             f"Fixed: {fixed}.", "",
             "Grid: " + "; ".join(f"{n}: {', '.join(_text(v) for v in lv)}"
                                  for n, lv in spec.grid) + ".", "",
             "`results.csv`: one row per case (parameters, then metrics, then `error`).", ""]
    if effects:
        lines += ["## Main effects", "",
                  "Mean of each metric over the successful cases at each level of a grid "
                  "parameter.", ""]
        for name, rows in effects.items():
            lines += [f"### {name}", "", "| " + name + " | cases | "
                      + " | ".join(spec.metrics) + " |",
                      "|---|---|" + "---|" * len(spec.metrics)]
            for level, n, means in rows:
                lines.append(f"| {level} | {n} | " + " | ".join(
                    "" if means[m] is None else f"{means[m]:.4g}" for m in spec.metrics) + " |")
            lines.append("")
        if _plot_main_effects(spec, effects, out / "main_effects.png"):
            lines += ["![main effects](main_effects.png)", ""]
    if failed:
        grid_cols = [cols.index(n) for n, _ in spec.grid]
        lines += ["## Failed cases", "", "| " + " | ".join(n for n, _ in spec.grid)
                  + " | error |", "|" + "---|" * (len(spec.grid) + 1)]
        for r in failed:
            msg = r[err].replace("|", "\\|")
            lines.append("| " + " | ".join(r[j] for j in grid_cols) + f" | {msg} |")
        lines.append("")
    (out / "summary.md").write_text("\n".join(lines), encoding="utf-8")


def _write_parquet(spec: SweepSpec, records: Sequence[list[str]], path: Path) -> bool:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    cols = spec.columns
    data: dict[str, list] = {c: [] for c in cols}
    by_key = {case.key: case for case in spec.cases()}
    for r in records:
        case = by_key.get(tuple(r[: len(spec.parameters)]))
        values = dict(case.values) if case is not None else {}
        for j, c in enumerate(cols):
            if c in spec.metrics:
                data[c].append(_number(r[j]) if r[j] else None)
            elif c in values and not isinstance(values[c], bool):
                data[c].append(values[c])
            else:
                data[c].append(r[j])
    # one type per column: levels mixing ints and floats become floats, others text
    for c in spec.parameters:
        kinds = {type(v) for v in data[c]}
        if kinds <= {int, float} and float in kinds:
            data[c] = [float(v) for v in data[c]]
        elif len(kinds) > 1:
            data[c] = [_text(v) for v in data[c]]
    pq.write_table(pa.table(data), path)
    return True


# --------------------------------------------------------------------------- the sweep
def _connect(scheduler: str | None, workers: int | None, log):
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        if workers:
            log(f"waiting for {workers} workers at {scheduler}")
            client.wait_for_workers(workers, timeout=600)
        info = client.scheduler_info().get("workers", {})
        if not info:
            log(f"no workers at {scheduler} yet: the cases wait until workers join")
        many = [w for w in info.values() if w.get("nthreads", 1) > 1]
        if many:
            log(f"note: {len(many)} worker(s) have several threads; a worker runs one case at "
                "a time: start workers with 'dask worker --nthreads 1 --nworkers N'")
        return client, None
    import logging

    n = workers or os.cpu_count() or 1
    # Ctrl-C in a terminal reaches the whole process group: the worker processes start with
    # SIGINT ignored, so only this process reacts (saves its rows, closes the cluster)
    # instead of every worker dying with a traceback.
    ignore = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if ignore else None
    try:
        with warnings.catch_warnings():
            # no dashboard; the scheduler's health endpoint takes a free port if 8787 is used
            warnings.filterwarnings("ignore", message="Port .* is already in use")
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        if ignore:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def run(spec: str | os.PathLike | Mapping[str, Any] | SweepSpec, out_dir: str | os.PathLike,
        scheduler: str | None = None, workers: int | None = None, *,
        fmu: str | os.PathLike | None = None, vehicle_fmu: str | os.PathLike | None = None,
        progress: bool = True, duration: float | None = None) -> Path:
    """Run every case of a study on Dask that ``out_dir`` does not hold yet.

    Parameters
    ----------
    spec : path, mapping or SweepSpec
        The study (see the module docstring and :func:`load_spec`).
    out_dir : path
        Output folder (created): ``results.csv``, ``results.parquet`` (with pyarrow),
        ``summary.md``, ``main_effects.png``. Rows already in its ``results.csv`` are kept
        and their cases not run again.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); default: a
        :class:`~dask.distributed.LocalCluster` of ``workers`` processes, closed at the end.
    workers : int, optional
        Local worker processes (default: the number of cores); with ``scheduler``, wait
        until that many workers are connected.
    fmu, vehicle_fmu : path, optional
        SeatedHuman.fmu and (rides) VehicleRide.fmu; default the checkout's ``build/fmu``.
    progress : bool
        A progress bar over cases (with the number of failed cases), on stderr.
    duration : float, optional
        Simulated seconds per case, overriding the spec's.

    Returns
    -------
    Path
        ``out_dir/results.csv``.

    Raises
    ------
    ValueError
        A bad spec, or ``out_dir`` holding the results of another study.
    RuntimeError
        Another sweep writing ``out_dir``, or cases that could not run for reasons outside
        the case (lost scheduler, a worker without the FMU); rerun to retry them.
    KeyboardInterrupt
        Passed on after the finished rows are saved and the local cluster is closed.
    """
    spec = load_spec(spec, duration=duration)
    from .fmu.project import find_fmu

    occupant = Path(fmu) if fmu is not None else find_fmu("SeatedHuman")
    vehicle = None
    if spec.kind == "ride":
        vehicle = Path(vehicle_fmu) if vehicle_fmu is not None else find_fmu("VehicleRide")
    for p in (occupant, vehicle):
        if p is not None and not p.is_file():
            raise FileNotFoundError(f"no FMU at {p}")
    check_spec(spec, occupant, vehicle)

    def log(msg: str) -> None:
        if progress:
            print(msg, file=sys.stderr, flush=True)

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cases = spec.cases()
    with _DirLock(out):
        results = _Results(out / RESULTS_CSV, spec)
        results.load()
        if results.dropped:
            log(f"{results.path}: dropped {results.dropped} incomplete or repeated row(s)")
        todo = [c for c in cases if c.key not in results.rows]
        known = {c.key for c in cases}
        stale = [k for k in results.rows if k not in known]
        if stale:
            log(f"note: {len(stale)} row(s) of {results.path} are not cases of this spec; kept")
        log(f"{len(cases)} cases: {len(cases) - len(todo)} done, {len(todo)} to run")
        problems: list[str] = []
        try:
            if todo:
                problems = _compute(todo, results, occupant, vehicle, scheduler, workers,
                                    progress, len(cases), log)
        finally:
            results.close()
        order = [results.rows[c.key] for c in cases if c.key in results.rows]
        order += [results.rows[k] for k in stale]
        results.rewrite(order)  # case order: the same file whatever ran where
        _write_parquet(spec, order, out / "results.parquet")
        _write_summary(spec, order, out)
        missing = len(cases) - sum(1 for c in cases if c.key in results.rows)
        if missing:
            raise RuntimeError(f"{missing} case(s) did not run ({'; '.join(problems[:3])}); "
                               f"run again with the same output folder to retry them")
    return results.path


def _compute(todo: Sequence[Case], results: _Results, occupant: Path, vehicle: Path | None,
             scheduler: str | None, workers: int | None, progress: bool, total: int,
             log) -> list[str]:
    """Run ``todo`` on the cluster, appending each row as it arrives; return problems."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker
    from tqdm import tqdm

    files = {"occupant": (occupant.name, occupant.read_bytes())}
    if vehicle is not None:
        files["vehicle"] = (vehicle.name, vehicle.read_bytes())
    plugin = _FmuFiles(files)
    err = results.columns.index(ERROR_COLUMN)
    failed = sum(1 for r in results.rows.values() if r[err])
    problems: list[str] = []
    client, cluster = _connect(scheduler, workers, log)
    bar = tqdm(total=total, initial=total - len(todo), desc="sweep", unit="case",
               disable=not progress, file=sys.stderr, dynamic_ncols=True)
    bar.set_postfix(failed=failed)
    futures = []
    try:
        client.register_plugin(plugin, name=plugin.name)
        start = time.perf_counter()
        of = {}
        for case in todo:
            fut = client.submit(_run_on_worker, case, plugin.name, retries=2,
                                key=f"seatmodel-case-{case.index}-{os.urandom(4).hex()}")
            of[fut.key] = case
            futures.append(fut)
        for fut in as_completed(futures):
            case = of[fut.key]
            try:
                row = fut.result()
            except KilledWorker:
                row = dict(case.values)
                row[ERROR_COLUMN] = ("KilledWorker: every worker that ran this case died "
                                     "(Dask's distributed.scheduler.allowed-failures reached)")
            except Exception as exc:  # noqa: BLE001 - not the case's fault: rerun later
                problems.append(f"case {case.index}: {_error_text(exc)}")
                continue
            rec = results.append(row)
            if rec[err]:
                failed += 1
                bar.set_postfix(failed=failed)
            bar.update(1)
        bar.close()
        log(f"ran {len(todo) - len(problems)} cases in {time.perf_counter() - start:.1f} s, "
            f"{failed} failed in all")
    finally:
        bar.close()
        try:
            try:
                if futures:
                    client.cancel(futures)
                client.unregister_worker_plugin(plugin.name)
            except Exception:  # noqa: BLE001 - never registered, or the cluster is gone
                pass
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return problems
