"""Where seatmodel keeps things on disk: the package's FMU sources, the user's data folder
(calibrated parameters, built FMUs) and the user's cache (settled states, build downloads).

A leaf: it imports nothing of the package but :mod:`seatmodel.errors`, so every layer (the
occupant's tuning in :mod:`seatmodel.control`, the simulator's settled-state cache, the FMU
builders) reads its folders here and none of them imports another for a path.
"""

from __future__ import annotations

import os
from pathlib import Path

from seatmodel.errors import FmuError

__all__ = ["cache_dir", "fmu_src_dir", "package_dir", "repo_root", "settled_cache_dir",
           "user_calibrated_dir", "user_data_dir", "user_fmu_dir"]


def package_dir() -> Path:
    """The imported ``seatmodel`` package's folder."""
    return Path(__file__).resolve().parent


def repo_root() -> Path | None:
    """The checkout holding ``build_fmu.py`` and ``fmu_src/`` next to the imported package,
    or None (an installed package)."""
    root = package_dir().parent
    return root if (root / "build_fmu.py").is_file() and (root / "fmu_src").is_dir() else None


def fmu_src_dir() -> Path:
    """The FMU sources: ``seatmodel/fmu_src/`` of an installed package, else the checkout's
    ``fmu_src/``. Raises :class:`FmuError` if neither holds them."""
    candidates = [package_dir() / "fmu_src"]
    root = repo_root()
    if root is not None:
        candidates.append(root / "fmu_src")
    for d in candidates:
        if (d / "seated_human").is_dir() and (d / "vehicle_ride").is_dir():
            return d
    raise FmuError("the FMU sources are missing: looked in "
                   + ", ".join(str(d) for d in candidates)
                   + " (reinstall seatmodel from a wheel or a checkout)")


def user_data_dir() -> Path:
    """The user's seatmodel data folder: ``$XDG_DATA_HOME/seatmodel``, by default
    ``~/.local/share/seatmodel``."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "seatmodel"


def user_calibrated_dir() -> Path:
    """The user's calibrated parameters: ``$SEATMODEL_CALIBRATED_DIR``, else
    ``user_data_dir()/calibrated`` (by default ``~/.local/share/seatmodel/calibrated``).
    ``seatmodel calibrate --install`` writes there, and
    :func:`seatmodel.control.model_tuning` reads a file there before the shipped one."""
    env = os.environ.get("SEATMODEL_CALIBRATED_DIR", "").strip()
    return Path(env).expanduser() if env else user_data_dir() / "calibrated"


def user_fmu_dir() -> Path:
    """Where ``seatmodel build-fmu`` puts the FMUs outside a checkout: ``user_data_dir()/fmu``."""
    return user_data_dir() / "fmu"


def cache_dir() -> Path:
    """The user's seatmodel cache (downloads for the FMU build, settled states):
    ``$SEATMODEL_CACHE``, else ``$XDG_CACHE_HOME/seatmodel``, else ``~/.cache/seatmodel``."""
    if os.environ.get("SEATMODEL_CACHE"):
        return Path(os.environ["SEATMODEL_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "seatmodel"


def settled_cache_dir() -> Path | None:
    """Directory of the settled-state cache, or None when it is turned off.

    ``$SEATMODEL_SETTLED_CACHE`` (``0``, ``off``, ``no`` or ``false``: off; another value: that
    directory), else ``settled`` in the user cache (:func:`cache_dir`: ``$SEATMODEL_CACHE``,
    else ``$XDG_CACHE_HOME/seatmodel``, else ``~/.cache/seatmodel``, as the FMU build's
    downloads).
    """
    flag = os.environ.get("SEATMODEL_SETTLED_CACHE", "").strip()
    if flag.lower() in ("0", "off", "no", "false"):
        return None
    if flag:
        return Path(flag)
    return cache_dir() / "settled"
