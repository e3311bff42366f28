"""The C core of the FMU, for the Python API: one runtime.

:class:`Core` is one occupant in ``fmu_src/seated_human`` (settling, stepping, step
splitting, the instability check, the outputs), loaded with ctypes from a shared library
made of the FMU's model sources without an FMI glue (``core_api.c``). A wheel
carries the library, compiled at ``pip install`` (``seatmodel/_core/``, with the MuJoCo
version and the digest of the sources it was made of); where there is none or it does not
fit the installed mujoco and sources (an editable install, another MuJoCo), it is compiled on
first use with the same compiler flags as the FMU, linked to the libmujoco of the installed
mujoco package, and kept in the user's cache under a digest of its sources
(:func:`seatmodel.fmu.native_build.core_sources_digest`). ``SEATMODEL_CORE_LIB=PATH`` names a
ready library instead.

States are the FMU's model states (``sm_model_get_state``: the integration state, the last
step's sensors and the settled block), so a state moves between the Python API and the FMU
unchanged.
"""

from __future__ import annotations

import ctypes
import functools
import json
import os
import warnings
from pathlib import Path

import numpy as np

from .errors import SimulationError
from .interface import INPUT_NAMES, OUTPUT_NAMES, PARAMETERS
from .paths import cache_dir, package_dir

__all__ = ["Core", "check_parameter", "core_library", "write_packaged_core"]

CORE_NAME = "libseatcore.so"

SM_OK, SM_FAILED, SM_UNSTABLE, SM_MUJOCO_ERROR = 0, 1, 2, 3
_ERR_LEN = 2048
_P, _D, _SZ, _C = ctypes.c_void_p, ctypes.c_double, ctypes.c_size_t, ctypes.c_char_p
_DP = ctypes.POINTER(ctypes.c_double)
_SIGNATURES = {  # name: (result, arguments)
    "smc_n_inputs": (ctypes.c_int, []), "smc_n_outputs": (ctypes.c_int, []),
    "smc_n_parameters": (ctypes.c_int, []), "smc_mujoco_version": (_C, []),
    "smc_new": (_P, [_C, _DP, _P, _SZ, _P, _SZ, ctypes.POINTER(ctypes.c_int)]),
    "smc_from_text": (_P, [_C, _C, _C, _P, _SZ, _P, _SZ, ctypes.POINTER(ctypes.c_int)]),
    "smc_text": (_P, [_C, _DP, _P, _SZ]), "smc_free_text": (None, [_P]),
    "smc_free": (None, [_P]), "smc_xml": (_C, [_P]), "smc_origin": (_C, [_P]),
    "smc_time": (_D, [_P]), "smc_warnings": (None, [_P, _P, _SZ]),
    "smc_reset": (ctypes.c_int, [_P, _P, _SZ]), "smc_state_size": (_SZ, [_P]),
    "smc_get_state": (ctypes.c_int, [_P, _P, _SZ, _P, _SZ]),
    "smc_set_state": (ctypes.c_int, [_P, _P, _SZ, _P, _SZ]),
    "smc_outputs": (None, [_P, _DP]),
    "smc_outputs_of": (None, [_P, ctypes.c_longlong, ctypes.c_longlong, _DP, _DP, _DP]),
    "smc_check_inputs": (ctypes.c_int, [ctypes.c_longlong, _DP, _P, _SZ]),
    "smc_check_parameter": (ctypes.c_int, [_C, _D, _P, _SZ]),
    "smc_run": (ctypes.c_int, [_P, ctypes.c_longlong, _DP, _D, _DP,
                               ctypes.POINTER(ctypes.c_longlong), _P, _SZ]),
}


def _packaged_meta() -> dict:
    import mujoco

    from .fmu.native_build import core_sources_digest  # noqa: PLC0415 - hashes the sources

    return {"mujoco": mujoco.__version__, "sources_sha256": core_sources_digest()}


def write_packaged_core(folder: Path) -> Path:
    """Compile the core into ``folder`` for a wheel (RPATH to the mujoco package beside
    seatmodel's), with its metadata; returns the library's path."""
    from .fmu.native_build import compile_core  # noqa: PLC0415

    folder.mkdir(parents=True, exist_ok=True)
    so = compile_core(folder / CORE_NAME, rpath="$ORIGIN/../../mujoco")
    (folder / "core.json").write_text(json.dumps(_packaged_meta(), sort_keys=True) + "\n",
                                      encoding="utf-8")
    return so


