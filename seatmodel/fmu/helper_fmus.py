"""Build the native helper FMUs RigidOccupant and SeatSignal (plain C) from their tables in
:mod:`seatmodel.fmu.helpers` (apart from them: the C config generator reads those tables, and
the builder needs the generator)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

from seatmodel.fmu.helpers import (RIGID_OCCUPANT_UNITS, RIGID_OCCUPANT_VARIABLES,
                                   SEAT_SIGNAL_UNITS, SEAT_SIGNAL_VARIABLES)
from seatmodel.fmu.plain import build_plain_fmu

__all__ = ["build_rigid_occupant", "build_seat_signal"]


def build_rigid_occupant(out_dir: Path, *, platforms: Sequence[str] | None = None,
                         log: Callable[[str], None] | None = None, **meta) -> Path:
    """Build the native ``out_dir/RigidOccupant.fmu`` (plain C); ``meta``: version, author,
    license, default_experiment, validate (:func:`seatmodel.fmu.plain.build_plain_fmu`)."""
    return build_plain_fmu("RigidOccupant", out_dir, variables=RIGID_OCCUPANT_VARIABLES,
                           enumerations={}, units=RIGID_OCCUPANT_UNITS,
                           description="rigid point-mass occupant on the seat (SeatedHuman "
                           "seat interface)", output_dependencies={}, platforms=platforms,
                           log=log, **meta)


def build_seat_signal(out_dir: Path, signal_csv: Path, *,
                      platforms: Sequence[str] | None = None,
                      log: Callable[[str], None] | None = None, **meta) -> Path:
    """Build the native ``out_dir/SeatSignal.fmu`` (plain C) replaying ``signal_csv`` (shipped
    as ``resources/signal.csv``); ``meta`` as for :func:`build_rigid_occupant`."""
    import shutil  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    with tempfile.TemporaryDirectory(prefix="seatmodel_signal_") as tmp:
        csv = Path(tmp) / "signal.csv"
        shutil.copyfile(signal_csv, csv)
        return build_plain_fmu("SeatSignal", out_dir, variables=SEAT_SIGNAL_VARIABLES,
                               enumerations={}, units=SEAT_SIGNAL_UNITS,
                               description="replay of a seat acceleration record "
                               "(resources/signal.csv)", resources=[csv],
                               output_dependencies={}, platforms=platforms, log=log, **meta)
