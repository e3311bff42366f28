"""Session fixtures: VehicleRide.fmu and RigidOccupant.fmu built once; an ecos executable."""

from __future__ import annotations

import importlib.util
import os
import shutil
import stat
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


@pytest.fixture(scope="session")
def ecos_exe(tmp_path_factory) -> str:
    """Path of an executable ecos CLI (copied from ecospy and made executable if needed)."""
    for cand in (shutil.which("ecos"), str(ROOT / ".venv" / "bin" / "ecos")):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return cand
    spec = importlib.util.find_spec("ecospy")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("ecospy (ecos) not installed")
    binaries = Path(list(spec.submodule_search_locations)[0]) / "binaries"
    if not (binaries / "ecos").is_file():
        pytest.skip("ecospy ships no ecos executable for this platform")
    d = tmp_path_factory.mktemp("ecos")
    for name in ("ecos", "proxyfmu", "libecosc.so"):
        if (binaries / name).is_file():
            shutil.copy2(binaries / name, d / name)
            (d / name).chmod((d / name).stat().st_mode | stat.S_IXUSR)
    return str(d / "ecos")
