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
from seatmodel.parametric import parametric_model

__all__ = ["SETTLED_BLOCKS", "SETTLED_HEADER", "SETTLED_MAGIC", "combinations",
           "output_program", "read_settled", "settled_state", "write_model_files"]

SETTLED_MAGIC = b"SMSETTL1"
"""First bytes of a ``<base>.settled`` file (the format's version is its last character)."""

SETTLED_HEADER = "<8sqqq"
"""The ``.settled`` header (``struct``): magic, nstate, nu, nsensordata. The one layout the
writer and :func:`read_settled` use; the C reader (``load_settled_file`` in
``fmu_src/seated_human/seated_human.c``) is held to it by ``tests/fmu/test_native_fmu.py``."""

SETTLED_BLOCKS = ("state", "ctrl0", "bias", "sd0")
"""The little-endian double blocks after the header, in file order: nstate, nu, 6 and
nsensordata values (``docs/native_fmu.md``)."""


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
    """The output program (``<base>.out``) of an :class:`~seatmodel.simulator.OutputMap`: the
    :class:`~seatmodel.simulator.OutputProgram` it executes, as text."""
    return outmap.program.text()


def _block_sizes(nstate: int, nu: int, nsensordata: int) -> tuple[int, ...]:
    return (nstate, nu, 6, nsensordata)


def settled_state(sim) -> bytes:
    """The settled state of a :class:`~seatmodel.simulator.Simulator` (``<base>.settled``)."""
    m = sim.model
    nstate = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION)
    parts = [sim._state0, sim._ctrl0, sim._bias, sim._sd0]
    for arr, n in zip(parts, _block_sizes(nstate, m.nu, m.nsensordata)):
        if np.asarray(arr).size != n:
            raise AssertionError("settled state arrays do not match the model")
    head = struct.pack(SETTLED_HEADER, SETTLED_MAGIC, nstate, m.nu, m.nsensordata)
    return head + b"".join(np.ascontiguousarray(a, dtype="<f8").tobytes() for a in parts)


def read_settled(data: bytes) -> dict[str, np.ndarray]:
    """The blocks of a ``<base>.settled`` file by :data:`SETTLED_BLOCKS` name (and ``sizes``:
    nstate, nu, nsensordata); raises ``ValueError`` on another magic or a wrong size, as the
    C reader refuses such a file."""
    head = struct.calcsize(SETTLED_HEADER)
    if len(data) < head or data[:8] != SETTLED_MAGIC:
        raise ValueError(f"not a {SETTLED_MAGIC.decode()} settled state")
    _, *sizes = struct.unpack(SETTLED_HEADER, data[:head])
    counts = _block_sizes(*sizes)
    if len(data) != head + 8 * sum(counts):
        raise ValueError(f"settled state of {len(data)} bytes, the header's sizes {sizes} "
                         f"need {head + 8 * sum(counts)}")
    values = np.frombuffer(data, dtype="<f8", offset=head)
    out, k = {"sizes": np.array(sizes)}, 0
    for name, n in zip(SETTLED_BLOCKS, counts):
        out[name] = values[k:k + n].copy()
        k += n
    return out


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
