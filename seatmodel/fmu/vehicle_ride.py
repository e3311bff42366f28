"""Build the native VehicleRide.fmu: the 7-DOF full car on an ISO 8608 road in plain C.

:func:`build_vehicle_ride` compiles ``fmu_src/vehicle_ride/vehicle_ride.c`` (the model) with
the model-neutral FMU core and FMI 2.0 glue of ``fmu_src/seated_human/`` for every platform
this machine can build (:func:`seatmodel.fmu.native_build.compile_vehicle_platforms`:
``binaries/linux64/`` always, ``binaries/win64/`` with mingw-w64), writes the
``modelDescription.xml`` of :data:`seatmodel.vehicles.variables.VEHICLE_VARIABLES` (the one
variable table, also that of the generated ``config.h``), zips them and validates the FMU
with fmpy. The FMU has no Python, no MuJoCo and no resources: the C model synthesises the
road from the seed itself (numpy's ``default_rng`` reproduced), and
``tests/fmu/test_vehicle_native.py`` holds its numbers to the Python model
:class:`seatmodel.vehicles.FullCarModel`.
"""

from __future__ import annotations

import datetime
import hashlib
import os
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Callable, Mapping, Sequence

from seatmodel.errors import FmuError
from seatmodel.fmu.model_description import write_model_description
from seatmodel.fmu.seated_human import _zip_entry

__all__ = ["DESCRIPTION", "MODEL_IDENTIFIER", "build_vehicle_ride"]

MODEL_IDENTIFIER = "VehicleRide"
DESCRIPTION = "7-DOF full-car ride model on an ISO 8608 road with a seat mounting point"
_EPOCH = datetime.datetime(2000, 1, 1, tzinfo=datetime.timezone.utc)  # date of the GUID probe


def build_vehicle_ride(out_dir: Path, *, version: str | None = None, author: str | None = None,
                       license: str | None = None,  # noqa: A002 - FMI attribute name
                       default_experiment: Mapping[str, float] | None = None,
                       validate: bool = True,
                       platforms: Sequence[str] | None = None,
                       log: Callable[[str], None] | None = None) -> Path:
    """Build ``out_dir/VehicleRide.fmu`` (FMI 2.0 co-simulation, native) and return its path.

    ``platforms``: ``None`` for every platform this machine can build (linux64, and win64
    with mingw-w64), or the platforms required; ``SEATMODEL_FMU_PLATFORMS``
    (comma-separated) sets the default, as for SeatedHuman. ``log`` receives the note that
    a platform was left out (default: stderr).
    Raises :class:`~seatmodel.errors.FmuError` if compiling or fmpy's validation fails.
    """
    from seatmodel.fmu.native_build import compile_vehicle_platforms  # noqa: PLC0415
    from seatmodel.vehicles.variables import (VEHICLE_ENUMERATIONS,  # noqa: PLC0415
                                              VEHICLE_UNITS, VEHICLE_VARIABLES)

    if platforms is None and os.environ.get("SEATMODEL_FMU_PLATFORMS"):
        platforms = [p.strip() for p in os.environ["SEATMODEL_FMU_PLATFORMS"].split(",")
                     if p.strip()]
    final = Path(out_dir) / f"{MODEL_IDENTIFIER}.fmu"
    final.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="seatmodel_vehicle_") as tmp:
        binaries = compile_vehicle_platforms(Path(tmp) / "build", platforms, log=log)
        h = hashlib.sha256()  # same binaries and variable table -> same GUID
        for platform in sorted(binaries):
            for path in binaries[platform]:
                h.update(f"{platform}/{path.name}".encode())
                h.update(path.read_bytes())
        md_args = dict(model_identifier=MODEL_IDENTIFIER, model_name=MODEL_IDENTIFIER,
                       description=DESCRIPTION, default_experiment=default_experiment,
                       version=version, author=author, license=license,
                       generation_tool="seatmodel.fmu.vehicle_ride (native, plain C)",
                       output_dependencies={})  # outputs change in fmi2DoStep only
        probe = write_model_description(VEHICLE_VARIABLES, VEHICLE_ENUMERATIONS, VEHICLE_UNITS,
                                        guid="{}", generation_date=_EPOCH, **md_args)
        h.update(probe.encode())
        guid = "{" + str(uuid.UUID(h.hexdigest()[:32])) + "}"
        xml = write_model_description(VEHICLE_VARIABLES, VEHICLE_ENUMERATIONS, VEHICLE_UNITS,
                                      guid=guid, **md_args)
        part = final.with_suffix(".fmu.part")
        with zipfile.ZipFile(part, "w") as zout:
            _zip_entry(zout, "modelDescription.xml", xml.encode("utf-8"))
            for platform in sorted(binaries):
                for path in binaries[platform]:
                    _zip_entry(zout, f"binaries/{platform}/{path.name}", path.read_bytes(),
                               executable=True)
        os.replace(part, final)
    if validate:
        from fmpy.validation import validate_fmu  # noqa: PLC0415

        problems = validate_fmu(str(final))
        if problems:
            raise FmuError(f"{final} fails fmpy validation:\n  " + "\n  ".join(problems))
    return final
