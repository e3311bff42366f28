"""Build the FMUs of the plain C models (no MuJoCo, no Python): one function for all.

:func:`build_plain_fmu` compiles the model's one C file (``fmu_src/<model>/<model>.c``,
:data:`seatmodel.fmu.native_build.PLAIN_MODELS`) with the model-neutral FMU core and FMI 2.0
glue of ``fmu_src/seated_human/`` for every platform this machine can build
(:func:`seatmodel.fmu.native_build.compile_plain_platforms`: ``binaries/linux64/`` always,
``binaries/win64/`` with mingw-w64), writes the ``modelDescription.xml`` of the model's
variable table (the one table, also that of the generated ``config.h``), adds the given
resource files, zips and validates the FMU with fmpy.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Callable, Mapping, Sequence

from seatmodel.errors import FmuError
from seatmodel.fmu.model_description import write_model_description
from seatmodel.fmu.seated_human import (_EPOCH, content_guid, env_platforms, validate_written,
                                        write_fmu)

__all__ = ["build_plain_fmu"]


def build_plain_fmu(identifier: str, out_dir: Path, *, variables, enumerations, units,
                    description: str, resources: Sequence[Path] = (),
                    version: str | None = None, author: str | None = None,
                    license: str | None = None,  # noqa: A002 - FMI attribute name
                    default_experiment: Mapping[str, float] | None = None,
                    output_dependencies: Mapping[str, Sequence[str]] | None = None,
                    validate: bool = True, platforms: Sequence[str] | None = None,
                    log: Callable[[str], None] | None = None) -> Path:
    """Build ``out_dir/<identifier>.fmu`` (FMI 2.0 co-simulation, native plain C) and return
    its path.

    ``resources``: files copied into the FMU's ``resources/`` (by name). ``platforms``:
    ``None`` for every platform this machine can build, or the platforms required;
    ``SEATMODEL_FMU_PLATFORMS`` (comma-separated) sets the default, as for SeatedHuman.
    ``output_dependencies``: as for
    :func:`~seatmodel.fmu.model_description.write_model_description`.
    Raises :class:`~seatmodel.errors.FmuError` if a resource is missing, compiling or
    fmpy's validation fails.
    """
    from seatmodel.fmu.native_build import compile_plain_platforms  # noqa: PLC0415

    platforms = env_platforms(platforms)
    resources = [Path(r) for r in resources]
    missing = [str(r) for r in resources if not r.is_file()]
    if missing:
        raise FmuError(f"{identifier}: no such resource file(s) {', '.join(missing)}")
    final = Path(out_dir) / f"{identifier}.fmu"
    final.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="seatmodel_plain_") as tmp:
        binaries = compile_plain_platforms(identifier, Path(tmp) / "build", platforms,
                                           log=log)
        md_args = dict(model_identifier=identifier, model_name=identifier,
                       description=description, default_experiment=default_experiment,
                       version=version, author=author, license=license,
                       generation_tool="seatmodel.fmu.plain (native, plain C)",
                       output_dependencies=output_dependencies)
        probe = write_model_description(variables, enumerations, units, guid="{}",
                                        generation_date=_EPOCH, **md_args)
        guid = content_guid(binaries, resources, probe)  # same content -> same GUID
        xml = write_model_description(variables, enumerations, units, guid=guid, **md_args)
        write_fmu(final, xml, binaries, {p.name: p for p in resources})
    if validate:
        validate_written(final)
    return final
