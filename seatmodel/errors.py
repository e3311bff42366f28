"""Exception classes of seatmodel."""


class SeatModelError(Exception):
    """Base class of every error seatmodel raises on purpose."""


class SimulationError(SeatModelError):
    """The physics became invalid (non-finite state, instability)."""


class FmuError(SeatModelError):
    """An FMU call failed; the message carries the FMU's log."""
