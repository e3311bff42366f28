"""Build the native VehicleRide.fmu: the 7-DOF full car on an ISO 8608 road in plain C.

:func:`build_vehicle_ride` builds ``fmu_src/vehicle_ride/vehicle_ride.c`` with
:func:`seatmodel.fmu.plain.build_plain_fmu` from the variable table
:data:`seatmodel.vehicles.variables.VEHICLE_VARIABLES`. The FMU has no Python, no MuJoCo and
no resources: the C model synthesises the road from the seed itself (numpy's
``default_rng`` reproduced), and ``tests/fmu/test_vehicle_native.py`` holds its numbers to
the Python model :class:`seatmodel.vehicles.FullCarModel`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping, Sequence

__all__ = ["DESCRIPTION", "MODEL_IDENTIFIER", "build_vehicle_ride"]

MODEL_IDENTIFIER = "VehicleRide"
DESCRIPTION = "7-DOF full-car ride model on an ISO 8608 road with a seat mounting point"


def build_vehicle_ride(out_dir: Path, *, version: str | None = None, author: str | None = None,
                       license: str | None = None,  # noqa: A002 - FMI attribute name
                       default_experiment: Mapping[str, float] | None = None,
                       validate: bool = True,
                       platforms: Sequence[str] | None = None,
                       log: Callable[[str], None] | None = None) -> Path:
    """Build ``out_dir/VehicleRide.fmu`` (FMI 2.0 co-simulation, native) and return its path.

    Options as for :func:`seatmodel.fmu.plain.build_plain_fmu`. Raises
    :class:`~seatmodel.errors.FmuError` if compiling or fmpy's validation fails.
    """
    from seatmodel.fmu.plain import build_plain_fmu  # noqa: PLC0415
    from seatmodel.vehicles.variables import (VEHICLE_ENUMERATIONS,  # noqa: PLC0415
                                              VEHICLE_UNITS, VEHICLE_VARIABLES)

    return build_plain_fmu(MODEL_IDENTIFIER, out_dir, variables=VEHICLE_VARIABLES,
                           enumerations=VEHICLE_ENUMERATIONS, units=VEHICLE_UNITS,
                           description=DESCRIPTION, version=version, author=author,
                           license=license, default_experiment=default_experiment,
                           output_dependencies={},  # outputs change in fmi2DoStep only
                           validate=validate, platforms=platforms, log=log)
