"""Build the native SeatedHuman.fmu: a C library over libmujoco and the model's data.

:func:`build_seated_human` compiles ``fmu_src/seated_human`` for every platform this machine
can build (:func:`seatmodel.fmu.native_build.compile_platforms`: ``binaries/linux64/``
always, ``binaries/win64/`` with mingw-w64), writes the model files of every enumeration
combination (:func:`seatmodel.fmu.model_files.write_model_files`) and the
``modelDescription.xml`` of the contract's variable table (one for all platforms), zips
them into an FMU and validates it with fmpy. The FMU holds no Python: ``resources/`` is data
only.

``fmi_version="3.0"`` builds the FMI 3.0 co-simulation FMU of the same C model and data
(``fmu_src/seated_human/fmi3_glue.c`` in place of ``fmi2_glue.c``) into
``out_dir/fmi3/SeatedHuman.fmu``, with the FMI 3.0 platform folders ``binaries/x86_64-linux/``
and ``binaries/x86_64-windows/`` and the FMI 3.0 ``modelDescription.xml``
(:func:`~seatmodel.fmu.model_description.write_model_description_fmi3`).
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
from seatmodel.fmu.model_description import (write_model_description,
                                              write_model_description_fmi3)
from seatmodel.interface import ENUMERATIONS, SEATED_HUMAN_VARIABLES, UNITS

__all__ = ["FMI3_DIR", "FMI3_PLATFORMS", "MODEL_IDENTIFIER", "build_seated_human",
           "fmu_path"]

MODEL_IDENTIFIER = "SeatedHuman"
_EPOCH = datetime.datetime(2000, 1, 1, tzinfo=datetime.timezone.utc)  # date of the GUID probe
DESCRIPTION = ("Seated human vibration model (EHM) on a car seat with three backrest contact "
               "models")
FMI3_DIR = "fmi3"
"""The FMI 3.0 FMU's folder in the build folder: ``<out>/fmi3/SeatedHuman.fmu``."""
FMI3_PLATFORMS = {"linux64": "x86_64-linux", "win64": "x86_64-windows"}
"""FMI 3.0's name of each binaries folder (platform tuples) for the FMI 2.0 names."""


def fmu_path(out_dir: Path, fmi_version: str = "2.0") -> Path:
    """Where :func:`build_seated_human` puts the FMU of ``fmi_version`` in ``out_dir``."""
    if fmi_version == "3.0":
        return Path(out_dir) / FMI3_DIR / f"{MODEL_IDENTIFIER}.fmu"
    if fmi_version == "2.0":
        return Path(out_dir) / f"{MODEL_IDENTIFIER}.fmu"
    raise FmuError(f"FMI version {fmi_version!r}: choose from ['2.0', '3.0']")


def _zip_entry(zout: zipfile.ZipFile, name: str, data: bytes, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o100755 if executable else 0o100644) << 16
    zout.writestr(info, data)


def write_fmu(final: Path, model_description: str, binaries: Mapping[str, Sequence[Path]],
              resources: Mapping[str, Path]) -> None:
    """Zip an FMU into ``final`` atomically (through ``<final>.part``): the model
    description, ``binaries/<platform>/<file>`` and ``resources/<name>`` for each
    ``resources`` name -> file."""
    part = final.with_suffix(".fmu.part")
    with zipfile.ZipFile(part, "w") as zout:
        _zip_entry(zout, "modelDescription.xml", model_description.encode("utf-8"))
        for platform in sorted(binaries):
            for path in binaries[platform]:
                _zip_entry(zout, f"binaries/{platform}/{path.name}", path.read_bytes(),
                           executable=True)
        for name, path in resources.items():
            _zip_entry(zout, f"resources/{name}", path.read_bytes())
    os.replace(part, final)


def env_platforms(platforms: Sequence[str] | None) -> Sequence[str] | None:
    """``platforms``, or if ``None`` those of ``SEATMODEL_FMU_PLATFORMS`` (comma-separated;
    ``None`` if it is not set)."""
    if platforms is None and os.environ.get("SEATMODEL_FMU_PLATFORMS"):
        platforms = [p.strip() for p in os.environ["SEATMODEL_FMU_PLATFORMS"].split(",")
                     if p.strip()]
    return platforms


