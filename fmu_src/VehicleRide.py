"""VehicleRide FMU (FMI 2.0 co-simulation): 7-DOF full car on an ISO 8608 road.

Thin shell: the variable table and the model live in :mod:`seatmodel.vehicles`
(inputs: the occupant's force/moment on the seat; outputs: the seat mounting
point's motion, body/wheel/road/tyre signals). Built by ``build_fmu.py`` with
:func:`seatmodel.fmu.builder.build_fmu`.
"""

from seatmodel.fmu.slave_base import ModelSlave
from seatmodel.vehicles.variables import VEHICLE_ENUMERATIONS, VEHICLE_VARIABLES, make_model


class VehicleRide(ModelSlave):
    """7-DOF full-car ride model with a seat mounting point (two-way coupling)."""

    variables = VEHICLE_VARIABLES
    model_factory = staticmethod(make_model)
    enumerations = VEHICLE_ENUMERATIONS
    model_description = ("7-DOF linear full-car ride model on an ISO 8608 road; seat mounting "
                         "point motion out, occupant seat load in")
