"""seatmodel: seated-human vibration model (EHM) in MuJoCo, packaged as an FMI 2.0 FMU.

Public entry points (contract v1): :func:`simulate`, :class:`Simulator`, :class:`Result`, and
the modules :mod:`seatmodel.excitation`, :mod:`seatmodel.analysis`, :mod:`seatmodel.iso2631`.
They are imported on first use, so ``import seatmodel`` (and the ``seatmodel`` command's
``--help``) stays fast.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"
__all__ = ["simulate", "Simulator", "Result", "analysis", "excitation", "iso2631", "cosim",
           "targets", "validation", "calibration", "lumped", "render", "linearize", "LinearModel",
           "linear", "sweep", "parametric"]

_FROM_SIMULATOR = ("simulate", "Simulator", "Result")
_FROM_LINEAR = ("linearize", "LinearModel")
_MODULES = ("analysis", "excitation", "iso2631", "cosim", "targets", "validation",
            "calibration", "lumped", "render", "plotting", "interface", "config", "scene",
            "linear", "sweep", "parametric")


def __getattr__(name: str):
    if name in _FROM_SIMULATOR:
        return getattr(importlib.import_module(".simulator", __name__), name)
    if name in _FROM_LINEAR:
        return getattr(importlib.import_module(".linear", __name__), name)
    if name in _MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'seatmodel' has no attribute {name!r}")
