"""Vehicle ride models that move the seat base: ISO 8608 roads and a 7-DOF full car.

:class:`FullCarModel` follows the steppable-model protocol of :mod:`seatmodel.fmu`
(inputs: the occupant's load on the seat; outputs: the seat mounting point's
motion); ``VehicleRide.fmu`` is its native C counterpart (``fmu_src/vehicle_ride/``), held to
it by ``tests/fmu/test_vehicle_native.py``.
"""

from seatmodel.vehicles.full_car import (
    FullCarModel, FullCarParams, SeatMount, natural_frequencies, seat_kinematics, state_space,
    static_tyre_loads,
)
from seatmodel.vehicles.road import (
    GD_N0_M3, ROAD_CLASSES, RoadParams, RoadProfile, displacement_psd, make_road,
)
from seatmodel.vehicles.variables import (
    VEHICLE_ENUMERATIONS, VEHICLE_UNITS, VEHICLE_VARIABLES, make_model,
)

__all__ = [
    "FullCarModel", "FullCarParams", "SeatMount", "natural_frequencies", "seat_kinematics",
    "state_space", "static_tyre_loads", "GD_N0_M3", "ROAD_CLASSES", "RoadParams", "RoadProfile",
    "displacement_psd", "make_road", "VEHICLE_ENUMERATIONS", "VEHICLE_UNITS",
    "VEHICLE_VARIABLES", "make_model",
]
