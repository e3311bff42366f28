"""The occupant model in time: settle, advance by any step, read the contract outputs.

:class:`Simulator` and :func:`simulate` run the FMU's own C core (:mod:`seatmodel.core`,
``fmu_src/seated_human``): the same code settles, steps, splits steps, checks the state and
computes the outputs for the Python API and for SeatedHuman.fmu, so both give the same
numbers bit for bit. Python builds the model (the MJCF, the parameter and output programs:
:mod:`seatmodel.fmu.model_files`) and checks the inputs.

Output timing. Position and velocity outputs (``d``, ``r``, ``omega``) are evaluated at the
communication point t_k. Acceleration and force outputs (``a``, ``alpha``, ``seat.F``,
``seat.M``, ``contact.*``) are those of the last physics step before t_k: the (constant)
acceleration and force of MuJoCo's semi-implicit Euler step that brought the state to t_k.
At t = 0 they are those of the settled state with zero input. Inputs are held constant over a
communication step (zero-order hold); a step that is not a whole number of physics steps
ends with one shorter physics step.

Settled states. Settling (14 s of simulated sinking into the cushions, then the reflex
setpoints frozen: ``settle`` in ``seated_human.c``) costs more than everything else before the
first step. The default occupant of each posture and backrest starts from the settled state
that ships with the package (as in the FMU), compiled from the scene's own text (the same
compiled model as the FMU's instantiated one), so it needs no parameter program either. Any other model's settled state is kept in a
user cache (:func:`settled_cache_dir`, by default ``~/.cache/seatmodel/settled``) under a
digest of its MJCF text, the core's sources (:func:`settled_key`), the MuJoCo version and the
machine type; a model met again starts from it, bit for bit the state settling produces.
``SEATMODEL_SETTLED_CACHE=0`` turns the cache off, ``SEATMODEL_SETTLED_CACHE=DIR`` puts it in
DIR; ``settled_cache=False`` skips it for one model.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
import platform
from pathlib import Path
from typing import Mapping

import mujoco
import numpy as np

from .config import ModelConfig, model_config
from .control import ModelTuning
from .core import Core
from .errors import SimulationError
from .interface import INPUT_NAMES, OUTPUT_NAMES
from .outputs import OutputProgram, restraint_actuators  # noqa: F401
from .parametric import at_defaults, parametric_model
from .paths import settled_cache_dir  # the cache's folder (seatmodel.paths), importable here
from .runtime import DISPLACEMENT_LIMIT_M, SENSOR_LIMIT, SETTLE_S  # noqa: F401 - re-exported
from .scene import build_scene

__all__ = ["DISPLACEMENT_LIMIT_M", "Result", "SENSOR_LIMIT", "SETTLE_S", "Simulator",
           "run_from_rest", "settled_cache_dir", "settled_key", "simulate"]

SETTLED_CACHE_MAX_FILES = 256
"""Most settled states kept in the cache; the least recently used ones go first."""
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


@functools.lru_cache(maxsize=1)
def _core_digest() -> str:
    from .fmu.native_build import core_sources_digest  # noqa: PLC0415 - hashes the sources

    return core_sources_digest()


def settled_key(xml: str) -> str:
    """Cache key of the settled state of the model compiled from ``xml`` (hex sha256): the
    text, the core that settles it, the MuJoCo version and the machine type."""
    h = hashlib.sha256()
    for part in (_core_digest(), mujoco.__version__, platform.machine(), xml):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def _prune(folder: Path, keep: int) -> None:
    try:
        files = sorted(folder.glob("*.state"), key=lambda p: p.stat().st_mtime)
    except OSError:
        return
    for old in files[:max(0, len(files) - keep)]:
        try:
            old.unlink()
        except OSError:
            pass


def _read_cached(path: Path | None) -> bytes | None:
    """The model state in a cache entry (the state, then the sha256 of it), or None."""
    if path is None:
        return None
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    state, digest = raw[:-32], raw[-32:]
    if len(state) < 24 or hashlib.sha256(state).digest() != digest:
        return None
    try:
        os.utime(path)  # recently used: kept longest by the pruning
    except OSError:
        pass
    return state


def _store_cached(path: Path | None, state: bytes) -> None:
    """Write a model state at t = 0 and its sha256 atomically; silently not at all where the
    cache cannot be written."""
    if path is None:
        return
    from .fmu.model_files import _atomic_write  # noqa: PLC0415

    try:
        _atomic_write(path, state + hashlib.sha256(state).digest())
    except OSError:
        return
    _prune(path.parent, SETTLED_CACHE_MAX_FILES)


class CoreOutputs:
    """The core's output program of one model as a function of sensor rows (for the linear
    model's output Jacobians): ``outputs(posvel, acc)``, rows (..., nsensordata) ->
    (..., len(OUTPUT_NAMES)); ``program`` the :class:`~seatmodel.outputs.OutputProgram`."""

    def __init__(self, core: Core, model: mujoco.MjModel) -> None:
        self._core, self._model = core, model

    def outputs(self, posvel: np.ndarray, acc: np.ndarray) -> np.ndarray:
        return self._core.outputs_of(posvel, acc)

    @functools.cached_property
    def program(self) -> OutputProgram:
        return OutputProgram.of(self._model)


class Simulator:
    """One occupant-on-seat model in the C core, settled at t = 0, advanced by communication
    steps.

    Parameters
    ----------
    parameters : mapping, optional
        FMU-named parameters (``contact_model``, ``body.mass`` ...); checked by
        :func:`seatmodel.config.model_config`. The model is the FMU's for these parameters
        (the same files, the same compiled text).
    xml : str, optional
        A ready MJCF of this configuration to run instead of the one generated from it (a
        variant made by editing :func:`seatmodel.scene.build_scene`'s MJCF, e.g. the
        tests' rigid-body limit); it must keep the scene's drive actuators and sensors.
    tuning : ModelTuning, optional
        Postural-control and compliance parameters; default: the shipped (calibrated) ones
        of the configuration (:func:`seatmodel.control.model_tuning`).
    settled_cache : bool
        Start from the settled-state cache (module docstring) if it holds this model, and
        store the state there after settling (default). False: settle unless the state
        ships with the package, store nothing. :attr:`settled_from_cache` tells whether
        the state was settled here (False) or not.

    :attr:`model` is the same MJCF compiled by the mujoco package (for the linear model and
    tools); :attr:`data` a ``mujoco.MjData`` of it holding the core's current state.
    """

    input_names = INPUT_NAMES
    output_names = OUTPUT_NAMES

    def __init__(self, parameters: Mapping[str, object] | None = None, *,
                 contact_model: str | None = None, xml: str | None = None,
                 config: ModelConfig | None = None, tuning: ModelTuning | None = None,
                 settled_cache: bool = True) -> None:
        from .fmu import model_files  # noqa: PLC0415 - the model files, with their builder

        self.config = config or model_config(parameters, contact_model)
        c = self.config
        names = (c.contact_model, c.posture, c.backrest_support)
        folder = settled_cache_dir() if settled_cache else None
        shipped = None
        if xml is None and tuning is None and at_defaults(c):
            # the default occupant: the scene's text, which compiles to the FMU's very model,
            # with the settled state that ships (no parameter program to fit in this process)
            scene_xml = build_scene(c).xml
            settled = model_files.shipped_settled(model_files.base_name(*names), scene_xml,
                                                  "scene_xml_sha256")
            if settled is not None:
                xml, shipped = scene_xml, model_files.state_from_settled(settled)
        if xml is None and tuning is None:  # the FMU's model for these parameters
            resources = model_files.resources_for(*names)
            params = model_files.parameter_array(c)
            self.xml = Core.model_text(resources, params)
            path = None if at_defaults(c) or folder is None else (
                folder / f"{settled_key(self.xml)}.state")
            cached = _read_cached(path)
            try:
                self._core = Core.from_parameters(resources, params, cached)
            except SimulationError:
                if cached is None:
                    raise
                cached = None  # a cache entry that does not fit: settle anew
                self._core = Core.from_parameters(resources, params)
        else:
            if xml is None:
                xml = (build_scene(c, tuning).xml if at_defaults(c) else
                       parametric_model(*names, tuning=tuning).xml(c))
            self.xml = xml
            path = folder / f"{settled_key(xml)}.state" if folder is not None else None
            cached = shipped if shipped is not None else _read_cached(path)
            program = OutputProgram.of(mujoco.MjModel.from_xml_string(xml)).text()
            try:
                self._core = Core.from_text(model_files.base_name(*names), xml, program, cached)
            except SimulationError:
                if cached is None:
                    raise
                cached = shipped = None  # a state that does not fit: settle anew
                self._core = Core.from_text(model_files.base_name(*names), xml, program)
        self.settled_origin = self._core.origin
        """Where the settled state came from (as the FMU logs it)."""
        base = model_files.base_name(*names)
        if shipped is not None:
            self.settled_origin = f"{base}.xml, settled state from {base}.settled"
        elif cached is not None:
            self.settled_origin = f"{base}.xml, settled state from the settled-state cache"
        self.settled_from_cache = cached is not None or "settled here" not in self.settled_origin
        if "settled here" in self.settled_origin:
            _store_cached(path, self._core.get_state())
        self.model = mujoco.MjModel.from_xml_string(self._core.xml)
        self._data = mujoco.MjData(self.model)
        self._drive = np.arange(6)
        self._h = float(self.model.opt.timestep)
        blocks = model_files.read_settled(model_files.settled_from_state(self._core.get_state()))
        if tuple(blocks["sizes"]) != (mujoco.mj_stateSize(self.model, STATE_SPEC),
                                      self.model.nu, self.model.nsensordata):
            raise AssertionError("the core's model and the mujoco package's differ")
        self._state0, self._ctrl0, self._bias, self._sd0 = (
            blocks[k] for k in model_files.SETTLED_BLOCKS)
        self.outmap = CoreOutputs(self._core, self.model)

    # -- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the settled state at t = 0 with zero input."""
        self._core.reset()

    @property
    def time(self) -> float:
        """Time since t = 0 (s)."""
        return self._core.time

    @property
    def data(self) -> mujoco.MjData:
        """A ``mujoco.MjData`` of :attr:`model` at the core's current state (its integration
        state, then ``mj_forward``); a copy: changing it does not change the simulation."""
        state = np.frombuffer(self._core.get_state(), dtype="<f8", offset=24)
        n = mujoco.mj_stateSize(self.model, STATE_SPEC)
        mujoco.mj_setState(self.model, self._data, state[:n].copy(), STATE_SPEC)
        mujoco.mj_forward(self.model, self._data)
        return self._data

    def get_state(self) -> bytes:
        """Complete state (the FMU's model state: integration state incl. actuator states
        and warm start, the last step's sensors, the settled block), bit-exact on restore."""
        return self._core.get_state()

    def set_state(self, state: bytes) -> None:
        """Restore a state of :meth:`get_state` (of this model)."""
        if len(state) != self._core.state_size:
            raise ValueError(f"state of {len(state)} bytes, this model's are "
                             f"{self._core.state_size}")
        self._core.set_state(bytes(state))

    # -- stepping ------------------------------------------------------------------------
    def advance(self, inputs: np.ndarray, dt_s: float) -> None:
        """Hold ``inputs`` (6 seat accelerations, contract order) for ``dt_s`` seconds.

        Advances by whole physics steps plus one shorter last step, so that the model
        time moves by exactly ``dt_s``. Raises ``ValueError`` for non-finite inputs, inputs
        beyond :data:`~seatmodel.interface.INPUT_LIMIT` (the core's check and words, as the
        FMU's) or a non-positive step (nothing is stepped then),
        :class:`SimulationError` when the physics becomes invalid.
        """
        u = np.asarray(inputs, dtype=float).reshape(-1)
        if u.shape != (6,):
            raise ValueError(f"inputs must have 6 values ({', '.join(INPUT_NAMES)}), "
                             f"got {np.shape(inputs)}")
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"step size must be positive and finite, got {dt_s}")
        try:
            self._core.run(u[None], dt_s)  # the core checks the values, in the FMU's words
        except ValueError as exc:
            raise ValueError(str(exc).removeprefix("sample 0: ")) from None

    def outputs(self) -> np.ndarray:
        """Current contract outputs, in :data:`OUTPUT_NAMES` order."""
        return self._core.outputs()

    def run(self, seat_acc: np.ndarray, dt_s: float) -> np.ndarray:
        """Hold each row of ``seat_acc`` (n, 6) for ``dt_s`` s in turn (checked as by
        :func:`simulate`); the outputs after each step (n, len(OUTPUT_NAMES))."""
        u = np.ascontiguousarray(seat_acc, dtype=float)
        _check_acc(u)
        out = np.empty((len(u), len(OUTPUT_NAMES)))
        self._core.run(u, dt_s, out)
        return out


