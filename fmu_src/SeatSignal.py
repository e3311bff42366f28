"""SeatSignal FMU: replays a seat acceleration record from ``resources/signal.csv``.

For hosts that cannot feed input files into an FMU (ecos, some SSP tools): connect its
outputs ``seat.a_x`` ... ``seat.alpha_z`` to SeatedHuman's inputs of the same names. The CSV
has a header ``time,seat.a_x,...,seat.alpha_z`` and uniformly sampled rows; at time t the
output is the sample at or before t (zero-order hold, as fmpy feeds inputs).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from seatmodel.fmu.slave_base import ModelSlave
from seatmodel.interface import INPUT_NAMES, UNITS, Variable

SEAT_SIGNAL_VARIABLES: tuple[Variable, ...] = tuple(
    Variable(n, "output", "m/s2" if ".a_" in n else "rad/s2",
             f"replayed seat-base {'linear' if '.a_' in n else 'angular'} acceleration, seat "
             f"{n[-1]} axis") for n in INPUT_NAMES) + (
    Variable("signal.gain", "parameter", "1", "scale factor on the replayed record",
             variability="fixed", start=1.0, min=-100.0, max=100.0),)
SEAT_SIGNAL_UNITS = UNITS


class SignalModel:
    """Steppable replay of a record (protocol of :mod:`seatmodel.fmu.slave_base`)."""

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

    def get_state(self) -> bytes:
        return np.array([self.time]).tobytes()

    def set_state(self, state: bytes) -> None:
        self.time = float(np.frombuffer(state, dtype=float)[0])


def make_signal(parameters: dict, resources_dir: str) -> SignalModel:
    return SignalModel(Path(resources_dir) / "signal.csv", float(parameters.get("signal.gain", 1.0)))


class SeatSignal(ModelSlave):
    """Replays resources/signal.csv as seat accelerations."""

    variables = SEAT_SIGNAL_VARIABLES
    model_factory = staticmethod(make_signal)
    model_description = "replay of a seat acceleration record (resources/signal.csv)"
