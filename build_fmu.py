"""Build SeatedHuman.fmu and VehicleRide.fmu (FMI 2.0 co-simulation) and validate them.

    python build_fmu.py [--out DIR]      (default DIR: build/fmu)

SeatedHuman.fmu is native: a C library over libmujoco (both in ``binaries/linux64/``) and the
model's data in ``resources/models/``; it needs no Python on the host. VehicleRide.fmu is a
pythonfmu slave behind the project's C bridge: it carries its own copy of the ``seatmodel``
package and needs the Python recorded in ``resources/python_interpreter.txt``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent


def build_all(out_dir: Path) -> list[Path]:
    """Build both FMUs into ``out_dir``; returns their paths."""
    sys.path.insert(0, str(REPO))
    import seatmodel
    from seatmodel.fmu.builder import build_fmu
    from seatmodel.fmu.seated_human import build_seated_human
    from seatmodel.vehicles.variables import (VEHICLE_ENUMERATIONS, VEHICLE_UNITS,
                                              VEHICLE_VARIABLES)

    meta = dict(version=seatmodel.__version__, author="seatmodel developers", license="MIT",
                default_experiment={"startTime": 0.0, "stopTime": 35.0, "stepSize": 0.001})
    common = dict(out_dir=out_dir, project_files=[REPO / "seatmodel"], **meta)
    human = build_seated_human(out_dir, **meta)
    vehicle = build_fmu(REPO / "fmu_src" / "VehicleRide.py", model_identifier="VehicleRide",
                        variables=VEHICLE_VARIABLES, enumerations=VEHICLE_ENUMERATIONS,
                        units=VEHICLE_UNITS, description="7-DOF full-car ride model on an "
                        "ISO 8608 road with a seat mounting point", **common)
    return [human, vehicle]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "fmu",
                        help="output folder (default: build/fmu)")
    args = parser.parse_args(argv)
    for path in build_all(args.out):
        print(f"built and validated {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