class Result:
    """Time series of one simulation, addressed by contract names.

    ``result.time`` (s); ``result["head.a_x"]`` etc. for every output in
    :data:`OUTPUT_NAMES`, and the inputs ``result["seat.a_x"]`` ... as applied.
    """

    def __init__(self, time: np.ndarray, inputs: np.ndarray, outputs: np.ndarray,
                 config: ModelConfig) -> None:
        self.time = time
        self.inputs = inputs
        self.outputs = outputs
        self.config = config
        self._index = {n: i for i, n in enumerate(OUTPUT_NAMES)}
        self._in_index = {n: i for i, n in enumerate(INPUT_NAMES)}

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        if name in self._index:
            return self.outputs[:, self._index[name]]
        if name in self._in_index:
            return self.inputs[:, self._in_index[name]]
        raise KeyError(f"unknown variable {name!r}")

    def __contains__(self, name: str) -> bool:
        return name == "time" or name in self._index or name in self._in_index

    def keys(self) -> list[str]:
        return ["time", *INPUT_NAMES, *OUTPUT_NAMES]

    def to_structured(self) -> np.ndarray:
        """As a numpy structured array with ``time`` first (fmpy's result layout)."""
        names = self.keys()
        arr = np.empty(len(self.time), dtype=[(n, "f8") for n in names])
        for n in names:
            arr[n] = self[n]
        return arr

