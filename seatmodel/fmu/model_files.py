"""The data the native SeatedHuman.fmu runs on, written by the Python model.

For every combination of the enumeration parameters, :func:`write_model_files` writes the
MJCF with its parameter program (:mod:`seatmodel.parametric`), the output program (how the
contract outputs follow from MuJoCo's sensors: :class:`~seatmodel.simulator.OutputMap` as
data) and the settled state of the default occupant. The file formats are specified in
``docs/native_fmu.md``; the C runtime is ``fmu_src/seated_human``.
"""

from __future__ import annotations

import itertools
import struct
from pathlib import Path

import mujoco
import numpy as np

from seatmodel.config import BACKREST_SUPPORTS, CONTACT_MODELS, POSTURES
from seatmodel.interface import OUTPUT_NAMES
from seatmodel.parametric import parametric_model

__all__ = ["SETTLED_MAGIC", "combinations", "output_program", "settled_state",
           "write_model_files"]

SETTLED_MAGIC = b"SMSETTL1"
"""First bytes of a ``<base>.settled`` file."""


def combinations() -> list[tuple[tuple[int, int, int], tuple[str, str, str]]]:
    """((contact_model, posture, backrest_support) enumeration values, item names) of every
    combination, in index order."""
    out = []
    for (i, cm), (j, po), (k, su) in itertools.product(
            enumerate(CONTACT_MODELS, 1), enumerate(POSTURES, 1),
            enumerate(BACKREST_SUPPORTS, 1)):
        out.append(((i, j, k), (cm, po, su)))
    return out


def output_program(outmap) -> str:
    """The output program (``<base>.out``) of an :class:`~seatmodel.simulator.OutputMap`."""
    acc = list(zip(outmap.acc_src, outmap.acc_dst, outmap.acc_off))
    disp = [(s, d) for s, d in zip(outmap.pv_src, outmap.pv_dst) if ".d_" in OUTPUT_NAMES[d]]
    vel = [(s, d) for s, d in zip(outmap.pv_src, outmap.pv_dst)
           if ".d_" not in OUTPUT_NAMES[d]]
    lines = ["seatmodel-outputs 1", f"n_out {outmap.n_out}", f"acc {len(acc)}"]
    lines += [f"{s} {d} {float(off):.17g}" for s, d, off in acc]
    lines += [f"disp {len(disp)}"] + [f"{s} {d}" for s, d in disp]
    lines += [f"vel {len(vel)}"] + [f"{s} {d}" for s, d in vel]
    lines += [f"rot {len(outmap.quat_src)}"]
    lines += [f"{q[0]} {r[0]} {r[1]} {r[2]}" for q, r in zip(outmap.quat_src, outmap.rot_dst)]
    lines += [f"seat {outmap.seat_quat[0]} {outmap.seat_pos[0]}"]
    lines += [f"parts {len(outmap.f_src)}"]
    lines += [f"{f[0]} {t[0]} {p[0]} {d[0]} {d[1]} {d[2]}"
              for f, t, p, d in zip(outmap.f_src, outmap.t_src, outmap.p_src, outmap.part_f)]
    lines += [f"restraints {len(outmap.r_src)}"]
    lines += [f"{s} {c} {site}" for s, c, site in zip(outmap.r_src, outmap.r_part,
                                                       outmap.r_refsite)]
    lines += ["totals " + " ".join(str(int(i)) for i in (*outmap.total_f, *outmap.total_m))]
    return "\n".join(lines) + "\n"


def settled_state(sim) -> bytes:
    """The settled state of a :class:`~seatmodel.simulator.Simulator` (``<base>.settled``)."""
    m = sim.model
    nstate = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION)
    parts = [sim._state0, sim._ctrl0, sim._bias, sim._sd0]
    sizes = (nstate, m.nu, 6, m.nsensordata)
    for arr, n in zip(parts, sizes):
        if np.asarray(arr).size != n:
            raise AssertionError("settled state arrays do not match the model")
    head = SETTLED_MAGIC + struct.pack("<qqq", nstate, m.nu, m.nsensordata)
    return head + b"".join(np.ascontiguousarray(a, dtype="<f8").tobytes() for a in parts)


def write_model_files(models_dir: Path) -> list[Path]:
    """Write ``index.txt`` and every combination's ``.xml``, ``.par``, ``.out`` and
    ``.settled`` into ``models_dir``; returns the files written."""
    from seatmodel.simulator import Simulator  # noqa: PLC0415 - MuJoCo models, on demand

    models_dir = Path(models_dir)
    models_dir.mkdir(parents=True, exist_ok=True)
    written, index = [], ["seatmodel-models 1"]
    for values, (cm, po, su) in combinations():
        base = f"{cm}_{po}_{su}"
        sim = Simulator({"contact_model": cm, "posture": po, "backrest_support": su})
        program = parametric_model(cm, po, su)
        texts = {".xml": program.skeleton(), ".par": program.program(),
                 ".out": output_program(sim.outmap)}
        for ext, text in texts.items():
            path = models_dir / f"{base}{ext}"
            path.write_text(text, encoding="ascii")
            written.append(path)
        path = models_dir / f"{base}.settled"
        path.write_bytes(settled_state(sim))
        written.append(path)
        index.append("model {} {} {} {}".format(*values, base))
    path = models_dir / "index.txt"
    path.write_text("\n".join(index) + "\n", encoding="ascii")
    return [path, *written]