def content_guid(binaries: Mapping[str, Sequence[Path]], files: Sequence[Path],
                 probe: str) -> str:
    """The GUID of an FMU's content: the same binaries, data files and model description
    ``probe`` (written with an empty GUID and a fixed date) give the same GUID."""
    h = hashlib.sha256()
    for platform in sorted(binaries):
        for path in binaries[platform]:
            h.update(f"{platform}/{path.name}".encode())
            h.update(path.read_bytes())
    for path in files:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    h.update(probe.encode())
    return "{" + str(uuid.UUID(h.hexdigest()[:32])) + "}"


def validate_written(fmu: Path) -> None:
    """Raise :class:`FmuError` listing fmpy's problems with ``fmu``, if any."""
    from fmpy.validation import validate_fmu  # noqa: PLC0415

    problems = validate_fmu(str(fmu))
    if problems:
        raise FmuError(f"{fmu} fails fmpy validation:\n  " + "\n  ".join(problems))


def build_seated_human(out_dir: Path, *, version: str | None = None, author: str | None = None,
                       license: str | None = None,  # noqa: A002 - FMI attribute name
                       default_experiment: Mapping[str, float] | None = None,
                       validate: bool = True,
                       platforms: Sequence[str] | None = None,
                       log: Callable[[str], None] | None = None,
                       fmi_version: str = "2.0") -> Path:
    """Build ``out_dir/SeatedHuman.fmu`` (``fmi_version="3.0"``:
    ``out_dir/fmi3/SeatedHuman.fmu``, :func:`fmu_path`) and return its path.

    ``platforms``: ``None`` for every platform this machine can build (linux64, and win64
    with mingw-w64; without it a message says how to install it), or the platforms
    required, e.g. ``("linux64", "win64")``. The environment variable
    ``SEATMODEL_FMU_PLATFORMS`` (comma-separated) sets the default. ``log`` receives the
    note that a platform was left out (default: stderr).
    Raises :class:`~seatmodel.errors.FmuError` if compiling or fmpy's validation fails.
    """
    from seatmodel.fmu.model_files import write_model_files  # noqa: PLC0415
    from seatmodel.fmu.native_build import compile_platforms  # noqa: PLC0415

    platforms = env_platforms(platforms)
    final = fmu_path(out_dir, fmi_version)
    final.parent.mkdir(parents=True, exist_ok=True)
    fmi3 = fmi_version == "3.0"
    with tempfile.TemporaryDirectory(prefix="seatmodel_native_") as tmp:
        tmp = Path(tmp)
        binaries = compile_platforms(tmp / "build", platforms, log=log,
                                     fmi_version=fmi_version)
        if fmi3:
            binaries = {FMI3_PLATFORMS[p]: paths for p, paths in binaries.items()}
        models = tmp / "resources" / "models"
        model_files = write_model_files(models)
        md_args = dict(model_identifier=MODEL_IDENTIFIER, model_name=MODEL_IDENTIFIER,
                       description=DESCRIPTION, default_experiment=default_experiment,
                       version=version, author=author, license=license,
                       generation_tool="seatmodel.fmu.seated_human (native, libmujoco)",
                       # no direct feedthrough: an input set between steps moves no output
                       # before the next fmi2DoStep; at initialization they follow from the
                       # parameters alone (contract v3)
                       output_dependencies={})
        write = write_model_description_fmi3 if fmi3 else write_model_description
        token = "instantiation_token" if fmi3 else "guid"
        probe = write(SEATED_HUMAN_VARIABLES, ENUMERATIONS, UNITS, generation_date=_EPOCH,
                      **{token: "{}"}, **md_args)
        guid = content_guid(binaries, sorted(model_files), probe)
        xml = write(SEATED_HUMAN_VARIABLES, ENUMERATIONS, UNITS, **{token: guid}, **md_args)
        write_fmu(final, xml, binaries, {f"models/{p.name}": p for p in sorted(model_files)})
    if validate:
        validate_written(final)
    return final
