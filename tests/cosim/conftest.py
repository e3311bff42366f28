"""Session fixtures: VehicleRide.fmu and RigidOccupant.fmu built once; an ecos executable."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem + "_tables", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> dict[str, Path]:
    """Build both FMUs with seatmodel.fmu.builder (native loader, validated)."""
    pytest.importorskip("fmpy")
    pytest.importorskip("pythonfmu")
    from seatmodel.fmu.builder import build_fmu
    from seatmodel.vehicles.variables import (VEHICLE_ENUMERATIONS, VEHICLE_UNITS,
                                              VEHICLE_VARIABLES)

    out = tmp_path_factory.mktemp("fmus")
    ro = _load(ROOT / "fmu_src" / "RigidOccupant.py")
    vehicle = build_fmu(ROOT / "fmu_src" / "VehicleRide.py", model_identifier="VehicleRide",
                        variables=VEHICLE_VARIABLES, enumerations=VEHICLE_ENUMERATIONS,
                        units=VEHICLE_UNITS, out_dir=out, project_files=[ROOT / "seatmodel"],
                        requirements=("numpy", "scipy", "pythonfmu"),
                        description="7-DOF full-car ride model on an ISO 8608 road")
    occupant = build_fmu(ROOT / "fmu_src" / "RigidOccupant.py", model_identifier="RigidOccupant",
                         variables=ro.RIGID_OCCUPANT_VARIABLES, enumerations={},
                         units=ro.RIGID_OCCUPANT_UNITS, out_dir=out,
                         project_files=[ROOT / "seatmodel"], requirements=("numpy", "pythonfmu"),
                         description="rigid point-mass occupant")
    return {"vehicle": vehicle, "occupant": occupant}

