"""SeatedHuman FMU (FMI 2.0 co-simulation): the seated occupant of seatmodel.

Thin shell: the variable table is :data:`seatmodel.interface.SEATED_HUMAN_VARIABLES`, the
model :class:`seatmodel.simulator.Simulator` (one MuJoCo model generated from the same MJCF
builder as the Python API). Built by ``build_fmu.py``.
"""

from seatmodel.fmu.native import simulator_program
from seatmodel.fmu.slave_base import ModelSlave
from seatmodel.interface import ENUMERATIONS, SEATED_HUMAN_VARIABLES


def make_model(parameters, resources_dir):
    """Build the settled occupant model (imports MuJoCo on first use)."""
    from seatmodel.simulator import make_model as _make

    return _make(parameters, resources_dir)


class SeatedHuman(ModelSlave):
    """12-segment seated human (EHM) on a car seat, three backrest contact models."""

    variables = SEATED_HUMAN_VARIABLES
    model_factory = staticmethod(make_model)
    native_program = staticmethod(simulator_program)  # steps in the FMU binary, not Python
    enumerations = ENUMERATIONS
    model_description = ("Seated human (12-segment EHM with postural stabilisation) on a car "
                         "seat; inputs: 6-DOF seat acceleration; outputs: body motion and seat "
                         "loads")