def _check_inputs(time: np.ndarray, seat_acc: np.ndarray) -> float:
    if time.ndim != 1 or time.size < 2:
        raise ValueError(f"time must be a 1-D array of at least 2 samples, got shape {time.shape}")
    if seat_acc.ndim != 2 or seat_acc.shape != (time.size, 6):
        raise ValueError(f"seat_acc must have shape (len(time), 6) = ({time.size}, 6) with columns "
                         f"{', '.join(INPUT_NAMES)}; got {seat_acc.shape}")
    if not np.all(np.isfinite(time)):
        raise ValueError("time contains NaN or Inf")
    _check_acc(seat_acc)
    steps = np.diff(time)
    dt = float(steps.mean())
    if not dt > 0 or np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise ValueError("time must be uniformly sampled and increasing")
    return dt


def _check_acc(seat_acc: np.ndarray) -> None:
    if seat_acc.ndim != 2 or seat_acc.shape[1] != 6:
        raise ValueError(f"seat_acc must have 6 columns ({', '.join(INPUT_NAMES)}); got "
                         f"{seat_acc.shape}")
    Core.check_inputs(seat_acc)  # values: the core's check, in the FMU's words


def simulate(time, seat_acc, contact_model: str = "MB_shear",
             parameters: Mapping[str, object] | None = None, *, xml: str | None = None,
             tuning: ModelTuning | None = None, settled_cache: bool = True) -> Result:
    """Run the occupant model on a seat acceleration record.

    Parameters
    ----------
    time : array (N,)
        Uniformly sampled time (s); the model starts settled at ``time[0]``.
    seat_acc : array (N, 6)
        Seat-base accelerations ``a_x, a_y, a_z`` (m/s2) and ``alpha_x, alpha_y, alpha_z``
        (rad/s2) in seat axes; sample k is held from ``time[k]`` to ``time[k+1]``.
    contact_model : {"MB_friction", "MB_shear", "FE"}
    parameters : dict, optional
        FMU-named parameters (``body.mass``, ``posture`` ...).
    xml : str, optional
        A ready MJCF of the configuration instead of the generated one (see
        :class:`Simulator`).
    tuning : ModelTuning, optional
        Calibration hook: other postural-control and compliance parameters.
    settled_cache : bool
        Use the settled-state cache (see :class:`Simulator`; the same numbers either way).

    Returns
    -------
    Result
        Outputs at every ``time`` sample with the FMU's names; the same numbers as the FMU
        driven with the same inputs at the same communication step.
    """
    time = np.asarray(time, dtype=float)
    seat_acc = np.asarray(seat_acc, dtype=float)
    dt = _check_inputs(time, seat_acc)
    sim = Simulator(parameters, contact_model=contact_model, xml=xml, tuning=tuning,
                    settled_cache=settled_cache)
    return _run(sim, time, seat_acc, dt)


def run_from_rest(sim: Simulator, time, seat_acc) -> Result:
    """:func:`simulate` on an existing :class:`Simulator`: back to its settled state of
    t = 0 (:meth:`Simulator.reset`), then the record, with the same numbers as
    :func:`simulate` of the same model (one settling serves several runs)."""
    time = np.asarray(time, dtype=float)
    seat_acc = np.asarray(seat_acc, dtype=float)
    dt = _check_inputs(time, seat_acc)
    sim.reset()
    return _run(sim, time, seat_acc, dt)


def _run(sim: Simulator, time: np.ndarray, seat_acc: np.ndarray, dt: float) -> Result:
    """Outputs at t = 0, then one core run of the record: sample k held for ``dt``."""
    out = np.empty((time.size, len(OUTPUT_NAMES)))
    out[0] = sim.outputs()
    sim._core.run(np.ascontiguousarray(seat_acc[:-1]), dt, out[1:])
    return Result(time.copy(), seat_acc.copy(), out, sim.config)
