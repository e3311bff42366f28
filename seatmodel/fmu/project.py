"""The project's FMUs: where their sources are, how to build them, where a built one is found.

The C sources of the FMUs live in the checkout's ``fmu_src/``; a wheel ships
them inside the package as ``seatmodel/fmu_src/`` (``setup.py``), so an installed package
builds the FMUs with no checkout (:func:`build_fmus`, the ``seatmodel build-fmu`` command).

Commands that run an FMU take ``--fmu PATH``; without it :func:`find_fmu` looks, in this
order, in

1. ``<checkout>/build/fmu`` when the package is imported from a checkout (what
   ``python build_fmu.py`` and the Quickstart build);
2. the user's FMU folder :func:`user_fmu_dir`: ``$XDG_DATA_HOME/seatmodel/fmu``, by default
   ``~/.local/share/seatmodel/fmu``.

``seatmodel build-fmu`` writes to the first of these that applies (:func:`default_fmu_dir`),
so what it builds is what the commands find. Nothing is built behind the user's back.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Callable, Sequence

import seatmodel
from seatmodel.errors import FmuError
# the folders live in the leaf seatmodel.paths (re-exported here, where they always were)
from seatmodel.paths import (fmu_src_dir, repo_root, user_calibrated_dir, user_data_dir,
                             user_fmu_dir)

__all__ = ["build_fmus", "default_fmu_dir", "find_fmu", "fmu_search_dirs",
           "fmu_src_dir", "repo_root", "user_calibrated_dir", "user_data_dir", "user_fmu_dir"]

BUILD_HINT = "seatmodel build-fmu"
"""The command that builds the FMUs where :func:`find_fmu` looks."""

C_TOOLS = ("gcc", "objdump")
C_TOOLS_INSTALL = "apt-get install gcc binutils"
"""What building the linux64 binaries needs, and how to get it on Debian/Ubuntu."""


def fmu_search_dirs() -> list[Path]:
    """The folders :func:`find_fmu` looks in, in order: the checkout's ``build/fmu`` (only
    when the package is imported from a checkout), then :func:`user_fmu_dir`."""
    root = repo_root()
    dirs = [root / "build" / "fmu"] if root is not None else []
    return dirs + [user_fmu_dir()]


def default_fmu_dir() -> Path:
    """Where ``seatmodel build-fmu`` writes without ``--out``: the first folder of
    :func:`fmu_search_dirs`."""
    return fmu_search_dirs()[0]


def find_fmu(name: str) -> Path:
    """``<name>.fmu`` from the first folder of :func:`fmu_search_dirs` that has one.

    Raises ``FileNotFoundError`` with one line naming the folders searched and the command
    that builds it."""
    dirs = fmu_search_dirs()
    for d in dirs:
        path = d / f"{name}.fmu"
        if path.is_file():
            return path
    raise FileNotFoundError(f"no {name}.fmu in {' or '.join(map(str, dirs))}: build it with "
                            f"'{BUILD_HINT}' (about a minute) or pass --fmu PATH")


def _check_tools() -> None:
    missing = [t for t in C_TOOLS if shutil.which(t) is None]
    if missing:
        raise FmuError(f"{' and '.join(missing)} not found: building the FMUs needs a C "
                       f"compiler and binutils ({C_TOOLS_INSTALL})")


def build_fmus(out_dir: Path | None = None, *, platforms: Sequence[str] | None = None,
               log: Callable[[str], None] | None = None) -> list[Path]:
    """Build and validate ``SeatedHuman.fmu`` (native, FMI 2.0), ``fmi3/SeatedHuman.fmu``
    (the same native model as FMI 3.0) and ``VehicleRide.fmu`` (native, plain C:
    :func:`seatmodel.fmu.vehicle_ride.build_vehicle_ride`) into ``out_dir`` (default
    :func:`default_fmu_dir`); returns their paths.

    ``platforms``: the binaries required (see
    :func:`seatmodel.fmu.seated_human.build_seated_human`); ``None`` builds linux64 and, with
    mingw-w64, win64. ``log`` receives the build's notes (default: stderr). Raises
    :class:`FmuError` with one line first (a missing compiler, a failed compile or
    validation)."""
    from seatmodel.fmu.seated_human import build_seated_human  # noqa: PLC0415
    from seatmodel.fmu.vehicle_ride import build_vehicle_ride  # noqa: PLC0415

    _check_tools()
    out_dir = Path(out_dir) if out_dir is not None else default_fmu_dir()
    meta = dict(version=seatmodel.__version__, author="seatmodel developers", license="MIT",
                default_experiment={"startTime": 0.0, "stopTime": 35.0, "stepSize": 0.001})
    human = build_seated_human(out_dir, platforms=platforms, log=log, **meta)
    human3 = build_seated_human(out_dir, platforms=platforms, log=log, fmi_version="3.0",
                                **meta)
    vehicle = build_vehicle_ride(out_dir, platforms=platforms, log=log, **meta)
    return [human, human3, vehicle]
