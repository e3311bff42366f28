"""The contract outputs as a function of MuJoCo's sensors: the output program.

:class:`OutputProgram` says, as data, how each output of :data:`OUTPUT_NAMES` follows from the
model's sensor rows (which rows, which offsets, which rotations and seat-axis force sums); it
is written next to each model as ``<base>.out`` and executed by the C core, the one executor
(``sm_model_outputs`` in ``fmu_src/seated_human/seated_human.c``): at every communication
point, and on given sensor rows for the linear model's output Jacobians
(:meth:`seatmodel.core.Core.outputs_of`).

Output timing: position and velocity outputs (``d``, ``r``, ``omega``) are those of the state
at the communication point; acceleration and force outputs (``a``, ``alpha``, ``seat.F``,
``seat.M``, ``contact.*``) those of the last physics step before it (the sensors after its
``mj_step2``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from .interface import G_STANDARD, OUTPUT_NAMES, SEGMENTS_ALL, SEGMENTS_ROT
from .names import (ACC, ANGACC, ANGVEL, CONTACT, FORCE, POS, QUAT, RESTRAINT_POINTS,
                    RESTRAINT_PREFIX, SEAT_BASE, SEAT_PARTS, restraint_actuator, sensor)

__all__ = ["OutputProgram", "restraint_actuators"]


def _sensor_addresses(model: mujoco.MjModel) -> dict[str, int]:
    """Where each named sensor starts in ``sensordata``."""
    return {model.sensor(i).name: int(model.sensor_adr[i]) for i in range(model.nsensor)}


def restraint_actuators(model: mujoco.MjModel) -> list[tuple[str, int, int]]:
    """The restraint actuators of a model: (name, seat part index in :data:`SEAT_PARTS`,
    reference site id), in actuator order. A restraint ``restraint_<point>_<axis>`` acts on
    the seat part of its point (:data:`~seatmodel.names.RESTRAINT_POINTS`; a back restraint
    point is ``back_<shape>``)."""
    part_of = dict(RESTRAINT_POINTS)
    out = []
    for i in range(model.nu):
        name = model.actuator(i).name
        if not name.startswith(RESTRAINT_PREFIX):
            continue
        point = next(p for p in part_of if name.startswith(restraint_actuator(p, "")))
        out.append((name, SEAT_PARTS.index(part_of[point]), int(model.actuator_trnid[i, 1])))
    return out


@dataclass(frozen=True)
class OutputProgram:
    """How every contract output follows from MuJoCo's sensors, as data: the one description
    that the C core (``fmu_src/seated_human/seated_human.c``) executes, for the FMU and the
    Python API alike.

    Indices are positions in ``mjData.sensordata`` and in :data:`OUTPUT_NAMES`. :meth:`text`
    is the ``<base>.out`` file the FMU reads (format: ``docs/native_fmu.md``), :meth:`parse`
    reads it back. The parts that depend on the settled state (``sd0``: the displacement
    offsets, the initial orientations) and on the compiled model (the restraints' axes and
    arms) are bound by the executor, in Python and C alike.
    """

    n_out: int
    acc: tuple[tuple[int, int, float], ...]            # out[dst] = acc[src] + offset
    disp: tuple[tuple[int, int], ...]                  # out[dst] = sd[src] - sd0[src]
    vel: tuple[tuple[int, int], ...]                   # out[dst] = sd[src]
    rot: tuple[tuple[int, int, int, int], ...]         # quaternion sd[q..q+3] -> 3 outputs
    seat: tuple[int, int]                              # acc[q..q+3] quaternion, acc[p..p+2]
    parts: tuple[tuple[int, int, int, int, int, int], ...]  # force, torque, point; 3 outputs
    restraints: tuple[tuple[int, int, int, int], ...]  # force acc[src], part, ref. site, actuator
    totals: tuple[int, int, int, int, int, int]        # seat.F_x..z, seat.M_x..z

    VERSION = 2

    @classmethod
    def of(cls, model: mujoco.MjModel) -> "OutputProgram":
        """The program of a compiled scene (its named sensors and restraint actuators)."""
        adr = _sensor_addresses(model)
        out_index = {n: i for i, n in enumerate(OUTPUT_NAMES)}
        acc, disp, vel = [], [], []
        g = (0.0, 0.0, -G_STANDARD)
        for seg in SEGMENTS_ALL:
            a = adr[sensor(seg, ACC)]
            p = adr[sensor(seg, POS)]
            for k, ax in enumerate("xyz"):
                acc.append((a + k, out_index[f"{seg}.a_{ax}"], g[k]))
                disp.append((p + k, out_index[f"{seg}.d_{ax}"]))
        for seg in SEGMENTS_ROT:
            w, al = adr[sensor(seg, ANGVEL)], adr[sensor(seg, ANGACC)]
            for k, ax in enumerate("xyz"):
                vel.append((w + k, out_index[f"{seg}.omega_{ax}"]))
                acc.append((al + k, out_index[f"{seg}.alpha_{ax}"], 0.0))
        rot = tuple((adr[sensor(seg, QUAT)], *(out_index[f"{seg}.r_{ax}"] for ax in "xyz"))
                    for seg in SEGMENTS_ROT)
        # forces: contact blocks (force, torque, position: world) of pan, backrest, floor
        parts = []
        for part in SEAT_PARTS:
            b = adr[sensor(part, CONTACT)]
            parts.append((b, b + 3, b + 6,
                          *(out_index[f"contact.{part}.F_{ax}"] for ax in "xyz")))
        restraints = tuple((adr[sensor(name, FORCE)], part, site, model.actuator(name).id)
                           for name, part, site in restraint_actuators(model))
        totals = tuple(out_index[f"seat.{q}_{ax}"] for q in "FM" for ax in "xyz")
        return cls(len(OUTPUT_NAMES), tuple(acc), tuple(disp), tuple(vel), rot,
                   (adr[sensor(SEAT_BASE, QUAT)], adr[sensor(SEAT_BASE, POS)]), tuple(parts),
                   restraints, totals)

    def text(self) -> str:
        """The program as the ``<base>.out`` file (offsets round-trip exactly)."""
        def ints(row) -> str:
            return " ".join(str(int(v)) for v in row)

        def rows(key, items, fmt=ints) -> list[str]:
            return [f"{key} {len(items)}"] + [fmt(r) for r in items]

        lines = [f"seatmodel-outputs {self.VERSION}", f"n_out {self.n_out}"]
        lines += rows("acc", self.acc, lambda r: f"{r[0]} {r[1]} {float(r[2]):.17g}")
        lines += rows("disp", self.disp) + rows("vel", self.vel) + rows("rot", self.rot)
        lines += [f"seat {ints(self.seat)}"]
        lines += rows("parts", self.parts) + rows("restraints", self.restraints)
        lines += [f"totals {ints(self.totals)}"]
        return "\n".join(lines) + "\n"

    @classmethod
    def parse(cls, text: str) -> "OutputProgram":
        """Read a ``<base>.out`` file back (the C runtime's parser, in Python); raises
        ``ValueError`` on a wrong header, version, count or line width."""
        lines = iter(text.splitlines())

        def fields(key, width):
            words = next(lines, "").split()
            if not words or words[0] != key or len(words) != 1 + width:
                raise ValueError(f"expected {key!r} and {width} values, got {words}")
            return words[1:]

        def rows(key, width, number=False):
            (n,) = fields(key, 1)
            out = []
            for _ in range(int(n)):
                words = next(lines, "").split()
                if len(words) != width + number:
                    raise ValueError(f"a {key!r} line needs {width + number} values: {words}")
                out.append(tuple(int(v) for v in words[:width])
                           + ((float(words[width]),) if number else ()))
            return tuple(out)

        head = next(lines, "").split()
        if head != ["seatmodel-outputs", str(cls.VERSION)]:
            raise ValueError(f"not a seatmodel-outputs {cls.VERSION} program: {head}")
        n_out = int(fields("n_out", 1)[0])
        acc = rows("acc", 2, number=True)
        disp, vel, rot = rows("disp", 2), rows("vel", 2), rows("rot", 4)
        seat = tuple(int(v) for v in fields("seat", 2))
        parts, restraints = rows("parts", 6), rows("restraints", 4)
        totals = tuple(int(v) for v in fields("totals", 6))
        if next(lines, None) is not None:
            raise ValueError("unexpected line after 'totals'")
        return cls(n_out, acc, disp, vel, rot, seat, parts, restraints, totals)
