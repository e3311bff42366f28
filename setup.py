"""Packaging that pyproject.toml cannot say: the FMU sources ship inside the package.

The checkout keeps them in ``fmu_src/`` (next to ``build_fmu.py``); a wheel installs them as
``seatmodel/fmu_src/`` so that ``seatmodel build-fmu`` works from a plain ``pip install .``
(:func:`seatmodel.fmu.project.fmu_src_dir` finds either). Everything else is in
pyproject.toml.
"""

from setuptools import find_namespace_packages, setup

FMU_SRC = {"seatmodel.fmu_src": "fmu_src"}
FMU_SRC_PACKAGES = ["seatmodel.fmu_src", "seatmodel.fmu_src.seated_human", "seatmodel.fmu_src.vehicle_ride",
                    "seatmodel.fmu_src.rigid_occupant", "seatmodel.fmu_src.seat_signal"]

setup(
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