def _library_path() -> Path:
    env = os.environ.get("SEATMODEL_CORE_LIB", "").strip()
    if env:
        return Path(env)
    packaged = package_dir() / "_core"
    try:
        meta = json.loads((packaged / "core.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        meta = None
    want = _packaged_meta()
    if meta == want and (packaged / CORE_NAME).is_file():
        return packaged / CORE_NAME
    from .fmu import native_build  # noqa: PLC0415 - the compiler, only to build the core

    path = cache_dir() / "core" / want["sources_sha256"][:24] / CORE_NAME
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        native_build.compile_core(path)
    return path


@functools.lru_cache(maxsize=1)
def core_library() -> ctypes.CDLL:
    """The core library, built if needed, with its functions' signatures set; checked
    against the Python tables (inputs, outputs, parameters)."""
    import mujoco  # noqa: F401 - its libmujoco is the one the core links (loaded first)

    lib = ctypes.CDLL(str(_library_path()))
    for name, (res, args) in _SIGNATURES.items():
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = res, args
    sizes = (lib.smc_n_inputs(), lib.smc_n_outputs(), lib.smc_n_parameters())
    if sizes != (len(INPUT_NAMES), len(OUTPUT_NAMES), len(PARAMETERS)):
        want = (len(INPUT_NAMES), len(OUTPUT_NAMES), len(PARAMETERS))
        raise ImportError(f"the core library's tables (inputs, outputs, parameters) {sizes} "
                          f"are not seatmodel's {want}")
    return lib


def check_parameter(name: str, value: float) -> None:
    """Raise ``ValueError`` with the FMU's words (its log message less "; rejected") if the
    FMU would reject parameter ``name`` set to ``value`` (an enumeration's: its integer)."""
    err = ctypes.create_string_buffer(_ERR_LEN)
    if core_library().smc_check_parameter(name.encode(), float(value), err, _ERR_LEN) != SM_OK:
        raise ValueError(err.value.decode(errors="replace"))


def _doubles(a: np.ndarray) -> ctypes.Array:
    return a.ctypes.data_as(_DP)


class Core:
    """One occupant in the C core; construct with :meth:`from_parameters` or
    :meth:`from_text`. Errors raise :class:`~seatmodel.errors.SimulationError` with the
    core's message; MuJoCo warnings become Python warnings."""

    def __init__(self, handle: int) -> None:
        self._lib = core_library()
        self._h = handle
        self._err = ctypes.create_string_buffer(_ERR_LEN)
        self._outputs = np.zeros(len(OUTPUT_NAMES))
        self.state_size = int(self._lib.smc_state_size(handle))
        self._warn()

    @classmethod
    def _make(cls, fn, *args, state: bytes | None) -> "Core":
        lib = core_library()
        err, code = ctypes.create_string_buffer(_ERR_LEN), ctypes.c_int(0)
        buf = state if state is not None else None
        h = fn(*args, buf, len(state) if state is not None else 0, err, _ERR_LEN,
               ctypes.byref(code))
        if not h:
            raise SimulationError(err.value.decode(errors="replace"))
        return cls(h)

    @classmethod
    def from_parameters(cls, resources: Path, parameters: np.ndarray,
                        state: bytes | None = None) -> "Core":
        """The FMU's model for ``parameters`` (the FMU's parameter table order) from
        ``resources/models`` (sm_model_new), or with the settled block of ``state``."""
        par = np.ascontiguousarray(parameters, dtype=float)
        return cls._make(core_library().smc_new, str(resources).encode(), _doubles(par),
                         state=state)

    @classmethod
    def from_text(cls, name: str, xml: str, output_program: str,
                  state: bytes | None = None) -> "Core":
        """The occupant compiled from the MJCF ``xml`` with ``output_program`` (a
        ``<base>.out`` text); settled here unless ``state`` holds its settled block."""
        return cls._make(core_library().smc_from_text, name.encode(), xml.encode(),
                         output_program.encode(), state=state)

    @staticmethod
    def model_text(resources: Path, parameters: np.ndarray) -> str:
        """The MJCF text :meth:`from_parameters` compiles (nothing compiled)."""
        lib = core_library()
        par = np.ascontiguousarray(parameters, dtype=float)
        err = ctypes.create_string_buffer(_ERR_LEN)
        p = lib.smc_text(str(resources).encode(), _doubles(par), err, _ERR_LEN)
        if not p:
            raise SimulationError(err.value.decode(errors="replace"))
        try:
            return ctypes.string_at(p).decode()
        finally:
            lib.smc_free_text(p)

    def __del__(self) -> None:
        h, self._h = getattr(self, "_h", None), None
        if h:
            self._lib.smc_free(h)

    def _warn(self) -> None:
        buf = ctypes.create_string_buffer(4096)
        self._lib.smc_warnings(self._h, buf, len(buf))
        for line in buf.value.decode(errors="replace").splitlines():
            warnings.warn(f"MuJoCo: {line}", RuntimeWarning, stacklevel=3)

    def _check(self, rc: int) -> None:
        self._warn()
        if rc != SM_OK:
            raise SimulationError(self._err.value.decode(errors="replace"))

    @property
    def xml(self) -> str:
        """The MJCF text the model was compiled from."""
        return self._lib.smc_xml(self._h).decode()

    @property
    def origin(self) -> str:
        """Where the settled state came from (the FMU's log line)."""
        return self._lib.smc_origin(self._h).decode()

    @property
    def time(self) -> float:
        """Model time since t = 0 (s)."""
        return float(self._lib.smc_time(self._h))

    def reset(self) -> None:
        """Back to the settled state at t = 0 with zero input."""
        self._check(self._lib.smc_reset(self._h, self._err, _ERR_LEN))

    def get_state(self) -> bytes:
        """The model state (the FMU's layout)."""
        buf = ctypes.create_string_buffer(self.state_size)
        self._check(self._lib.smc_get_state(self._h, buf, self.state_size, self._err, _ERR_LEN))
        return buf.raw

    def set_state(self, state: bytes) -> None:
        self._check(self._lib.smc_set_state(self._h, state, len(state), self._err, _ERR_LEN))

    def outputs(self) -> np.ndarray:
        """The contract outputs of the current state (a new array)."""
        self._lib.smc_outputs(self._h, _doubles(self._outputs))
        return self._outputs.copy()

    def outputs_of(self, posvel: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """The model's output program on sensor rows (..., nsensordata): ``posvel`` at a
        communication point, ``acc`` of the step before it; (..., len(OUTPUT_NAMES))."""
        sd = np.ascontiguousarray(posvel, dtype=float)
        ac = np.ascontiguousarray(np.broadcast_to(acc, sd.shape), dtype=float)
        nsd = sd.shape[-1]
        out = np.empty(sd.shape[:-1] + (len(OUTPUT_NAMES),))
        self._lib.smc_outputs_of(self._h, sd.size // nsd, nsd, _doubles(sd), _doubles(ac),
                                 _doubles(out))
        return out

    @staticmethod
    def check_inputs(inputs: np.ndarray) -> None:
        """Raise ``ValueError`` with the FMU's words for the first non-finite or out-of-range
        value of an input record (n, 6): ``sample k: input 'seat.a_x' ...``."""
        u = np.ascontiguousarray(inputs, dtype=float)
        err = ctypes.create_string_buffer(_ERR_LEN)
        if core_library().smc_check_inputs(len(u), _doubles(u), err, _ERR_LEN) != SM_OK:
            raise ValueError(err.value.decode(errors="replace"))

    def run(self, inputs: np.ndarray, dt_s: float, outputs: np.ndarray | None = None) -> int:
        """Hold each row of ``inputs`` (n, 6) for ``dt_s`` s in turn, writing the outputs
        after each step into ``outputs`` (n, len(OUTPUT_NAMES)) if given. Returns the
        number of steps done; raises ``ValueError`` for a bad input row (before its step)
        and :class:`SimulationError` when a step fails (the outputs of the steps done, the
        failing unstable one included, are written)."""
        u = np.ascontiguousarray(inputs, dtype=float)
        if u.ndim != 2 or u.shape[1] != len(INPUT_NAMES):
            raise ValueError(f"inputs must be (n, {len(INPUT_NAMES)}), got {u.shape}")
        if outputs is not None and (outputs.shape != (len(u), len(OUTPUT_NAMES))
                                    or not outputs.flags.c_contiguous
                                    or outputs.dtype != np.float64):
            raise ValueError("outputs must be a C-contiguous float64 (n, n_outputs) array")
        done = ctypes.c_longlong(0)
        rc = self._lib.smc_run(self._h, len(u), _doubles(u), float(dt_s),
                               _doubles(outputs) if outputs is not None else None,
                               ctypes.byref(done), self._err, _ERR_LEN)
        if rc == SM_FAILED and self._err.value.startswith(b"sample "):
            self._warn()
            raise ValueError(self._err.value.decode(errors="replace"))
        self._check(rc)
        return int(done.value)
