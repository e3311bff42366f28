"""Couple VehicleRide.fmu with an occupant FMU on an ISO 8608 road and report the ride.

The occupant is ``SeatedHuman.fmu`` (contract names) or, with ``--occupant rigid``,
the rigid-mass ``RigidOccupant.fmu``. Equal names of opposite causality are connected
(seat.a_* / seat.alpha_* from the vehicle, seat.F_* / seat.M_* from the occupant).

    python examples/couple_vehicle_occupant.py --vehicle build/fmu/VehicleRide.fmu \\
        --occupant rigid --rigid-fmu build/fmu/RigidOccupant.fmu --duration 10
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from seatmodel.cosim import simulate_system
from seatmodel.interface import G_STANDARD


def couple(vehicle_fmu: str | Path, occupant_fmu: str | Path, *, duration: float = 10.0,
           step_size: float = 0.001, road_class: str = "C", speed: float = 20.0,
           occupant_mass: float = 75.0, method: str = "gauss-seidel",
           show_plot: bool = False) -> dict[str, float]:
    """Run the coupled system; return seat rms and Wk-weighted rms (m/s2), mean seat force (N)."""
    record = ["vehicle.seat.a_z", "vehicle.seat.a_x", "vehicle.body.z", "occupant.seat.F_z"]
    res = simulate_system(
        {"vehicle": vehicle_fmu, "occupant": occupant_fmu}, duration, step_size,
        parameters={"vehicle": {"road.class": road_class, "vehicle.speed": speed,
                                "seat.F_static_z": -occupant_mass * G_STANDARD},
                    "occupant": {"body.mass": occupant_mass}},
        method=method, record=record, order=["vehicle", "occupant"], isolated=True)
    fs = 1.0 / step_size
    az = res["vehicle.seat.a_z"]
    try:
        from seatmodel.iso2631 import weight
        wk = weight(az, fs, "Wk")
    except ImportError:
        wk = az
    out = {"rms_a_z": float(np.sqrt(np.mean(az ** 2))),
           "weighted_rms_a_z": float(np.sqrt(np.mean(wk ** 2))),
           "mean_F_z": float(np.mean(res["occupant.seat.F_z"]))}
    if show_plot:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(2, 1, sharex=True)
        ax[0].plot(res["time"], az)
        ax[0].set_ylabel("seat a_z (m/s2)")
        ax[1].plot(res["time"], res["occupant.seat.F_z"])
        ax[1].set_ylabel("seat F_z (N)")
        ax[1].set_xlabel("time (s)")
        plt.show()
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicle", default="build/fmu/VehicleRide.fmu")
    p.add_argument("--occupant", choices=("seated", "rigid"), default="seated")
    p.add_argument("--seated-fmu", default="build/fmu/SeatedHuman.fmu")
    p.add_argument("--rigid-fmu", default="build/fmu/RigidOccupant.fmu")
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--road-class", default="C")
    p.add_argument("--speed", type=float, default=20.0)
    p.add_argument("--plot", action="store_true")
    a = p.parse_args(argv)
    occ = a.seated_fmu if a.occupant == "seated" else a.rigid_fmu
    r = couple(a.vehicle, occ, duration=a.duration, road_class=a.road_class, speed=a.speed,
               show_plot=a.plot)
    for k, v in r.items():
        print(f"{k}: {v:.4g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
