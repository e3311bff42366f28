"""A small fmpy-driven co-simulation master for FMI 2.0 co-simulation FMUs.

:class:`CoSimulation` loads any number of FMUs (each under an instance name),
applies parameters by name, connects outputs to inputs, steps all instances at
one fixed communication step and records chosen outputs.

Conventions
-----------
* Variables are addressed as ``"instance.variable"``; the instance name is the
  text before the first dot (instance names contain no dot), e.g.
  ``"vehicle.seat.a_z"``. The recorded result is a NumPy structured array with
  field ``time`` (s) first, then one float64 field ``"instance.variable"`` per
  recorded output, one row per communication point ``t0, t0 + h, ..., t_stop``.
* Connections join an output (source) to an input (target). ``auto_connect``
  joins equal variable names of opposite causality between different instances
  (all of them, or only the names listed); ``connections`` adds explicit
  ``(source, target)`` pairs. Every connection is checked before anything is
  instantiated: unknown instance or variable, wrong causality, type mismatch,
  declared units that differ, a target fed twice; the problem is raised as a
  :class:`ValueError` naming it.
* Stepping: ``"jacobi"`` sets every instance's inputs from the outputs at
  ``t_k``, then steps all; ``"gauss-seidel"`` steps the instances one after the
  other in ``order``, each fed with the newest outputs (those of the instances
  already stepped are at ``t_k+1``). After initialization the outputs are
  exchanged once, so the inputs at ``t0`` are consistent.
* Signals (:class:`Signal`) feed arrays into inputs: at each communication point
  ``t_k`` the input is set to the signal value at ``t_k`` (``"hold"``: the last
  sample at or before ``t_k``; ``"linear"``: linear interpolation; before the
  first / after the last sample the end values are held). The FMU then holds it
  over the step.
* FMU errors: an FMI call returning ``fmi2Error``/``fmi2Fatal``/``fmi2Discard``,
  or a log message of status error or worse, raises
  :class:`seatmodel.errors.FmuError` whose message carries that instance's log
  (collected through the fmi2 logger callback). All instances are terminated and
  freed, and extracted files removed, on :meth:`CoSimulation.close` (context
  manager exit).
* Reuse (``pool=``): a :class:`~seatmodel.cosim.pool.InstancePool` keeps, per process, each FMU extracted
  once (keyed by the SHA-256 of its file) and its instances alive between runs. A
  CoSimulation given a pool takes a kept instance of the same FMU and instance name
  (else instantiates one), brings it back to its start values with ``fmi2Reset``, then
  sets up the experiment exactly as a new instance (``fmi2SetupExperiment``,
  ``fmi2EnterInitializationMode``, parameters and start inputs,
  ``fmi2ExitInitializationMode``). On close an instance
  goes back to the pool (after ``fmi2Terminate``) only when the run finished without an
  error; after any failure it is freed, and the next run instantiates a new one. This is
  sound for FMUs whose ``fmi2Reset`` restores the state of a new instance (SeatedHuman:
  tests/fmu, bit-exact; VehicleRide: its native reset builds its model anew from the start
  values; both checked against fresh instances in tests/cosim/test_pool.py).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

# the instance pool (extracted FMUs and kept instances) is its own module; importable here
from seatmodel.cosim.pool import InstancePool, _free_slave, _new_slave
from seatmodel.errors import FmuError
from seatmodel.steps import whole_steps

__all__ = ["CoSimulation", "Connection", "InstancePool", "Signal", "simulate_system",
           "split_name"]

_METHODS = ("jacobi", "gauss-seidel")


def split_name(qualified: str) -> tuple[str, str]:
    """Split ``"instance.variable"`` at the first dot."""
    if not isinstance(qualified, str) or "." not in qualified:
        raise ValueError(f"expected 'instance.variable', got {qualified!r}")
    inst, var = qualified.split(".", 1)
    if not inst or not var:
        raise ValueError(f"expected 'instance.variable', got {qualified!r}")
    return inst, var


@dataclass(frozen=True)
class Connection:
    """An output of one instance feeding an input of another."""

    source_instance: str
    source: str
    target_instance: str
    target: str

    def __str__(self) -> str:
        return f"{self.source_instance}.{self.source} -> {self.target_instance}.{self.target}"


@dataclass(frozen=True)
class Signal:
    """Samples ``values`` (unit of the input) at ``time`` (s, increasing) fed to one input."""

    time: np.ndarray
    values: np.ndarray
    interpolation: str = "hold"

    def __post_init__(self) -> None:
        t = np.asarray(self.time, dtype=float).reshape(-1)
        v = np.asarray(self.values, dtype=float).reshape(-1)
        if t.size == 0 or t.shape != v.shape:
            raise ValueError(f"Signal: time and values need the same non-zero length, got "
                             f"{t.size} and {v.size}")
        if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)) or not np.all(np.isfinite(v)):
            raise ValueError("Signal: time must be finite and strictly increasing, values finite")
        if self.interpolation not in ("hold", "linear"):
            raise ValueError(f"Signal: interpolation {self.interpolation!r}; allowed: hold, linear")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", v)

    def at(self, t: float) -> float:
        """Signal value at ``t`` (s)."""
        if self.interpolation == "linear":
            return float(np.interp(t, self.time, self.values))
        k = int(np.searchsorted(self.time, t + 1e-12 * max(1.0, abs(t)), side="right")) - 1
        return float(self.values[max(k, 0)])


@dataclass
class _Instance:
    name: str
    path: str
    md: object
    variables: dict
    digest: str | None = None  # the FMU file's SHA-256 (runs with a pool)
    unzipdir: str | None = None  # this run's own extraction (runs without a pool)
    slave: "_Slave | None" = None  # seatmodel.cosim.pool._Slave
    fmu: object = None
    log: list = field(default_factory=list)
    failed: bool = False
    instantiated: bool = False
    initialized: bool = False
    # per-step plan
    out_names: list = field(default_factory=list)
    in_names: list = field(default_factory=list)


def _unit(sv) -> str | None:
    if getattr(sv, "unit", None):
        return sv.unit
    dt = getattr(sv, "declaredType", None)
    return getattr(dt, "unit", None) or None


class CoSimulation:
    """Fixed-step co-simulation of FMI 2.0 CS FMUs driven through ``fmpy.fmi2.FMU2Slave``.

    Parameters
    ----------
    fmus : mapping
        Instance name -> path of an ``.fmu`` file. The mapping order is the default
        stepping order.
    step_size : float
        Communication step (s), > 0.
    parameters : mapping, optional
        Instance name -> {variable name: value}. Real, Integer, Boolean values; an
        Enumeration takes an item name or its value. Parameters and inputs can be set.
    connections : sequence of (str, str), optional
        Explicit ``("src.output", "dst.input")`` pairs.
    auto_connect : bool or sequence of str, optional
        ``True``: connect all equal names of opposite causality between instances;
        a sequence: only those variable names; ``False``: none. Default: ``True``
        when ``connections`` is None, else ``False``.
    order : sequence of str, optional
        Stepping order (a permutation of the instance names).
    method : {"gauss-seidel", "jacobi"}
    record : sequence of str, optional
        ``"instance.variable"`` outputs to record; default: every output of every
        instance.
    signals : mapping, optional
        ``"instance.input"`` -> :class:`Signal`.
    start_time : float
        s.
    logging_on : bool
        Passed to ``fmi2Instantiate`` (lets FMUs that only log in debug mode report).
    pool : InstancePool, optional
        Take the instances from ``pool`` (FMUs extracted once per process, instances
        reset and reused across runs) and give them back on :meth:`close`; default: this
        simulation extracts and instantiates its own and frees them on close.

    Raises
    ------
    ValueError
        Before anything runs, naming the problem (unknown instance or variable,
        causality, type or unit mismatch, bad order or method).

    Examples
    --------
    >>> with CoSimulation({"vehicle": "VehicleRide.fmu", "occupant": "RigidOccupant.fmu"},
    ...                   step_size=1e-3, parameters={"vehicle": {"road.class": "C"}},
    ...                   record=["vehicle.seat.a_z"]) as sim:  # doctest: +SKIP
    ...     res = sim.run(10.0)
    >>> res["vehicle.seat.a_z"].std()  # doctest: +SKIP
    """

    def __init__(self, fmus: Mapping[str, str | os.PathLike], step_size: float, *,
                 parameters: Mapping[str, Mapping[str, float | int | bool | str]] | None = None,
                 connections: Sequence[tuple[str, str]] | None = None,
                 auto_connect: bool | Sequence[str] | None = None,
                 order: Sequence[str] | None = None,
                 method: str = "gauss-seidel",
                 record: Sequence[str] | None = None,
                 signals: Mapping[str, Signal] | None = None,
                 start_time: float = 0.0,
                 logging_on: bool = True,
                 pool: InstancePool | None = None) -> None:
        from fmpy import read_model_description

        clock = time.perf_counter()
        if not fmus:
            raise ValueError("no FMUs given")
        if not (np.isfinite(step_size) and step_size > 0):
            raise ValueError(f"step_size must be finite and > 0 s, got {step_size!r}")
        if method not in _METHODS:
            raise ValueError(f"unknown method {method!r}; allowed: {', '.join(_METHODS)}")
        self.step_size = float(step_size)
        self.method = method
        self.start_time = float(start_time)
        self.logging_on = bool(logging_on)
        if pool is not None and not isinstance(pool, InstancePool):
            raise ValueError(f"pool must be an InstancePool, got {type(pool).__name__}")
        if pool is not None and pool.closed:
            raise ValueError("pool: this InstancePool is closed")
        self.pool = pool
        self._closed = False
        self._ran = False
        self._completed = False
        self.timing: dict[str, float] = {}
        """Wall times (s): ``construction_s`` (reading the model descriptions, the checks),
        and of the run: ``instantiation_s`` (extracting and instantiating the FMUs, or
        resetting kept instances), ``initialization_s`` (the start of the run up to the
        first step, ``instantiation_s`` included), ``stepping_s``; and ``steps``."""
        self._instances: dict[str, _Instance] = {}
        for name, path in fmus.items():
            if not name or "." in name or not name.replace("_", "a").isalnum():
                raise ValueError(f"instance name {name!r} must be a non-empty identifier "
                                 "without dots")
            path = os.fspath(path)
            if not os.path.isfile(path):
                raise ValueError(f"instance {name!r}: FMU file {path!r} does not exist")
            digest, md = (pool.describe(path) if pool is not None
                          else (None, read_model_description(path)))
            if not md.fmiVersion.startswith("2.") or md.coSimulation is None:
                raise ValueError(f"instance {name!r}: {path} is not an FMI 2.0 co-simulation "
                                 f"FMU (fmiVersion {md.fmiVersion})")
            self._instances[name] = _Instance(name, path, md,
                                              {sv.name: sv for sv in md.modelVariables},
                                              digest=digest)

        self.order = tuple(order) if order is not None else tuple(self._instances)
        if sorted(self.order) != sorted(self._instances):
            raise ValueError(f"order {list(self.order)} must list each instance once: "
                             f"{list(self._instances)}")

        self.connections = self._resolve_connections(connections, auto_connect)
        self.parameters = self._check_parameters(parameters or {})
        self.signals = self._check_signals(signals or {})
        self.record = self._check_record(record)
        self._plan()
        self.timing["construction_s"] = time.perf_counter() - clock

    # ------------------------------------------------------------------ checks
    def _var(self, inst: str, var: str, role: str):
        if inst not in self._instances:
            raise ValueError(f"{role} '{inst}.{var}': unknown instance {inst!r}; instances: "
                             f"{', '.join(self._instances)}")
        sv = self._instances[inst].variables.get(var)
        if sv is None:
            raise ValueError(f"{role} '{inst}.{var}': instance {inst!r} "
                             f"({os.path.basename(self._instances[inst].path)}) has no "
                             f"variable {var!r}")
        return sv

    def _resolve_connections(self, explicit, auto) -> tuple[Connection, ...]:
        conns: list[Connection] = []
        if auto is None:
            auto = explicit is None
        if auto:
            only = None if auto is True else set(auto)
            names = list(self._instances)
            for a in names:
                for b in names:
                    if a == b:
                        continue
                    va, vb = self._instances[a].variables, self._instances[b].variables
                    for n, sv in va.items():
                        if sv.causality != "output" or n not in vb:
                            continue
                        if vb[n].causality == "input" and (only is None or n in only):
                            conns.append(Connection(a, n, b, n))
            if only is not None:
                missing = only - {c.source for c in conns}
                if missing:
                    raise ValueError(f"auto_connect: no output/input pair named "
                                     f"{', '.join(sorted(missing))} between the instances")
        for pair in explicit or ():
            if len(pair) != 2:
                raise ValueError(f"connection {pair!r} must be (source, target)")
            (si, sn), (ti, tn) = split_name(pair[0]), split_name(pair[1])
            conns.append(Connection(si, sn, ti, tn))
        seen: dict[tuple[str, str], Connection] = {}
        for c in conns:
            src = self._var(c.source_instance, c.source, "connection source")
            dst = self._var(c.target_instance, c.target, "connection target")
            if src.causality != "output":
                raise ValueError(f"connection {c}: source is a {src.causality}, not an output")
            if dst.causality != "input":
                raise ValueError(f"connection {c}: target is a {dst.causality}, not an input")
            if src.type != dst.type:
                raise ValueError(f"connection {c}: type mismatch {src.type} -> {dst.type}")
            if src.type != "Real":
                raise ValueError(f"connection {c}: only Real connections are supported, "
                                 f"got {src.type}")
            us, ud = _unit(src), _unit(dst)
            if us is not None and ud is not None and us != ud:
                raise ValueError(f"connection {c}: unit mismatch, source in {us!r}, target "
                                 f"in {ud!r}")
            key = (c.target_instance, c.target)
            if key in seen:
                raise ValueError(f"input '{c.target_instance}.{c.target}' is fed twice: by "
                                 f"{seen[key]} and by {c}")
            seen[key] = c
        return tuple(conns)

    def _check_parameters(self, parameters) -> dict[str, dict[str, tuple[str, object]]]:
        out: dict[str, dict[str, tuple[str, object]]] = {}
        for inst, values in parameters.items():
            if inst not in self._instances:
                raise ValueError(f"parameters for unknown instance {inst!r}; instances: "
                                 f"{', '.join(self._instances)}")
            out[inst] = {}
            for name, value in values.items():
                sv = self._var(inst, name, "parameter")
                if sv.causality not in ("parameter", "input"):
                    raise ValueError(f"'{inst}.{name}' is a {sv.causality}; only parameters "
                                     "and inputs can be set")
                out[inst][name] = (sv.type, self._coerce(inst, sv, value))
        return out

    @staticmethod
    def _coerce(inst: str, sv, value):
        where = f"'{inst}.{sv.name}' ({sv.type})"
        if sv.type == "Real":
            if isinstance(value, (bool, str)):
                raise ValueError(f"{where} needs a number, got {value!r}")
            x = float(value)
            if not np.isfinite(x):
                raise ValueError(f"{where} needs a finite number, got {value!r}")
            return x
        if sv.type == "Integer":
            if isinstance(value, (bool, str)) or int(value) != value:
                raise ValueError(f"{where} needs an integer, got {value!r}")
            return int(value)
        if sv.type == "Boolean":
            if not isinstance(value, (bool, np.bool_)) and value not in (0, 1):
                raise ValueError(f"{where} needs a bool, got {value!r}")
            return bool(value)
        if sv.type == "Enumeration":
            items = list(getattr(sv.declaredType, "items", None) or [])
            names = {it.name: int(it.value) for it in items}
            if isinstance(value, str):
                if value not in names:
                    raise ValueError(f"{where}: unknown item {value!r}; allowed: "
                                     f"{', '.join(f'{n} ({v})' for n, v in names.items())}")
                return names[value]
            if isinstance(value, bool) or int(value) != value or (
                    names and int(value) not in names.values()):
                raise ValueError(f"{where}: invalid value {value!r}; allowed: "
                                 f"{', '.join(f'{n} ({v})' for n, v in names.items())}")
            return int(value)
        if sv.type == "String":
            return str(value)
        raise ValueError(f"{where}: unsupported type")

    def _check_signals(self, signals) -> dict[tuple[str, str], Signal]:
        fed = {(c.target_instance, c.target) for c in self.connections}
        out = {}
        for qname, sig in signals.items():
            inst, var = split_name(qname)
            sv = self._var(inst, var, "signal target")
            if sv.causality != "input" or sv.type != "Real":
                raise ValueError(f"signal target '{qname}' must be a Real input, is a "
                                 f"{sv.type} {sv.causality}")
            if (inst, var) in fed:
                raise ValueError(f"signal target '{qname}' is already fed by a connection")
            if not isinstance(sig, Signal):
                raise ValueError(f"signal for '{qname}' must be a Signal, got {type(sig)}")
            out[(inst, var)] = sig
        return out

    def _check_record(self, record) -> tuple[tuple[str, str], ...]:
        if record is None:
            return tuple((i, n) for i, inst in self._instances.items()
                         for n, sv in inst.variables.items()
                         if sv.causality == "output" and sv.type == "Real")
        out = []
        for q in record:
            inst, var = split_name(q)
            sv = self._var(inst, var, "recorded variable")
            if sv.type != "Real":
                raise ValueError(f"recorded variable '{q}' is {sv.type}; only Real is recorded")
            out.append((inst, var))
        return tuple(out)

    # ------------------------------------------------------------------ plan
    def _plan(self) -> None:
        for inst in self._instances.values():
            outs = [c.source for c in self.connections if c.source_instance == inst.name]
            outs += [v for i, v in self.record if i == inst.name]
            inst.out_names = list(dict.fromkeys(outs))
            ins = [c.target for c in self.connections if c.target_instance == inst.name]
            ins += [v for (i, v) in self.signals if i == inst.name]
            inst.in_names = list(dict.fromkeys(ins))

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> "CoSimulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Terminate and free every instance; remove the extracted FMUs.

        With a pool: an instance of a run that finished without error goes back to the
        pool (terminated, to be reset by its next run); any other is freed.
        """
        if self._closed:
            return
        self._closed = True
        for inst in self._instances.values():
            if inst.instantiated:
                try:
                    if inst.initialized and not inst.failed:
                        inst.fmu.terminate()
                except Exception:  # noqa: BLE001 - closing anyway
                    inst.failed = True
                if self.pool is not None:
                    self.pool._release(inst.slave, self._completed and not inst.failed)
                else:
                    _free_slave(inst.slave)
                inst.slave = inst.fmu = None
                inst.instantiated = False
            if inst.unzipdir:
                shutil.rmtree(inst.unzipdir, ignore_errors=True)
                inst.unzipdir = None

    def log(self, instance: str) -> list[str]:
        """Log messages received from ``instance`` so far (``"[status] category: text"``)."""
        return list(self._instances[instance].log)

    def _raise(self, inst: _Instance, what: str, exc: Exception | None = None) -> None:
        inst.failed = True
        log = "\n".join(f"  {m}" for m in inst.log[-50:]) or "  (no log messages)"
        raise FmuError(f"instance {inst.name!r} ({os.path.basename(inst.path)}): {what}"
                       + (f": {exc}" if exc is not None else "")
                       + f"\nFMU log:\n{log}") from exc

    def _call(self, inst: _Instance, what: str, fn, *args):
        from fmpy.fmi1 import FMICallException
        try:
            res = fn(*args)
        except FMICallException as exc:
            self._raise(inst, what, exc)
        if inst.failed:
            self._raise(inst, f"{what} logged an error")
        return res

    def _instantiate(self, stop_time: float) -> None:
        from fmpy import extract

        clock = time.perf_counter()
        for inst in self._instances.values():
            key = (inst.digest, inst.name, self.logging_on)
            try:
                if self.pool is not None:
                    inst.slave = self.pool._acquire(inst.digest, inst.name, self.logging_on,
                                                    inst)
                else:
                    inst.unzipdir = extract(inst.path,
                                            tempfile.mkdtemp(prefix=f"cosim_{inst.name}_"))
                    inst.slave = _new_slave(key, inst.md, inst.unzipdir, inst.name,
                                            self.logging_on, inst)
            except Exception as exc:  # noqa: BLE001 - fmpy raises a bare Exception
                self._raise(inst, "fmi2Instantiate failed", exc)
            inst.fmu = inst.slave.fmu
            inst.instantiated = True
        self.timing["instantiation_s"] = time.perf_counter() - clock

        for inst in self._instances.values():
            f = inst.fmu
            self._call(inst, "fmi2SetupExperiment", f.setupExperiment, None, self.start_time,
                       stop_time)
            self._call(inst, "fmi2EnterInitializationMode", f.enterInitializationMode)
            inst.initialized = True
            for name, (typ, value) in self.parameters.get(inst.name, {}).items():
                vr = [inst.variables[name].valueReference]
                setter = {"Real": f.setReal, "Integer": f.setInteger,
                          "Enumeration": f.setInteger, "Boolean": f.setBoolean,
                          "String": f.setString}[typ]
                self._call(inst, f"setting {name} = {value!r}", setter, vr, [value])
            for (iname, var), sig in self.signals.items():
                if iname == inst.name:
                    self._call(inst, f"setting input {var}", f.setReal,
                               [inst.variables[var].valueReference], [sig.at(self.start_time)])
            self._call(inst, "fmi2ExitInitializationMode", f.exitInitializationMode)

    def _build_arrays(self) -> None:
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference
        pos = {}
        for inst in self._instances.values():
            n_out, n_in = len(inst.out_names), len(inst.in_names)
            inst.out_vr = (fmi2ValueReference * n_out)(
                *[inst.variables[n].valueReference for n in inst.out_names])
            inst.out_buf = (fmi2Real * n_out)()
            inst.out_view = np.ctypeslib.as_array(inst.out_buf) if n_out else np.zeros(0)
            inst.in_vr = (fmi2ValueReference * n_in)(
                *[inst.variables[n].valueReference for n in inst.in_names])
            inst.in_buf = (fmi2Real * n_in)()
            inst.in_view = np.ctypeslib.as_array(inst.in_buf) if n_in else np.zeros(0)
            pos[inst.name] = ({n: k for k, n in enumerate(inst.out_names)},
                              {n: k for k, n in enumerate(inst.in_names)})
        for inst in self._instances.values():
            groups: dict[str, tuple[list[int], list[int]]] = {}
            for c in self.connections:
                if c.target_instance == inst.name:
                    g = groups.setdefault(c.source_instance, ([], []))
                    g[0].append(pos[c.source_instance][0][c.source])
                    g[1].append(pos[inst.name][1][c.target])
            inst.gather = [(self._instances[s].out_view, np.array(si), np.array(di))
                           for s, (si, di) in groups.items()]
            inst.sig = [(sig, pos[inst.name][1][var]) for (i, var), sig in self.signals.items()
                        if i == inst.name]
        self._rec_src = [(self._instances[i].out_view, pos[i][0][v]) for i, v in self.record]

    # ------------------------------------------------------------------ stepping
    def _get(self, inst: _Instance) -> None:
        n = len(inst.out_names)
        if n:
            self._call(inst, "fmi2GetReal", inst.fmu.fmi2GetReal, inst.fmu.component,
                       inst.out_vr, n, inst.out_buf)

    def _set(self, inst: _Instance, t: float) -> None:
        n = len(inst.in_names)
        if not n:
            return
        view = inst.in_view
        for src, si, di in inst.gather:
            view[di] = src[si]
        for sig, k in inst.sig:
            view[k] = sig.at(t)
        self._call(inst, "fmi2SetReal", inst.fmu.fmi2SetReal, inst.fmu.component,
                   inst.in_vr, n, inst.in_buf)

    def _step(self, inst: _Instance, t: float) -> None:
        self._call(inst, f"fmi2DoStep(t={t:.9g}, h={self.step_size:.9g})",
                   inst.fmu.fmi2DoStep, inst.fmu.component, t, self.step_size, 1)

    def run(self, stop_time: float) -> np.ndarray:
        """Run from ``start_time`` to ``stop_time`` (s); return the recorded result.

        ``stop_time - start_time`` must be a whole number of communication steps
        (:func:`seatmodel.steps.whole_steps`: within 1e-9 of a step). A simulation object
        runs once.
        """
        if self._closed:
            raise ValueError("this CoSimulation is closed")
        if self._ran:
            raise ValueError("a CoSimulation runs once; create a new one")
        n_steps, whole = whole_steps(float(stop_time) - self.start_time, self.step_size)
        if n_steps < 1 or not whole:
            raise ValueError(f"stop_time - start_time = {stop_time - self.start_time!r} s is not "
                             f"a positive whole number of steps of {self.step_size!r} s")
        self._ran = True
        clock = time.perf_counter()
        self._instantiate(float(stop_time))
        self._build_arrays()
        insts = [self._instances[n] for n in self.order]
        t0, h = self.start_time, self.step_size
        # initial exchange at t0
        for inst in insts:
            self._get(inst)
        for inst in insts:
            self._set(inst, t0)
        for inst in insts:
            self._get(inst)
        rec = np.empty((n_steps + 1, 1 + len(self.record)))
        rec_src = self._rec_src

        def store(row: int, t: float) -> None:
            rec[row, 0] = t
            for j, (view, k) in enumerate(rec_src, start=1):
                rec[row, j] = view[k]

        store(0, t0)
        self.timing["initialization_s"] = time.perf_counter() - clock
        clock = time.perf_counter()
        jacobi = self.method == "jacobi"
        for k in range(n_steps):
            t = t0 + k * h
            if jacobi:
                for inst in insts:
                    self._set(inst, t)
                for inst in insts:
                    self._step(inst, t)
                for inst in insts:
                    self._get(inst)
            else:
                for inst in insts:
                    self._set(inst, t)
                    self._step(inst, t)
                    self._get(inst)
            store(k + 1, t0 + (k + 1) * h)
        self.timing["stepping_s"] = time.perf_counter() - clock
        self.timing["steps"] = n_steps
        self._completed = True
        names = ["time"] + [f"{i}.{v}" for i, v in self.record]
        out = np.empty(n_steps + 1, dtype=[(n, "f8") for n in names])
        for j, n in enumerate(names):
            out[n] = rec[:, j]
        return out


def _simulate_here(fmus, stop_time, step_size, kwargs):
    with CoSimulation(fmus, step_size, **kwargs) as sim:
        return sim.run(stop_time)


def simulate_system(fmus: Mapping[str, str | os.PathLike], stop_time: float, step_size: float,
                    *, isolated: bool = False, **kwargs) -> np.ndarray:
    """Build a :class:`CoSimulation`, run it to ``stop_time`` (s), close it, return the result.

    ``kwargs`` are those of :class:`CoSimulation`. With ``isolated=True`` the run happens
    in a fresh (spawned) Python process. Use it for pythonfmu FMUs with many variables:
    with pythonfmu 0.7.0 a second instance of such an FMU in one process (after the first
    was freed, or beside it) crashes or hangs in ``fmi2Instantiate``.
    """
    if not isolated:
        return _simulate_here(fmus, stop_time, step_size, kwargs)
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1,
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_simulate_here, dict(fmus), stop_time, step_size, kwargs).result()
