"""SeatSignal as a pythonfmu slave (thin shell; the FMUs the project builds are native C,
:func:`seatmodel.fmu.helper_fmus.build_seat_signal`). The table and the model live in
:mod:`seatmodel.fmu.helpers`."""

from seatmodel.fmu.helpers import (  # noqa: F401 - re-exported for builders of this script
    SEAT_SIGNAL_UNITS, SEAT_SIGNAL_VARIABLES, SignalModel, make_signal,
)
from seatmodel.fmu.slave_base import ModelSlave


class SeatSignal(ModelSlave):
    """Replays resources/signal.csv as seat accelerations."""

    variables = SEAT_SIGNAL_VARIABLES
    model_factory = staticmethod(make_signal)
    model_description = "replay of a seat acceleration record (resources/signal.csv)"
