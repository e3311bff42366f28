"""The helper FMUs' variable tables and Python models: RigidOccupant and SeatSignal.

The one source of their FMU variables (value reference = table index) and the reference
models the native C FMUs (``fmu_src/rigid_occupant/rigid_occupant.c``,
``fmu_src/seat_signal/seat_signal.c``, built by :func:`seatmodel.fmu.helper_fmus.build_rigid_occupant`
and :func:`~seatmodel.fmu.helper_fmus.build_seat_signal`) are tested against (``tests/fmu/test_helpers_native.py``).

RigidOccupant
-------------
RigidOccupant FMU (FMI 2.0 co-simulation): a rigid point mass sitting on the seat.

Same seat interface as ``SeatedHuman.fmu`` (inputs ``seat.a_*``, ``seat.alpha_*``;
outputs ``seat.F_*``, ``seat.M_*``), so it can replace the occupant for
comparisons. The mass ``body.mass`` sits rigidly at ``r = (body.pos_x, body.pos_y,
body.pos_z)`` from the seat reference point. With the seat acceleration ``a``
(gravity excluded) and angular acceleration ``alpha`` (small motions, centripetal
terms dropped) the mass accelerates with ``a + alpha x r`` and loads the seat with::

    F = -m (a + alpha x r) - m g e_z        M = r x F   (about the seat reference point)

At rest ``seat.F_z = -m g``. ``body.mass = 0`` gives an empty seat (zero load).
The response is instantaneous (outputs follow the inputs set before the step).

SeatSignal
----------
SeatSignal FMU: replays a seat acceleration record from ``resources/signal.csv``.

For hosts that cannot feed input files into an FMU (ecos, some SSP tools): connect its
outputs ``seat.a_x`` ... ``seat.alpha_z`` to SeatedHuman's inputs of the same names. The CSV
has a header ``time,seat.a_x,...,seat.alpha_z`` and uniformly sampled rows; at time t the
output is the sample at or before t (zero-order hold, as fmpy feeds inputs).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from seatmodel.interface import G_STANDARD, INPUT_NAMES, UNITS, Variable

__all__ = ["LOAD_NAMES", "RIGID_OCCUPANT_UNITS", "RIGID_OCCUPANT_VARIABLES",
           "RigidOccupantModel", "SEAT_SIGNAL_UNITS", "SEAT_SIGNAL_VARIABLES", "SignalModel",
           "make_rigid_occupant"]

LOAD_NAMES = ("seat.F_x", "seat.F_y", "seat.F_z", "seat.M_x", "seat.M_y", "seat.M_z")

RIGID_OCCUPANT_VARIABLES: tuple[Variable, ...] = (
    tuple(Variable(n, "input", "m/s2" if ".a_" in n else "rad/s2",
                   f"seat-base {'linear' if '.a_' in n else 'angular'} acceleration, seat "
                   f"{n[-1]} axis", start=0.0) for n in INPUT_NAMES)
    + (
        Variable("body.mass", "parameter", "kg", "rigid occupant mass (0: empty seat)",
                 variability="fixed", start=75.0, min=0.0, max=500.0),
        Variable("body.pos_x", "parameter", "m", "mass position from the seat reference "
                 "point, x (forward)", variability="fixed", start=0.0, min=-2.0, max=2.0),
        Variable("body.pos_y", "parameter", "m", "mass position from the seat reference "
                 "point, y (left)", variability="fixed", start=0.0, min=-2.0, max=2.0),
        Variable("body.pos_z", "parameter", "m", "mass position from the seat reference "
                 "point, z (up)", variability="fixed", start=0.3, min=-2.0, max=2.0),
    )
    + tuple(Variable(n, "output", "N" if ".F_" in n else "N.m",
                     f"{'force' if '.F_' in n else 'moment'} of the occupant on the seat, seat "
                     f"{n[-1]} axis" + ("" if ".F_" in n else ", about the seat reference point"))
            for n in LOAD_NAMES)
)


class RigidOccupantModel:
    """Steppable rigid point mass: the Python reference of the native RigidOccupant."""

    input_names = INPUT_NAMES
    output_names = LOAD_NAMES

    def __init__(self, mass_kg: float = 75.0, pos_m: tuple[float, float, float] = (0, 0, 0.3)):
        if not (np.isfinite(mass_kg) and mass_kg >= 0):
            raise ValueError(f"body.mass must be >= 0 kg, got {mass_kg!r}")
        self.mass_kg = float(mass_kg)
        self.r = np.asarray(pos_m, dtype=float)
        self.reset()

    def reset(self) -> None:
        self.time = 0.0
        self._u = np.zeros(6)

    def advance(self, inputs: np.ndarray, dt_s: float) -> None:
        u = np.asarray(inputs, dtype=float).reshape(-1)
        if u.shape != (6,) or not np.all(np.isfinite(u)):
            raise ValueError(f"need 6 finite inputs {INPUT_NAMES}, got {u!r}")
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be finite and > 0, got {dt_s!r}")
        self._u = u.copy()
        self.time += dt_s

    def outputs(self) -> np.ndarray:
        a = self._u[:3] + np.cross(self._u[3:], self.r)
        f = -self.mass_kg * (a + np.array([0.0, 0.0, G_STANDARD]))
        return np.concatenate([f, np.cross(self.r, f)])


def make_rigid_occupant(parameters: dict, resources_dir: str = "") -> RigidOccupantModel:
    """Factory from FMU parameter values (``body.mass``, ``body.pos_x/y/z``)."""
    p = {v.name: v.start for v in RIGID_OCCUPANT_VARIABLES if v.causality == "parameter"}
    p.update(parameters or {})
    return RigidOccupantModel(p["body.mass"], (p["body.pos_x"], p["body.pos_y"], p["body.pos_z"]))


SEAT_SIGNAL_VARIABLES: tuple[Variable, ...] = tuple(
    Variable(n, "output", "m/s2" if ".a_" in n else "rad/s2",
             f"replayed seat-base {'linear' if '.a_' in n else 'angular'} acceleration, seat "
             f"{n[-1]} axis") for n in INPUT_NAMES) + (
    Variable("signal.gain", "parameter", "1", "scale factor on the replayed record",
             variability="fixed", start=1.0, min=-100.0, max=100.0),)
SEAT_SIGNAL_UNITS = UNITS


class SignalModel:
    """Steppable replay of a record: the Python reference of the native SeatSignal."""

    input_names: tuple[str, ...] = ()
    output_names = INPUT_NAMES

    def __init__(self, path: Path, gain: float = 1.0) -> None:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.shape[1] != 7 or data.shape[0] < 2:
            raise ValueError(f"{path}: need columns time + 6 seat accelerations")
        self._t0, self._dt = float(data[0, 0]), float(data[1, 0] - data[0, 0])
        self._values = data[:, 1:] * gain
        self.time = 0.0

    def advance(self, inputs: np.ndarray, dt_s: float) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"step size must be > 0, got {dt_s!r}")
        self.time += dt_s

    def outputs(self) -> np.ndarray:
        k = int(math.floor((self.time - self._t0) / self._dt + 1e-9))
        return self._values[min(max(k, 0), len(self._values) - 1)].copy()

    def reset(self) -> None:
        self.time = 0.0


RIGID_OCCUPANT_UNITS = UNITS
