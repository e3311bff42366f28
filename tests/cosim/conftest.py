"""Session fixtures: VehicleRide.fmu (native) and RigidOccupant.fmu (pythonfmu) built once; an
ecos executable."""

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
    """Build VehicleRide.fmu (native C, seatmodel.fmu.vehicle_ride) and RigidOccupant.fmu
    (pythonfmu, seatmodel.fmu.builder); both validated."""
    pytest.importorskip("fmpy")
    pytest.importorskip("pythonfmu")
    from seatmodel.fmu.builder import build_fmu
    from seatmodel.fmu.vehicle_ride import build_vehicle_ride

    out = tmp_path_factory.mktemp("fmus")
    ro = _load(ROOT / "fmu_src" / "RigidOccupant.py")
    vehicle = build_vehicle_ride(out, platforms=["linux64"])
    occupant = build_fmu(ROOT / "fmu_src" / "RigidOccupant.py", model_identifier="RigidOccupant",
                         variables=ro.RIGID_OCCUPANT_VARIABLES, enumerations={},
                         units=ro.RIGID_OCCUPANT_UNITS, out_dir=out,
                         project_files=[ROOT / "seatmodel"], requirements=("numpy", "pythonfmu"),
                         description="rigid point-mass occupant")
    return {"vehicle": vehicle, "occupant": occupant}

