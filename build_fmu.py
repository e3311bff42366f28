"""Build SeatedHuman.fmu and VehicleRide.fmu (FMI 2.0 co-simulation) and validate them.

    python build_fmu.py [--out DIR]      (default DIR: build/fmu)

The checkout's entry point; an installed package does the same with ``seatmodel build-fmu``
(both call :func:`seatmodel.fmu.project.build_fmus`).

SeatedHuman.fmu is native: a C library over libmujoco (both in ``binaries/linux64/``) and the
model's data in ``resources/models/``; it needs no Python on the host. VehicleRide.fmu is
native too: plain C (``fmu_src/vehicle_ride/vehicle_ride.c``), no Python, no MuJoCo.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent


def build_all(out_dir: Path) -> list[Path]:
    """Build both FMUs into ``out_dir``; returns their paths."""
    sys.path.insert(0, str(REPO))  # this checkout's package, installed or not
    from seatmodel.fmu.project import build_fmus

    return build_fmus(out_dir)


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
