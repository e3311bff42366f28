"""Packaging that pyproject.toml cannot say: the FMU sources ship inside the package, and the
wheel carries the compiled C core of the Python API.

The checkout keeps the sources in ``fmu_src/`` (next to ``build_fmu.py``); a wheel installs
them as ``seatmodel/fmu_src/`` so that ``seatmodel build-fmu`` works from a plain
``pip install .`` (:func:`seatmodel.fmu.project.fmu_src_dir` finds either). The build also
compiles the core library (``seatmodel/_core/libseatcore.so``, :mod:`seatmodel.core`) with
gcc against the build environment's mujoco wheel, so the wheel is a platform wheel; an
editable install compiles it on first use into the user cache instead. Everything else is in
pyproject.toml.
"""

import sys
from pathlib import Path

from setuptools import find_namespace_packages, setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution


class BuildPyWithCore(build_py):
    """build_py, then the C core into ``<build>/seatmodel/_core/`` (not for editable
    installs: those find their sources in the checkout and build the core on first use)."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        sys.path.insert(0, self.build_lib)  # the package being built, with its fmu_src
        try:
            from seatmodel.core import write_packaged_core
        finally:
            sys.path.pop(0)
        write_packaged_core(Path(self.build_lib) / "seatmodel" / "_core")


class PlatformDistribution(Distribution):
    """A wheel with a compiled library is a platform wheel."""

    def has_ext_modules(self):
        return True


FMU_SRC = {"seatmodel.fmu_src": "fmu_src"}
FMU_SRC_PACKAGES = ["seatmodel.fmu_src", "seatmodel.fmu_src.seated_human", "seatmodel.fmu_src.vehicle_ride",
                    "seatmodel.fmu_src.rigid_occupant", "seatmodel.fmu_src.seat_signal"]

setup(
    cmdclass={"build_py": BuildPyWithCore},
    distclass=PlatformDistribution,
    packages=find_namespace_packages(include=["seatmodel", "seatmodel.*"]) + FMU_SRC_PACKAGES,
    package_dir=FMU_SRC,
    package_data={
        "seatmodel": ["data/*.csv", "data/*.json", "data/**/*"],
        "seatmodel.fmu_src.seated_human": ["*.c", "*.h"],
        "seatmodel.fmu_src.vehicle_ride": ["*.c", "*.h"],
        "seatmodel.fmu_src.rigid_occupant": ["*.c"],
        "seatmodel.fmu_src.seat_signal": ["*.c"],
    },
)
