"""fmpy.simulate_fmu runs in one fresh process, as a user's study script makes them:

    python simulate_twice.py <SeatedHuman.fmu> <VehicleRide.fmu> <out.npy>

VehicleRide twice, on road classes C then E (the first extraction is deleted by fmpy when
that run ends), then SeatedHuman twice. Saves head.a_z of
both SeatedHuman runs, shape (2, n), and seat.a_z of both VehicleRide runs in
``<out>.vehicle.npy``. Imports only numpy and fmpy: every ``seatmodel`` comes from the FMUs.
"""

from __future__ import annotations

import sys

import numpy as np
from fmpy import simulate_fmu


def main(human: str, vehicle: str, out: str) -> int:
    rides = [simulate_fmu(vehicle, stop_time=0.2, step_size=0.001, output=["seat.a_z"],
                          start_values={"road.class": road})["seat.a_z"] for road in (3, 5)]
    np.save(out + ".vehicle.npy", np.array(rides))
    t = np.arange(0, 1.0005, 0.001)
    sig = np.zeros(t.size, dtype=[("time", "f8"), ("seat.a_z", "f8")])
    sig["time"], sig["seat.a_z"] = t, np.sin(2 * np.pi * 4.0 * t)
    runs = [simulate_fmu(human, stop_time=1.0, step_size=0.001, output_interval=0.001,
                         input=sig, output=["head.a_z"])["head.a_z"] for _ in range(2)]
    np.save(out, np.array(runs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(*sys.argv[1:4]))
