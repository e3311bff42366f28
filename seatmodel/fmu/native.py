"""The FMU binary's native step path for a MuJoCo :class:`~seatmodel.simulator.Simulator`.

The FMU bridge (``fmu_src/native/fmu_kernel.h``) can set inputs, advance the model and read
outputs without entering Python, when the slave describes its buffers and its model's step
in a kernel: two C structures mirrored here with ctypes. :func:`simulator_program` fills
the model part for a :class:`Simulator`: its MuJoCo model and data (``_address``), the
libmujoco functions the Python bindings themselves use, and the output arithmetic of
:meth:`OutputMap.outputs_row` as index arrays. The numbers are the Simulator's own (no
copy of the model: the data arrays are views into ``mjData``), so the Python API and the
native path step the same MJCF with the same functions.

Only the ordinary step runs natively (see ``fmu_kernel.h``); everything else still goes
through :class:`~seatmodel.fmu.slave_base.ModelSlave`.
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, c_double, c_int64, c_uint64, c_void_p
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["KERNEL_MAGIC", "KERNEL_VERSION", "KernelProgram", "KernelSpec", "simulator_program"]

KERNEL_MAGIC = 0x4C4E524B4D53
KERNEL_VERSION = 1
MAX_SUBSTEPS = 1000
"""Communication steps of more physics steps than this go through Python (whose time
bookkeeping handles accumulated rounding of very long steps)."""

_P = c_void_p


class KernelProgram(ctypes.Structure):
    """Mirror of ``KernelProgram`` in ``fmu_kernel.h`` (same field order and types)."""

    _fields_ = [
        ("magic", c_uint64), ("version", c_uint64), ("size", c_uint64),
        ("mj_step1", _P), ("mj_step2", _P), ("mj_getState", _P), ("mj_setState", _P),
        ("mju_mulQuat", _P), ("mju_quat2Vel", _P), ("mju_quat2Mat", _P),
        ("model", _P), ("data", _P), ("state_time", c_int64),
        ("timestep", c_double), ("sensor_limit", c_double), ("max_substeps", c_int64),
        ("n_in", c_int64), ("bias", _P), ("ctrl", _P),
        ("nsensordata", c_int64), ("sensordata", _P), ("acc_rows", _P),
        ("nq", c_int64), ("nv", c_int64), ("qpos", _P), ("qvel", _P),
        ("n_out", c_int64),
        ("n_acc", c_int64), ("acc_src", _P), ("acc_dst", _P), ("acc_off", _P),
        ("n_pv", c_int64), ("pv_src", _P), ("pv_dst", _P), ("pv_off", _P),
        ("n_rot", c_int64), ("quat_src", _P), ("quat0_conj", _P), ("rot_dst", _P),
        ("seat_quat", _P), ("seat_pos", _P),
        ("n_parts", c_int64), ("f_src", _P), ("t_src", _P), ("p_src", _P), ("part_f", _P),
        ("n_restraints", c_int64), ("r_src", _P), ("r_fmat", _P), ("r_mmat", _P),
        ("total_f", _P), ("total_m", _P),
    ]


class KernelSpec(ctypes.Structure):
    """Mirror of ``KernelSpec`` in ``fmu_kernel.h``: the slave's side."""

    _fields_ = [
        ("magic", c_uint64), ("version", c_uint64), ("size", c_uint64),
        ("program_size", c_uint64), ("program", POINTER(KernelProgram)),
        ("start_time", c_double), ("time_rtol", c_double), ("time_atol", c_double),
        ("n_vars", c_int64), ("in_pos", _P), ("out_pos", _P),
        ("inputs", _P), ("input_min", _P), ("input_max", _P), ("out", _P), ("out_valid", _P),
    ]


def _libmujoco() -> ctypes.CDLL:
    """The libmujoco that the ``mujoco`` Python bindings loaded (same file: same library)."""
    import mujoco  # noqa: PLC0415

    pkg = Path(mujoco.__file__).parent
    libs = sorted(pkg.glob("libmujoco.so*"))
    if not libs:
        raise RuntimeError(f"no libmujoco.so* next to the mujoco bindings in {pkg}")
    return ctypes.CDLL(str(libs[0]))


def _addr(fn: Any) -> int:
    return ctypes.cast(fn, c_void_p).value


class _Arrays:
    """Holds the arrays a structure points to, as C-contiguous int64/float64 copies."""

    def __init__(self) -> None:
        self.keep: list[np.ndarray] = []

    def i64(self, a: Any) -> int:
        arr = np.ascontiguousarray(np.asarray(a, dtype=np.int64).reshape(-1))
        self.keep.append(arr)
        return arr.ctypes.data

    def f64(self, a: Any) -> int:
        arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1))
        self.keep.append(arr)
        return arr.ctypes.data


