"""Toy FMU slave for the FMU infrastructure tests: a base-excited 1-DOF oscillator.

A mass ``mass`` (kg) sits on a spring ``stiffness`` (N/m) and damper ``damping``
(N.s/m) on the seat. Relative displacement z = x_mass - x_seat (m, up):
z'' = -(k z + c z') / m - a_seat. The seat acceleration is held over each step
(zero-order hold) and the step is integrated exactly (matrix exponential of the
augmented system), so any step size gives the exact ZOH solution.
Outputs: ``mass.a_z`` = -(k z + c z')/m (absolute, m/s2), ``seat.F_z`` = k z + c z' - m g
(force of the mass on the seat, N), ``mass.d_z`` = z (m).
"""

from __future__ import annotations

import math
import struct

import numpy as np
from scipy.linalg import expm

from seatmodel.errors import SimulationError
from seatmodel.fmu.slave_base import ModelSlave
from seatmodel.interface import G_STANDARD, Variable

#: Changed by the "two builds" test to make two builds observably different (m/s2).
OUTPUT_OFFSET = 0.0

#: |z| above this (m) counts as the model going unstable.
DIVERGENCE_LIMIT_M = 1e3

TOY_ENUMERATIONS: dict[str, tuple[tuple[str, str], ...]] = {
    "DampingLaw": (("viscous", "linear viscous damper with coefficient damping"),
                   ("undamped", "no damping (damping is ignored)")),
}

TOY_UNITS: dict[str, dict[str, int]] = {
    "m/s2": {"m": 1, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2}, "m": {"m": 1},
    "kg": {"kg": 1}, "N/m": {"kg": 1, "s": -2}, "N.s/m": {"kg": 1, "s": -1},
}

TOY_VARIABLES: tuple[Variable, ...] = (
    Variable("seat.a_z", "input", "m/s2", "seat-base acceleration, z up", start=0.0),
    Variable("mass", "parameter", "kg", "oscillating mass", variability="fixed",
             start=10.0, min=0.1, max=200.0),
    Variable("stiffness", "parameter", "N/m", "spring stiffness", variability="fixed",
             start=4000.0, min=0.0, max=1e6),
    Variable("damping", "parameter", "N.s/m",
             "damper coefficient (negative: self-excited, unstable)", variability="fixed",
             start=40.0, min=-1000.0, max=1e5),
    Variable("damping_law", "parameter", "", "damping law", kind="Enumeration",
             variability="fixed", start=1, min=1, max=2, declared_type="DampingLaw"),
    Variable("substeps", "parameter", "", "internal substeps per communication step",
             kind="Integer", variability="fixed", start=1, min=1, max=100),
    Variable("initial.d_z", "parameter", "m", "relative displacement at t = 0",
             variability="fixed", start=0.01, min=-0.1, max=0.1),
    Variable("mass.a_z", "output", "m/s2", "absolute acceleration of the mass, z up"),
    Variable("seat.F_z", "output", "N", "force of the mass on the seat, z up, with weight"),
    Variable("mass.d_z", "output", "m", "displacement of the mass relative to the seat"),
)


class OscillatorModel:
    """The steppable toy model (state: z in m, z' in m/s, time in s)."""

    input_names = ("seat.a_z",)
    output_names = ("mass.a_z", "seat.F_z", "mass.d_z")

    def __init__(self, mass: float, stiffness: float, damping: float, substeps: int,
                 z0: float) -> None:
        self.m, self.k, self.c, self.n, self.z0 = mass, stiffness, damping, substeps, z0
        # augmented system d/dt [z, v, a] = [[0,1,0],[-k/m,-c/m,-1],[0,0,0]] [z, v, a]
        self._A = np.array([[0.0, 1.0, 0.0], [-stiffness / mass, -damping / mass, -1.0],
                            [0.0, 0.0, 0.0]])
        self._cache: dict[float, np.ndarray] = {}
        self.reset()

    def reset(self) -> None:
        self.time = 0.0
        self._x = np.array([self.z0, 0.0])

    def advance(self, inputs: np.ndarray, dt_s: float) -> None:
        a = float(np.asarray(inputs, dtype=float)[0])
        if not math.isfinite(a):
            raise ValueError(f"non-finite input seat.a_z = {a!r}")
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"step size must be > 0, got {dt_s!r} s")
        h = dt_s / self.n
        phi = self._cache.get(h)
        if phi is None:
            phi = expm(self._A * h)
            if len(self._cache) < 64:
                self._cache[h] = phi
        x = self._x
        for _ in range(self.n):
            x = phi[:2, :2] @ x + phi[:2, 2] * a
        if not np.all(np.isfinite(x)) or abs(x[0]) > DIVERGENCE_LIMIT_M:
            raise SimulationError(f"oscillator diverged at t = {self.time + dt_s:.6g} s "
                                  f"(z = {x[0]:.3g} m)")
        self._x = x
        self.time += dt_s

    def outputs(self) -> np.ndarray:
        z, v = self._x
        f = self.k * z + self.c * v
        return np.array([-f / self.m + OUTPUT_OFFSET, f - self.m * G_STANDARD, z])

    def get_state(self) -> bytes:
        return struct.pack("<3d", self.time, *self._x)

    def set_state(self, state: bytes) -> None:
        t, z, v = struct.unpack("<3d", state)
        self.time, self._x = t, np.array([z, v])


def make_model(parameters: dict[str, float | int], resources_dir: str) -> OscillatorModel:
    """Factory: validate ``parameters`` (FMU names) and build the model."""
    m = float(parameters["mass"])
    if not m > 0:
        raise ValueError(f"mass must be > 0 kg, got {m!r}")
    law = int(parameters["damping_law"])
    if law not in (1, 2):
        raise ValueError(f"damping_law must be 1 (viscous) or 2 (undamped), got {law}")
    c = float(parameters["damping"]) if law == 1 else 0.0
    return OscillatorModel(m, float(parameters["stiffness"]), c, int(parameters["substeps"]),
                           float(parameters["initial.d_z"]))


class ToyOscillator(ModelSlave):
    """FMU slave of the toy oscillator."""

    variables = TOY_VARIABLES
    enumerations = TOY_ENUMERATIONS
    model_factory = staticmethod(make_model)
