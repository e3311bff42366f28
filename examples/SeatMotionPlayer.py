"""SeatMotionPlayer: a user's own Python model as an FMU, built with pythonfmu's own tool.

A measured seat-motion player: it plays a recorded seat-acceleration table and outputs the
six seat accelerations under SeatedHuman's input names (``seat.a_x``, ``seat.a_y``,
``seat.a_z`` in m/s2, ``seat.alpha_x``, ``seat.alpha_y``, ``seat.alpha_z`` in rad/s2), so
that the harness connects it to ``SeatedHuman.fmu`` by name. The table is the FMU's
``resources/seat_motion.csv``: a header ``time,<channel>,...`` naming ``time`` (s, strictly
increasing) and any of the six channels (a channel left out plays 0), then one row per
sample. At time t the outputs are the last sample at or before t (zero-order hold, as
``seatmodel.simulate`` holds its input), scaled by the parameter ``gain``; before the first
sample the first is held, after the last the last.

Build it with pythonfmu (the table is a project file, copied into ``resources/``)::

    pythonfmu build -f examples/SeatMotionPlayer.py -d build/fmu --no-external-tool seat_motion.csv

``examples/couple_measured_seat_motion.py`` does this and couples the player with
SeatedHuman.fmu. Only numpy is needed besides pythonfmu; the project's package is not.

Host requirements: unlike the FMUs the project ships (native C, no Python), an FMU built by
pythonfmu runs its Python model in a CPython embedded by pythonfmu's binary: the host needs
the Python that built it (the same version, a shared libpython) with numpy installed. That
is expected for a user's own model; run it where that Python is, e.g. from fmpy or
``seatmodel.cosim.harness`` in the build's environment.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

RECORD_FILE = "seat_motion.csv"
CHANNELS = ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x", "seat.alpha_y", "seat.alpha_z")


def read_record(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time (n,) in s, values (n, 6) in CHANNELS order) of a seat-motion table."""
    with open(path, encoding="utf-8") as f:
        header = [h.strip() for h in f.readline().split(",")]
    unknown = sorted(set(header[1:]) - set(CHANNELS))
    if not header or header[0] != "time" or unknown or len(set(header)) != len(header):
        raise ValueError(f"{path}: the header must be 'time' then distinct channels of "
                         f"{', '.join(CHANNELS)}; got {header}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    t = data[:, 0]
    if t.size == 0 or not np.all(np.isfinite(data)) or np.any(np.diff(t) <= 0):
        raise ValueError(f"{path}: need finite values and a strictly increasing time")
    values = np.zeros((t.size, len(CHANNELS)))
    for j, name in enumerate(header[1:], start=1):
        values[:, CHANNELS.index(name)] = data[:, j]
    return t, values


class SeatMotionPlayer(Fmi2Slave):
    """Plays ``resources/seat_motion.csv`` as the six seat accelerations."""

    author = "a seatmodel user"
    description = "measured seat-motion player (zero-order hold of a recorded table)"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.gain = 1.0
        self._time = np.zeros(1)
        self._values = np.zeros((1, len(CHANNELS)))
        self._now = np.zeros(len(CHANNELS))
        self._start = 0.0
        # registration order sets the value references: keep it
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed,
                                    description="scale factor on the record (1)"))
        for k, name in enumerate(CHANNELS):
            unit = "m/s2" if ".a_" in name else "rad/s2"
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        description=f"recorded seat {name[5:]} ({unit})",
                                        getter=lambda k=k: float(self._now[k])))

    def _play(self, t: float) -> None:
        k = int(np.searchsorted(self._time, t + 1e-9 * max(1.0, abs(t)), side="right")) - 1
        self._now = self.gain * self._values[min(max(k, 0), self._time.size - 1)]

    def setup_experiment(self, start_time: float, stop_time, tolerance) -> None:
        self._start = float(start_time)

    def exit_initialization_mode(self) -> None:
        self._time, self._values = read_record(Path(self.resources) / RECORD_FILE)
        self._play(self._start)

    def do_step(self, current_time: float, step_size: float) -> bool:
        self._play(current_time + step_size)
        return True