def _view(arr: np.ndarray, dtype: type) -> int:
    """Address of an array the C side writes or reads in place (must not be a copy)."""
    if arr.dtype != dtype or not arr.flags.c_contiguous:
        raise TypeError(f"array of {arr.dtype} (contiguous {arr.flags.c_contiguous}) cannot "
                        f"be shared with the native step path")
    return arr.ctypes.data


def simulator_program(sim: Any) -> tuple[KernelProgram, tuple[Any, ...]]:
    """The native program of a settled :class:`~seatmodel.simulator.Simulator` and the
    objects it points into (keep them alive as long as the program is used)."""
    import mujoco  # noqa: PLC0415

    from seatmodel.simulator import SENSOR_LIMIT  # noqa: PLC0415

    lib = _libmujoco()
    m, d, om = sim.model, sim.data, sim.outmap
    a = _Arrays()
    p = KernelProgram()
    p.magic, p.version, p.size = KERNEL_MAGIC, KERNEL_VERSION, ctypes.sizeof(KernelProgram)
    for name in ("mj_step1", "mj_step2", "mj_getState", "mj_setState", "mju_mulQuat",
                 "mju_quat2Vel", "mju_quat2Mat"):
        setattr(p, name, _addr(getattr(lib, name)))
    p.model, p.data = m._address, d._address
    p.state_time = int(mujoco.mjtState.mjSTATE_TIME)
    p.timestep, p.sensor_limit = float(m.opt.timestep), SENSOR_LIMIT
    p.max_substeps = MAX_SUBSTEPS
    p.n_in = len(sim.input_names)
    p.bias = a.f64(sim._bias)
    p.ctrl = _view(d.ctrl, np.float64)
    p.nsensordata = m.nsensordata
    p.sensordata = _view(d.sensordata, np.float64)
    p.acc_rows = _view(sim._acc_rows, np.float64)
    p.nq, p.nv = m.nq, m.nv
    p.qpos, p.qvel = _view(d.qpos, np.float64), _view(d.qvel, np.float64)
    p.n_out = om.n_out
    p.n_acc = om.acc_src.size
    p.acc_src, p.acc_dst, p.acc_off = a.i64(om.acc_src), a.i64(om.acc_dst), a.f64(om.acc_off)
    p.n_pv = om.pv_src.size
    p.pv_src, p.pv_dst, p.pv_off = a.i64(om.pv_src), a.i64(om.pv_dst), a.f64(om.pv_off)
    p.n_rot = len(om.quat_src)
    p.quat_src, p.quat0_conj = a.i64(om.quat_src), a.f64(om.quat0_conj)
    p.rot_dst = a.i64(om.rot_dst)
    p.seat_quat, p.seat_pos = a.i64(om.seat_quat), a.i64(om.seat_pos)
    p.n_parts = len(om.f_src)
    p.f_src, p.t_src, p.p_src = a.i64(om.f_src), a.i64(om.t_src), a.i64(om.p_src)
    p.part_f = a.i64(om.part_f)
    p.n_restraints = om.r_src.size
    p.r_src, p.r_fmat, p.r_mmat = a.i64(om.r_src), a.f64(om.r_fmat), a.f64(om.r_mmat)
    p.total_f, p.total_m = a.i64(om.total_f), a.i64(om.total_m)
    if sim._drive_ctrl.ctypes.data != d.ctrl.ctypes.data:
        raise AssertionError("the drive controls must be the first entries of ctrl")
    return p, (sim, lib, a)


def kernel_spec(program: KernelProgram, *, start_time: float, time_rtol: float,
                time_atol: float, in_pos: np.ndarray, out_pos: np.ndarray,
                inputs: np.ndarray, input_min: np.ndarray, input_max: np.ndarray,
                out: np.ndarray, out_valid: np.ndarray) -> KernelSpec:
    """The slave's side of a kernel; the arrays are shared, not copied (keep them alive)."""
    k = KernelSpec()
    k.magic, k.version, k.size = KERNEL_MAGIC, KERNEL_VERSION, ctypes.sizeof(KernelSpec)
    k.program_size = ctypes.sizeof(KernelProgram)
    k.program = ctypes.pointer(program)
    k.start_time, k.time_rtol, k.time_atol = start_time, time_rtol, time_atol
    k.n_vars = in_pos.size
    k.in_pos, k.out_pos = _view(in_pos, np.int64), _view(out_pos, np.int64)
    k.inputs, k.out = _view(inputs, np.float64), _view(out, np.float64)
    k.input_min, k.input_max = _view(input_min, np.float64), _view(input_max, np.float64)
    k.out_valid = _view(out_valid, np.int64)
    return k
