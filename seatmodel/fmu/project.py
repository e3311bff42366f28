"""Where this checkout's FMUs live and how to build them (for the command line).

The FMU sources (``fmu_src/``, ``build_fmu.py``) sit next to the ``seatmodel`` package in a
checkout; an editable install (the Quickstart's) finds them there.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import seatmodel


def repo_root() -> Path | None:
    """The checkout holding ``build_fmu.py`` next to the package, or None."""
    root = Path(seatmodel.__file__).resolve().parent.parent
    return root if (root / "build_fmu.py").is_file() and (root / "fmu_src").is_dir() else None


def default_fmu_dir() -> Path:
    """``<checkout>/build/fmu`` for a checkout, else ``./build/fmu``."""
    root = repo_root()
    return (root if root is not None else Path.cwd()) / "build" / "fmu"


def build_project_fmus(out_dir: Path | None = None) -> list[Path]:
    """Build SeatedHuman.fmu and VehicleRide.fmu with the checkout's ``build_fmu.py``."""
    root = repo_root()
    if root is None:
        raise FileNotFoundError("the FMU sources (build_fmu.py, fmu_src/) are not next to the "
                                "installed seatmodel package: build the FMUs in a checkout "
                                "with 'python build_fmu.py' and pass --fmu PATH")
    spec = importlib.util.spec_from_file_location("seatmodel_build_fmu", root / "build_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.build_all(Path(out_dir) if out_dir is not None else default_fmu_dir())
