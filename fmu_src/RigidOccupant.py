"""RigidOccupant as a pythonfmu slave (thin shell; the FMUs the project builds are native C,
:func:`seatmodel.fmu.helper_fmus.build_rigid_occupant`). The table and the model live in
:mod:`seatmodel.fmu.helpers`."""

from seatmodel.fmu.helpers import (  # noqa: F401 - re-exported for builders of this script
    LOAD_NAMES, RIGID_OCCUPANT_UNITS, RIGID_OCCUPANT_VARIABLES, RigidOccupantModel,
    make_rigid_occupant,
)
from seatmodel.fmu.slave_base import ModelSlave


class RigidOccupant(ModelSlave):
    """Rigid point-mass occupant with the SeatedHuman seat interface."""

    variables = RIGID_OCCUPANT_VARIABLES
    model_factory = staticmethod(make_rigid_occupant)
    model_description = "rigid point-mass occupant on the seat (SeatedHuman seat interface)"
