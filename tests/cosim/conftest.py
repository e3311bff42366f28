"""Session fixtures: VehicleRide.fmu and RigidOccupant.fmu (native) built once; an ecos
executable."""

from __future__ import annotations

from pathlib import Path

import pytest



@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> dict[str, Path]:
    """Build VehicleRide.fmu and RigidOccupant.fmu (both native C, validated)."""
    pytest.importorskip("fmpy")
    from seatmodel.fmu.helper_fmus import build_rigid_occupant
    from seatmodel.fmu.vehicle_ride import build_vehicle_ride

    out = tmp_path_factory.mktemp("fmus")
    vehicle = build_vehicle_ride(out, platforms=["linux64"])
    occupant = build_rigid_occupant(out, platforms=["linux64"])
    return {"vehicle": vehicle, "occupant": occupant}

