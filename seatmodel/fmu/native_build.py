"""Build the native SeatedHuman FMU binary (build time only; no Python runs in the FMU).

``SeatedHuman.so`` is C over libmujoco (``fmu_src/seated_human/``; installed as
``seatmodel/fmu_src/seated_human/``, :func:`~seatmodel.paths.fmu_src_dir`): ``instance.c``
is the version-neutral FMU core (instances, modes, value dispatch, messages, FMU states),
``fmi2_glue.c`` and ``fmi3_glue.c`` the thin FMI 2.0 and FMI 3.0 co-simulation glues over it
(one per library: ``fmi_version`` of the compile functions), ``seated_human.c`` the model.
They include ``config.h``,
which :func:`write_config_header` generates from the Python package's own tables, so the
variable table, value references, ranges, enumerations and the simulator constants exist
once, in Python:

- :data:`seatmodel.interface.SEATED_HUMAN_VARIABLES` (value reference = table index) and
  :data:`seatmodel.interface.ENUMERATIONS`;
- :data:`seatmodel.simulator.SETTLE_S`, :data:`~seatmodel.simulator.SENSOR_LIMIT` and the
  names settling uses (:data:`~seatmodel.simulator.BASE_JOINT`, ``OCCUPANT_JOINT``,
  ``SETPOINT_PREFIXES``);
- :data:`TIME_RTOL`, :data:`TIME_ATOL` and :data:`STATE_MAGIC` (here).

:func:`compile_seated_human` compiles and links against the ``mujoco`` wheel's libmujoco
(copied next to the library, found through RPATH ``$ORIGIN``) and checks the result: only
``fmi2*`` and ``seatmodel_*`` exported, no libpython, no glibc symbol version newer than
libmujoco itself requires.

:func:`compile_seated_human_win64` cross-compiles the same sources with mingw-w64 into
``SeatedHuman.dll`` for ``binaries/win64/``, next to the ``mujoco.dll`` of the ``mujoco``
release's Windows wheel (:func:`win64_mujoco`: downloaded once with pip, then cached, so
later builds work offline). The DLL has no import of ``mujoco.dll``: it loads the one beside
itself by full path (``fmu_src/seated_human/platform.c``). :func:`check_win64_binary` makes
sure it imports nothing but Windows and its C runtime, and that ``mujoco.dll`` needs no
more than Windows and the Microsoft Visual C++ runtime. :func:`compile_platforms` builds
every platform the machine can build; without mingw-w64 it says how to install it and
builds linux64 only.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Callable, Iterable, Sequence

from seatmodel.errors import FmuError
from seatmodel.paths import cache_dir  # the user's cache (build downloads), importable here
from seatmodel.paths import fmu_src_dir  # the installed package's or the checkout's

__all__ = ["FMI_GLUES", "MODEL_IDENTIFIER", "PLATFORMS", "check_win64_binary",
           "compile_core", "compile_platforms", "compile_seated_human", "compile_seated_human_win64",
           "export_re", "fmu_src_dir", "mingw_missing", "win64_mujoco", "write_config_header"]

MODEL_IDENTIFIER = "SeatedHuman"
STATE_MAGIC = b"SMFMUST1"
"""First 8 bytes of a serialized FMU state of every native FMU (``config.h``)."""
#: Relative / absolute tolerance (s) of the communication-point check in ``fmi2DoStep``.
TIME_RTOL = 1e-9
TIME_ATOL = 1e-9
VEHICLE_IDENTIFIER = "VehicleRide"
C_FLAGS = ("-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-ffp-contract=off",
           "-std=gnu11", "-Wall", "-Wextra")
"""Compiler flags. ``-ffp-contract=off``: no fused multiply-add, so that every product and
sum of these sources is rounded as written, whichever compiler (gcc, mingw) builds them."""
HOST_ONLY = ("c_host.c", "c_host3.c", "core_api.c")
"""Sources of ``fmu_src/seated_human`` that are not part of the FMU library (test hosts; the
Python API's entry points)."""
CORE_SOURCES = ("seated_human.c", "platform.c", "checks.c", "core_api.c")
"""The sources of the core library the Python API runs (:func:`compile_core`)."""
FMI_GLUES = {"2.0": "fmi2_glue.c", "3.0": "fmi3_glue.c"}
"""The glue source of each FMI version; a library has exactly one of them."""


def _fmi_prefix(fmi_version: str) -> str:
    """``fmi2`` / ``fmi3``: the prefix of the FMI functions of ``fmi_version``."""
    if fmi_version not in FMI_GLUES:
        raise FmuError(f"FMI version {fmi_version!r}: choose from {list(FMI_GLUES)}")
    return "fmi" + fmi_version.split(".")[0]


def export_re(fmi_version: str = "2.0") -> re.Pattern:
    """What a library of ``fmi_version`` may export: its FMI functions and ``seatmodel_*``."""
    return re.compile(rf"^({_fmi_prefix(fmi_version)}\w+|seatmodel_\w+)$")


EXPORT_RE = export_re("2.0")

PLATFORMS = ("linux64", "win64")
WIN64_CC = "x86_64-w64-mingw32-gcc"
WIN64_OBJDUMP = "x86_64-w64-mingw32-objdump"
MINGW_INSTALL = "apt-get install gcc-mingw-w64-x86-64 wine"
"""How to get the win64 toolchain (and wine, to test it) on Debian/Ubuntu."""
WIN64_C_FLAGS = ("-O2", "-shared", "-ffp-contract=off", "-std=gnu11", "-Wall", "-Wextra",
                 "-D__USE_MINGW_ANSI_STDIO=1")
"""win64 compiler flags: those of linux64 that apply to a DLL (exports are ``dllexport``
ones, platform.h), and mingw's own correctly rounded printf/strtod (also set in the
sources), so that the MJCF text is the same as on Linux."""
WIN64_LINK_FLAGS = ("-s", "-static-libgcc", "-Wl,--no-undefined", "-Wl,--no-insert-timestamp",
                    "-Wl,--disable-auto-image-base")
"""``-static-libgcc``: no libgcc_s DLL to ship (the win32-thread mingw needs no winpthread
either); ``--no-insert-timestamp`` and a fixed image base (not one hashed from the output
path; the DLL is relocatable anyway): the same sources give the same DLL (and FMU GUID)."""
WIN64_SYSTEM_DLLS = re.compile(r"^(kernel32\.dll|msvcrt\.dll|ucrtbase\.dll|"
                               r"api-ms-win-crt-[a-z0-9-]+\.dll)$", re.IGNORECASE)
"""What SeatedHuman.dll may import: Windows itself and the C runtime every Windows has."""
WIN64_MSVC_RUNTIME = re.compile(r"^(vcruntime140(_1)?\.dll|msvcp140(_[a-z0-9_]+)?\.dll)$",
                                re.IGNORECASE)
"""What mujoco.dll may import besides: the Microsoft Visual C++ 2015-2022 runtime."""


# ------------------------------------------------------------------ config.h
def _c_str(text: str) -> str:
    if not text.isascii():
        raise FmuError(f"non-ASCII text {text!r} cannot go into the FMU's C tables")
    return json.dumps(text)  # a valid C string literal for ASCII text


def _c_double(x: float | int | None) -> str:
    if x is None:
        return "0.0"
    return repr(float(x))  # shortest round-trip text: the C compiler reads the same double


def _macro(name: str) -> str:
    return re.sub(r"[^0-9A-Za-z]", "_", name).upper()


def _table(table, enumerations) -> tuple[dict[str, int], list[str], list[str], list[str],
                                        list[str]]:
    """The generated C tables of a variable table: (count per causality, parameter macros,
    variable rows, enumeration item arrays, enumeration rows)."""
    enums = list(enumerations)
    pos = {"input": 0, "output": 0, "parameter": 0}
    rows, par_macros = [], []
    for vr, v in enumerate(table):
        if v.causality not in pos:
            raise FmuError(f"variable {v.name!r}: causality {v.causality!r} is not supported "
                           "by the native FMU")
        if v.kind not in ("Real", "Integer", "Enumeration"):
            raise FmuError(f"variable {v.name!r}: kind {v.kind!r} is not supported")
        k = pos[v.causality]
        pos[v.causality] += 1
        if v.causality == "parameter":
            par_macros.append(f"#define SM_PAR_{_macro(v.name)} {k} /* {v.name}, vr {vr} */")
        enum = enums.index(v.declared_type) if v.kind == "Enumeration" else -1
        rows.append(
            f"    {{{_c_str(v.name)}, {_c_str(v.unit)}, SM_{v.causality.upper()}, "
            f"SM_{v.kind.upper()}, SM_{v.variability.upper()}, {k}, "
            f"{int(v.start is not None)}, {_c_double(v.start)}, "
            f"{int(v.min is not None)}, {_c_double(v.min)}, "
            f"{int(v.max is not None)}, {_c_double(v.max)}, {enum}, "
            f"{int(v.sentinel is not None)}, {_c_double(v.sentinel)}, "
            f"{_c_double(v.explicit_min if v.explicit_min is not None else v.min)}}}, /* vr {vr} */")
    enum_items, enum_rows = [], []
    for j, (type_name, items) in enumerate(enumerations.items()):
        names = ", ".join(_c_str(n) for n, _ in items)
        enum_items.append(f"static const char *const SM_ENUM_ITEMS_{j}[] = {{{names}}};")
        enum_rows.append(f"    {{{_c_str(type_name)}, {len(items)}, SM_ENUM_ITEMS_{j}}},")
    return pos, par_macros, rows, enum_items, enum_rows


_TYPES = [
    "typedef enum { SM_INPUT, SM_OUTPUT, SM_PARAMETER } SmCausality;",
    "typedef enum { SM_REAL, SM_INTEGER, SM_ENUMERATION } SmKind;",
    "typedef enum { SM_CONTINUOUS, SM_DISCRETE, SM_FIXED, SM_TUNABLE } SmVariability;",
    "",
    "typedef struct {",
    "    const char *name;",
    "    const char *unit;",
    "    SmCausality causality;",
    "    SmKind kind;",
    "    SmVariability variability;",
    "    int pos; /* index among the variables of its causality */",
    "    int has_start;",
    "    double start;",
    "    int has_min;",
    "    double min;",
    "    int has_max;",
    "    double max;",
    "    int enumeration; /* index into SM_ENUMERATIONS, -1 if none */",
    "    int has_sentinel; /* a start value with a meaning of its own (SM_SHIPPED_VALUE) */",
    "    double sentinel;",
    "    double explicit_min; /* lower bound of the other values (min if no sentinel) */",
    "} SmVariable;",
    "",
    "typedef struct {",
    "    const char *type_name;",
    "    int n_items; /* item values are 1 .. n_items */",
    "    const char *const *items;",
    "} SmEnumeration;",
    "",
]
"""The C types of the generated tables (the same for every model)."""


def _config_text() -> str:
    from seatmodel.interface import ENUMERATIONS, SEATED_HUMAN_VARIABLES, SHIPPED_VALUE
    from seatmodel.names import (BASE_JOINT, OCCUPANT_JOINT, SETPOINT_PREFIXES,
                                 SETTLE_FLOOR_PREFIX)
    from seatmodel.runtime import (DISPLACEMENT_LIMIT_M, FEATURE_NAMES, RESTRAINT_FEATURES,
                                   SENSOR_LIMIT, SETTLE_S)
    from seatmodel.steps import REMAINDER_MIN, STEP_TOLERANCE

    from seatmodel.seat.restraints import LEGACY, PARAMETERS as RESTRAINT_PARAMETERS

    table = SEATED_HUMAN_VARIABLES

    par_pos = {v.name: i for i, v in enumerate(v for v in table if v.causality == "parameter")}
    feature_macros = [f"#define SM_FEATURE_{_macro(n)} {k}" for k, n in enumerate(FEATURE_NAMES)]
    restraint_rows = []
    for (name, _point, axis, quantity), feature in zip(RESTRAINT_PARAMETERS, RESTRAINT_FEATURES):
        legacy = -1 if axis == "torsion" else par_pos[LEGACY[quantity]]
        restraint_rows.append(f"    {{{FEATURE_NAMES.index(feature)}, {par_pos[name]}, {legacy}}},"
                              f" /* {name} */")
    return _config_header(
        MODEL_IDENTIFIER, table, ENUMERATIONS,
        ("/* Generated by seatmodel.fmu.native_build from seatmodel.interface,",
         " * seatmodel.simulator and seatmodel.fmu.native_build. Do not edit. */"),
        "#define SM_USES_MUJOCO 1 /* the model runs on libmujoco (instance.c, platform.c) */",
        before_times=[
            f"#define SM_SETTLE_S {_c_double(SETTLE_S)} /* s, simulated settling before t = 0 */",
            f"#define SM_SENSOR_LIMIT {_c_double(SENSOR_LIMIT)} /* instability threshold */",
            f"#define SM_DISPLACEMENT_LIMIT {_c_double(DISPLACEMENT_LIMIT_M)} /* m, occupant off "
            "the seat */",
            f"#define SM_STEP_TOLERANCE {_c_double(STEP_TOLERANCE)} /* seatmodel.steps, of a "
            "step */",
            f"#define SM_REMAINDER_MIN {_c_double(REMAINDER_MIN)} /* seatmodel.steps, of a step */",
        ],
        constants=[
            f"#define SM_BASE_JOINT {_c_str(BASE_JOINT)} /* free joint of the seat base */",
            f"#define SM_OCCUPANT_JOINT {_c_str(OCCUPANT_JOINT)} /* free joint of the occupant */",
            "#define SM_SETPOINT_PREFIXES {" + ", ".join(_c_str(p) for p in SETPOINT_PREFIXES)
            + "} /* actuators whose setpoints settling freezes */",
            f"#define SM_SETTLE_FLOOR_PREFIX {_c_str(SETTLE_FLOOR_PREFIX)} /* custom numerics: "
            "floor loads while settling */",
        ],
        sections=[
            "/* the features the model text's numbers are linear in (seatmodel.parametric) */",
            f"#define SM_N_FEATURES {len(FEATURE_NAMES)}",
            *feature_macros,
            "static const char *const SM_FEATURE_NAMES[SM_N_FEATURES] = {"
            + ", ".join(_c_str(n) for n in FEATURE_NAMES) + "};",
            f"#define SM_SHIPPED_VALUE {_c_double(SHIPPED_VALUE)} /* restraint parameters: the "
            "program's reference value */",
            "/* per-point restraint features: {feature, parameter position, legacy parameter "
            "position or -1} */",
            f"#define SM_N_RESTRAINT_FEATURES {len(restraint_rows)}",
            "static const int SM_RESTRAINT_FEATURES[SM_N_RESTRAINT_FEATURES][3] = {",
            *restraint_rows,
            "};",
            "",
        ])


def _config_header(identifier: str, table, enumerations, banner: Sequence[str],
                   uses_mujoco: str, *, before_times: Sequence[str] = (),
                   constants: Sequence[str] = (), sections: Sequence[str] = ()) -> str:
    """The text of a model's ``config.h``: ``banner`` (the comment naming its sources), its
    variable table's counts, ``uses_mujoco`` (the ``SM_USES_MUJOCO`` line), the model's
    constants ``before_times`` and ``constants`` around this module's communication-point
    tolerances and state magic, the parameter positions, ``sections`` (more model tables),
    and the tables of :func:`_table`."""
    pos, par_macros, rows, enum_items, enum_rows = _table(table, enumerations)
    magic = STATE_MAGIC.decode("ascii")
    if len(magic) != 8:
        raise FmuError(f"STATE_MAGIC {magic!r} must have 8 characters")
    lines = [
        *banner,
        "#ifndef SEATMODEL_CONFIG_H",
        "#define SEATMODEL_CONFIG_H",
        "",
        f"#define SM_MODEL_IDENTIFIER {_c_str(identifier)}",
        f"#define SM_N_VARIABLES {len(table)}",
        f"#define SM_N_INPUTS {pos['input']}",
        f"#define SM_N_OUTPUTS {pos['output']}",
        f"#define SM_N_PARAMETERS {pos['parameter']}",
        f"#define SM_N_ENUMERATIONS {len(enumerations)}",
        uses_mujoco,
        "",
        *before_times,
        f"#define SM_TIME_RTOL {_c_double(TIME_RTOL)} /* communication point "
        "check */",
        f"#define SM_TIME_ATOL {_c_double(TIME_ATOL)} /* s */",
        f"#define SM_STATE_MAGIC {_c_str(magic)} /* first 8 bytes of a serialized state */",
        *constants,
        "",
        "/* position of each parameter in the parameter array (table order) */",
        *par_macros,
        "",
        *sections,
        *_TYPES,
        *enum_items,
        "",
        "static const SmEnumeration SM_ENUMERATIONS["
        + ("SM_N_ENUMERATIONS" if enumerations else "1") + "] = {",
        *(enum_rows or ["    {0, 0, 0}, /* none (a C array cannot be empty) */"]),
        "};",
        "",
        "/* value reference = index */",
        "static const SmVariable SM_VARIABLES[SM_N_VARIABLES] = {",
        *rows,
        "};",
        "",
        "#endif",
        "",
    ]
    return "\n".join(lines)


def _plain_config_text(identifier: str, table, enumerations, extra: Sequence[str],
                       sources: str) -> str:
    """``config.h`` of a plain C model (no MuJoCo, ``SM_USES_MUJOCO 0``): its variable table,
    ``extra`` model constants and the communication-point tolerances and state magic
    of this module. ``sources``: the modules named in the header."""
    return _config_header(
        identifier, table, enumerations,
        (f"/* Generated by seatmodel.fmu.native_build from {sources} and",
         " * seatmodel.fmu.native_build. Do not edit. */"),
        "#define SM_USES_MUJOCO 0 /* plain C: no libmujoco */", constants=["", *extra])


def _vehicle_config_text() -> str:
    """``config.h`` of the native VehicleRide FMU, from :mod:`seatmodel.vehicles` (its
    variable table, enumerations, the road's fixed synthesis parameters and ISO 8608 class
    values)."""
    from seatmodel.interface import G_STANDARD
    from seatmodel.vehicles.road import GD_N0_M3, N0_CYCLE_PER_M, ROAD_CLASSES, RoadParams
    from seatmodel.vehicles.variables import VEHICLE_ENUMERATIONS, VEHICLE_VARIABLES

    road = RoadParams()
    extra = [
        f"#define VR_G {_c_double(G_STANDARD)} /* m/s2, the static loads' gravity */",
        "/* the road's synthesis parameters the FMU does not expose (RoadParams defaults) */",
        f"#define VR_N0 {_c_double(N0_CYCLE_PER_M)} /* cycle/m */",
        f"#define VR_N_MIN {_c_double(road.n_min_cycle_per_m)} /* cycle/m */",
        f"#define VR_N_MAX {_c_double(road.n_max_cycle_per_m)} /* cycle/m */",
        f"#define VR_DX {_c_double(road.dx_m)} /* m */",
        f"#define VR_N_SAMPLES {int(road.n_samples)}",
        f"#define VR_LEAD_IN {_c_double(road.lead_in_m)} /* m */",
        f"#define VR_RAMP {_c_double(road.ramp_m)} /* m */",
        "/* ISO 8608 Gd(n0) of the road classes, enumeration value - 1 (m3) */",
        f"#define VR_N_CLASSES {len(ROAD_CLASSES)}",
        "static const double VR_GD_N0[VR_N_CLASSES] = {"
        + ", ".join(_c_double(GD_N0_M3[c]) for c in ROAD_CLASSES) + "};",
    ]
    return _plain_config_text(VEHICLE_IDENTIFIER, VEHICLE_VARIABLES, VEHICLE_ENUMERATIONS,
                              extra, "seatmodel.vehicles")


def write_config_header(path: Path) -> Path:
    """Write ``config.h`` (the generated C tables) to ``path``; returns ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_config_text(), encoding="ascii")
    return path


# ------------------------------------------------------------------ compile and check
def _mujoco_paths() -> tuple[Path, Path]:
    """(libmujoco.so.*, include dir) of the installed mujoco wheel."""
    import mujoco

    pkg = Path(mujoco.__file__).resolve().parent
    libs = sorted(p for p in pkg.glob("libmujoco.so.*") if p.is_file())
    if len(libs) != 1:
        raise FmuError(f"expected one libmujoco.so.* in {pkg}, found {[p.name for p in libs]}")
    include = pkg / "include"
    if not (include / "mujoco" / "mujoco.h").is_file():
        raise FmuError(f"no mujoco/mujoco.h under {include}")
    return libs[0], include


def _fmi_headers(fmi_version: str = "2.0") -> Path:
    """fmpy's folder of the FMI headers (fmi2Functions.h, fmi3Functions.h)."""
    import fmpy

    d = Path(fmpy.__file__).resolve().parent / "c-code"
    header = f"{_fmi_prefix(fmi_version)}Functions.h"
    if not (d / header).is_file():
        raise FmuError(f"no {header} in {d} (fmpy's FMI headers)")
    return d


def _run(cmd: list[str], what: str) -> str:
    try:
        res = subprocess.run(cmd, capture_output=True, text=True)
    except FileNotFoundError as exc:
        raise FmuError(f"{what}: {cmd[0]} not found ({exc})") from None
    if res.returncode != 0:
        raise FmuError(f"{what} failed ({' '.join(cmd)}):\n{res.stdout}{res.stderr}")
    if res.stderr.strip():  # warnings are errors: the C must compile cleanly
        raise FmuError(f"{what} printed diagnostics ({' '.join(cmd)}):\n{res.stderr}")
    return res.stdout


def _version_key(v: str) -> tuple[int, ...]:
    return tuple(int(x) for x in v.split("."))


def _dynamic_symbols(lib: Path) -> list[tuple[bool, str | None, str]]:
    """(defined, GLIBC version or None, name) of every dynamic symbol of ``lib``."""
    out = _run(["objdump", "-T", str(lib)], f"objdump -T {lib.name}")
    syms = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) < 4 or not re.fullmatch(r"[0-9a-f]{8,16}", parts[0]):
            continue
        defined = "*UND*" not in parts
        m = re.search(r"\(?GLIBC_([0-9.]+)\)?", line)
        syms.append((defined, m.group(1) if m else None, parts[-1]))
    return syms


def _needed(lib: Path) -> list[str]:
    out = _run(["objdump", "-p", str(lib)], f"objdump -p {lib.name}")
    return [ln.split()[1] for ln in out.splitlines() if ln.strip().startswith("NEEDED")]


def _export_problems(exports: Iterable[str], fmi_version: str) -> list[str]:
    """The names among ``exports`` a library of ``fmi_version`` may not export (only its FMI
    functions and ``seatmodel_*``)."""
    allowed, prefix = export_re(fmi_version), _fmi_prefix(fmi_version)
    return [f"exports {n} (only {prefix}* and seatmodel_* may be exported)"
            for n in exports if not allowed.match(n)]


def _symbol_problems(so: Path, fmi_version: str) -> list[str]:
    """The Python symbols a linux64 library needs and the names it may not export."""
    syms = _dynamic_symbols(so)
    return ([f"needs the Python symbol {name}" for defined, _, name in syms
             if not defined and (name.startswith("Py") or name.startswith("_Py"))]
            + _export_problems([name for defined, _, name in syms if defined], fmi_version))


def check_binary(so: Path, libmujoco: Path, fmi_version: str = "2.0") -> None:
    """Raise :class:`FmuError` naming every offending library or symbol if ``so`` links
    libpython, exports anything but ``fmi2*`` (``fmi3*`` for FMI 3.0) / ``seatmodel_*``, or
    needs a glibc symbol version newer than the newest one ``libmujoco`` needs."""
    problems = [f"links {name} (the native FMU must not need Python)"
                for name in _needed(so) if "python" in name.lower()]
    mj_versions = [v for _, v, _ in _dynamic_symbols(libmujoco) if v]
    if not mj_versions:
        raise FmuError(f"no GLIBC symbol versions found in {libmujoco.name}")
    newest = max(mj_versions, key=_version_key)
    problems += _symbol_problems(so, fmi_version)
    for _defined, version, name in _dynamic_symbols(so):
        if version and _version_key(version) > _version_key(newest):
            problems.append(f"needs {name}@GLIBC_{version}, newer than GLIBC_{newest} (the "
                            f"newest {libmujoco.name} needs): it would not load everywhere "
                            "libmujoco does")
    if problems:
        raise FmuError(f"{so.name}: " + "; ".join(problems))


def _library_sources(fmi_version: str = "2.0") -> tuple[Path, list[Path]]:
    """(``fmu_src/seated_human``, the library sources of ``fmi_version``: the model, the
    core and that version's glue): the same for every platform."""
    _fmi_prefix(fmi_version)
    src = fmu_src_dir() / "seated_human"
    other_glues = {g for v, g in FMI_GLUES.items() if v != fmi_version}
    sources = sorted(p for p in src.glob("*.c")
                     if p.name not in HOST_ONLY and p.name not in other_glues)
    if not sources:
        raise FmuError(f"no C sources in {src}")
    return src, sources


def compile_seated_human(build_dir: Path, *, cc: str = "gcc",
                         fmi_version: str = "2.0") -> list[Path]:
    """Compile ``fmu_src/seated_human/*.c`` (host ``c_host.c`` and the other FMI version's
    glue excluded) into ``build_dir/SeatedHuman.so``, copy the libmujoco it links next to it
    and check both (:func:`check_binary`). Returns ``[SeatedHuman.so, libmujoco.so.X.Y.Z]``.
    ``fmi_version``: ``"2.0"`` or ``"3.0"``, the FMI functions the library exports.
    Raises :class:`FmuError` with the compiler output on failure or any warning."""
    build_dir = Path(build_dir)
    build_dir.mkdir(parents=True, exist_ok=True)
    src, sources = _library_sources(fmi_version)
    include = build_dir / "include"
    write_config_header(include / "config.h")
    libmujoco, mj_include = _mujoco_paths()
    so = build_dir / f"{MODEL_IDENTIFIER}.so"
    cmd = [cc, *C_FLAGS, f"-I{include}", f"-I{src}", f"-I{mj_include}",
           f"-I{_fmi_headers(fmi_version)}", "-o", str(so), *map(str, sources), str(libmujoco),
           "-lm", "-Wl,--disable-new-dtags", "-Wl,-rpath,$ORIGIN", "-Wl,--no-undefined", "-Wl,--as-needed"]
    _run(cmd, f"compiling {so.name}")
    copied = build_dir / libmujoco.name
    if libmujoco.resolve() != copied.resolve():
        shutil.copy2(libmujoco, copied)
    check_binary(so, copied, fmi_version)
    return [so, copied]


def core_sources_digest() -> str:
    """sha256 over what the core library is made of: its sources and headers, the generated
    config.h, the compiler flags and the libmujoco it links (by file name)."""
    src = fmu_src_dir() / "seated_human"
    h = hashlib.sha256()
    for p in sorted([*(src / n for n in CORE_SOURCES), *src.glob("*.h")]):
        h.update(p.name.encode() + b"\0" + p.read_bytes() + b"\0")
    h.update(_config_text().encode())
    h.update(" ".join(C_FLAGS).encode())
    h.update(_mujoco_paths()[0].name.encode())
    return h.hexdigest()


def compile_core(so: Path, *, cc: str = "gcc", rpath: str | None = None) -> Path:
    """Compile the core library of the Python API (:data:`CORE_SOURCES`: the FMU's model
    without FMI glue) into ``so``, linked to the installed mujoco wheel's libmujoco by its
    soname (the very library the mujoco package loads; RPATH ``rpath``, default that
    library's folder). Raises :class:`FmuError` with the compiler output on failure or any
    warning."""
    so = Path(so)
    src = fmu_src_dir() / "seated_human"
    libmujoco, mj_include = _mujoco_paths()
    with tempfile.TemporaryDirectory(dir=so.parent) as tmp:
        include = Path(tmp) / "include"
        write_config_header(include / "config.h")
        out = Path(tmp) / so.name
        cmd = [cc, *C_FLAGS, f"-I{include}", f"-I{src}", f"-I{mj_include}", "-o", str(out),
               *(str(src / n) for n in CORE_SOURCES), str(libmujoco), "-lm",
               "-Wl,--disable-new-dtags", f"-Wl,-rpath,{rpath or libmujoco.parent}",
               "-Wl,--no-undefined", "-Wl,--as-needed"]
        _run(cmd, f"compiling {so.name}")
        os.replace(out, so)
    return so


# ------------------------------------------------------------------ win64
def mingw_missing() -> str | None:
    """Why the win64 library cannot be built here (``None``: it can)."""
    for tool in (WIN64_CC, WIN64_OBJDUMP):
        if shutil.which(tool) is None:
            return f"{tool} not found (install mingw-w64: {MINGW_INSTALL})"
    return None


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _header_version(include: Path) -> int:
    text = (include / "mujoco" / "mujoco.h").read_text(encoding="utf-8", errors="replace")
    m = re.search(r"#define\s+mjVERSION_HEADER\s+(\d+)", text)
    if not m:
        raise FmuError(f"no mjVERSION_HEADER in {include / 'mujoco' / 'mujoco.h'}")
    return int(m.group(1))


def win64_mujoco(cache: Path | None = None) -> Path:
    """Directory holding ``mujoco.dll`` and ``include/`` of the Windows (win_amd64) wheel of
    the installed ``mujoco`` version: the one the Python model runs on.

    Downloaded once with ``pip download`` (the ``mujoco`` wheel, or ``mujoco-core`` where
    the DLL lives since MuJoCo 4) into ``cache`` (default :func:`cache_dir`), then used
    offline; ``source.json`` records the wheel and the DLL's SHA-256, checked on each use.
    Raises :class:`FmuError` if it is neither cached nor downloadable.
    """
    import mujoco

    version = mujoco.__version__
    root = Path(cache or cache_dir()) / f"mujoco-{version}-win_amd64"
    record = root / "source.json"
    if record.is_file() and (root / "mujoco.dll").is_file():
        info = json.loads(record.read_text())
        if info.get("mujoco.dll sha256") != _sha256(root / "mujoco.dll"):
            raise FmuError(f"{root / 'mujoco.dll'} does not match {record}: delete {root} "
                           "to download it again")
        return root
    py = f"{sys.version_info.major}.{sys.version_info.minor}"
    tried = []
    with tempfile.TemporaryDirectory(prefix="seatmodel_mujoco_win_") as tmp:
        for dist in ("mujoco", "mujoco-core"):
            dest = Path(tmp) / dist
            cmd = [sys.executable, "-m", "pip", "download", "--quiet", "--only-binary=:all:",
                   "--platform", "win_amd64", "--python-version", py, "--no-deps",
                   f"{dist}=={version}", "-d", str(dest)]
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                tried.append(f"{' '.join(cmd[2:])}: {(res.stderr or res.stdout).strip()}")
                continue
            for wheel in sorted(dest.glob("*.whl")):
                with zipfile.ZipFile(wheel) as z:
                    names = z.namelist()
                    if "mujoco/mujoco.dll" not in names:
                        tried.append(f"{wheel.name} has no mujoco/mujoco.dll")
                        continue
                    part = root.with_name(root.name + ".part")
                    shutil.rmtree(part, ignore_errors=True)
                    (part / "include").mkdir(parents=True)
                    (part / "mujoco.dll").write_bytes(z.read("mujoco/mujoco.dll"))
                    for name in names:
                        if name.startswith("mujoco/include/") and not name.endswith("/"):
                            out = part / "include" / name[len("mujoco/include/"):]
                            out.parent.mkdir(parents=True, exist_ok=True)
                            out.write_bytes(z.read(name))
                    (part / "source.json").write_text(json.dumps({
                        "wheel": wheel.name, "wheel sha256": _sha256(wheel),
                        "mujoco.dll sha256": _sha256(part / "mujoco.dll")}, indent=1) + "\n")
                    shutil.rmtree(root, ignore_errors=True)
                    os.replace(part, root)
                    return root
    raise FmuError(f"cannot get mujoco.dll {version} for win64 (no network? it is cached in "
                   f"{root} after one download):\n  " + "\n  ".join(tried))


def _pe_dump(dll: Path) -> str:
    return _run([WIN64_OBJDUMP, "-p", str(dll)], f"{WIN64_OBJDUMP} -p {dll.name}")


def pe_imports(dll: Path) -> list[str]:
    """The DLLs ``dll`` imports (its import table; delay imports would not be listed, and
    none are used)."""
    return re.findall(r"^\s*DLL Name:\s*(\S+)", _pe_dump(dll), re.MULTILINE)


def pe_exports(dll: Path) -> list[str]:
    """The names ``dll`` exports."""
    text = _pe_dump(dll)
    if "[Ordinal/Name Pointer] Table" not in text:
        return []
    names = []
    for line in text.split("[Ordinal/Name Pointer] Table", 1)[1].splitlines()[1:]:
        m = re.match(r"\s*\[\s*\d+\]\s+(\S+)\s*$", line)
        if not m:
            break
        names.append(m.group(1))
    return names


def _win64_export_problems(dll: Path, fmi_version: str) -> list[str]:
    """What is wrong with the exports of a win64 library: no ``<fmi>DoStep``, or names it
    may not export."""
    exports, prefix = pe_exports(dll), _fmi_prefix(fmi_version)
    missing = [] if f"{prefix}DoStep" in exports else [f"does not export {prefix}DoStep"]
    return missing + _export_problems(exports, fmi_version)


def check_win64_binary(dll: Path, mujoco_dll: Path, fmi_version: str = "2.0") -> None:
    """Raise :class:`FmuError` naming every problem if ``dll`` imports anything but Windows
    and its C runtime (mujoco.dll included: it must be loaded by full path, not found by
    the loader's search), exports anything but ``fmi2*`` (``fmi3*`` for FMI 3.0) /
    ``seatmodel_*``, or if ``mujoco_dll`` needs more than Windows and the Microsoft Visual
    C++ runtime."""
    problems = []
    for name in pe_imports(dll):
        if name.lower() == "mujoco.dll":
            problems.append("imports mujoco.dll (the Windows loader would search for it by "
                            "name; platform.c loads the one beside the DLL)")
        elif not WIN64_SYSTEM_DLLS.match(name):
            problems.append(f"imports {name}, which neither Windows nor the FMU provides")
    problems += _win64_export_problems(dll, fmi_version)
    problems += [f"{mujoco_dll.name} imports {n} (neither Windows nor the MSVC runtime)"
                 for n in pe_imports(mujoco_dll)
                 if not (WIN64_SYSTEM_DLLS.match(n) or WIN64_MSVC_RUNTIME.match(n))]
    if problems:
        raise FmuError(f"{dll.name}: " + "; ".join(problems))


def compile_seated_human_win64(build_dir: Path, *, cc: str = WIN64_CC,
                               cache: Path | None = None,
                               fmi_version: str = "2.0") -> list[Path]:
    """Cross-compile the library sources of :func:`compile_seated_human` with mingw-w64 into
    ``build_dir/SeatedHuman.dll``, copy ``mujoco.dll`` (:func:`win64_mujoco`) next to it
    and check both (:func:`check_win64_binary`). Returns ``[SeatedHuman.dll, mujoco.dll]``.
    ``fmi_version``: as for :func:`compile_seated_human`.
    Raises :class:`FmuError` on any compiler diagnostic, import or export problem."""
    import mujoco

    build_dir = Path(build_dir)
    build_dir.mkdir(parents=True, exist_ok=True)
    src, sources = _library_sources(fmi_version)
    include = build_dir / "include"
    write_config_header(include / "config.h")
    mj = win64_mujoco(cache)
    if _header_version(mj / "include") != mujoco.mj_version():
        raise FmuError(f"{mj}: headers of MuJoCo {_header_version(mj / 'include')}, the "
                       f"Python model runs MuJoCo {mujoco.mj_version()}")
    dll = build_dir / f"{MODEL_IDENTIFIER}.dll"
    cmd = [cc, *WIN64_C_FLAGS, f"-I{include}", f"-I{src}",
           f"-I{mj / 'include'}", f"-I{_fmi_headers(fmi_version)}", "-o", str(dll),
           *map(str, sources),
           *WIN64_LINK_FLAGS]
    try:
        _run(cmd, f"compiling {dll.name}")
    except FmuError as exc:
        if "undefined reference to `__imp_" in str(exc):
            raise FmuError(f"{exc}\n(a MuJoCo function the FMU calls must be listed in "
                           "SM_MUJOCO_FUNCTIONS and mapped in fmu_src/seated_human/"
                           "mujoco_api.h)") from None
        raise
    copied = build_dir / "mujoco.dll"
    shutil.copy2(mj / "mujoco.dll", copied)
    check_win64_binary(dll, copied, fmi_version)
    return [dll, copied]


# ------------------------------------------------------------------ plain C models
PLAIN_SHARED = ("instance.c", "platform.c", "checks.c")
"""The model-neutral sources of ``fmu_src/seated_human`` a plain C model's library shares
(with its FMI version's glue)."""
PLAIN_MODELS: dict[str, str] = {"VehicleRide": "vehicle_ride/vehicle_ride.c",
                                "RigidOccupant": "rigid_occupant/rigid_occupant.c",
                                "SeatSignal": "seat_signal/seat_signal.c"}
"""The plain C models (no MuJoCo): model identifier -> its one source file, relative to
:func:`~seatmodel.paths.fmu_src_dir`."""
LINUX_SYSTEM_LIBS = re.compile(r"^(libc\.so\.6|libm\.so\.6)$")
"""What a plain C model's .so may need: the C library and libm, nothing else."""


def _plain_config(identifier: str) -> str:
    if identifier == VEHICLE_IDENTIFIER:
        return _vehicle_config_text()
    if identifier in ("RigidOccupant", "SeatSignal"):
        from seatmodel.fmu import helpers  # noqa: PLC0415
        from seatmodel.interface import G_STANDARD  # noqa: PLC0415

        table = (helpers.RIGID_OCCUPANT_VARIABLES if identifier == "RigidOccupant"
                 else helpers.SEAT_SIGNAL_VARIABLES)
        extra = [f"#define VR_G {_c_double(G_STANDARD)} /* m/s2 */"]
        return _plain_config_text(identifier, table, {}, extra, "seatmodel.fmu.helpers")
    raise FmuError(f"no plain C model {identifier!r}; choose from {sorted(PLAIN_MODELS)}")


def _plain_sources(identifier: str, fmi_version: str) -> tuple[Path, list[Path]]:
    _fmi_prefix(fmi_version)
    if identifier not in PLAIN_MODELS:
        raise FmuError(f"no plain C model {identifier!r}; choose from {sorted(PLAIN_MODELS)}")
    shared = fmu_src_dir() / "seated_human"
    sources = [shared / n for n in (*PLAIN_SHARED, FMI_GLUES[fmi_version])]
    sources.append(fmu_src_dir() / PLAIN_MODELS[identifier])
    missing = [str(p) for p in sources if not p.is_file()]
    if missing:
        raise FmuError(f"missing C sources: {', '.join(missing)}")
    return shared, sources


def _write_plain_config(identifier: str, build_dir: Path) -> Path:
    include = build_dir / "include"
    include.mkdir(parents=True, exist_ok=True)
    (include / "config.h").write_text(_plain_config(identifier), encoding="ascii")
    return include


def check_plain_binary(so: Path, fmi_version: str = "2.0") -> None:
    """Raise :class:`FmuError` naming every problem if a plain C model's linux64 library
    needs anything but libc and libm, any Python symbol, or exports anything but its FMI
    functions and ``seatmodel_*``."""
    problems = [f"needs {name} (a plain C FMU may need libc and libm only)"
                for name in _needed(so) if not LINUX_SYSTEM_LIBS.match(name)]
    problems += _symbol_problems(so, fmi_version)
    if problems:
        raise FmuError(f"{so.name}: " + "; ".join(problems))


def compile_plain(identifier: str, build_dir: Path, *, cc: str = "gcc",
                  fmi_version: str = "2.0") -> list[Path]:
    """Compile the plain C model ``identifier`` (:data:`PLAIN_MODELS`; no MuJoCo, no Python)
    with the shared FMU core and the glue of ``fmi_version`` into
    ``build_dir/<identifier>.so`` and check it (:func:`check_plain_binary`). Returns
    ``[<identifier>.so]``."""
    build_dir = Path(build_dir)
    shared, sources = _plain_sources(identifier, fmi_version)
    include = _write_plain_config(identifier, build_dir)
    so = build_dir / f"{identifier}.so"
    cmd = [cc, *C_FLAGS, f"-I{include}", f"-I{shared}",
           f"-I{_fmi_headers(fmi_version)}", "-o", str(so), *map(str, sources), "-lm",
           "-Wl,--no-undefined", "-Wl,--as-needed"]
    _run(cmd, f"compiling {so.name}")
    check_plain_binary(so, fmi_version)
    return [so]


def compile_plain_win64(identifier: str, build_dir: Path, *, cc: str = WIN64_CC,
                        fmi_version: str = "2.0") -> list[Path]:
    """Cross-compile :func:`compile_plain`'s sources with mingw-w64 into
    ``build_dir/<identifier>.dll`` (imports: Windows and its C runtime only). Returns
    ``[<identifier>.dll]``."""
    build_dir = Path(build_dir)
    shared, sources = _plain_sources(identifier, fmi_version)
    include = _write_plain_config(identifier, build_dir)
    dll = build_dir / f"{identifier}.dll"
    cmd = [cc, *WIN64_C_FLAGS, f"-I{include}", f"-I{shared}",
           f"-I{_fmi_headers(fmi_version)}", "-o", str(dll), *map(str, sources),
           *WIN64_LINK_FLAGS]
    _run(cmd, f"compiling {dll.name}")
    problems = [f"imports {n}, which Windows does not provide" for n in pe_imports(dll)
                if not WIN64_SYSTEM_DLLS.match(n)]
    problems += _win64_export_problems(dll, fmi_version)
    if problems:
        raise FmuError(f"{dll.name}: " + "; ".join(problems))
    return [dll]


def _for_platforms(label: str, build_dir: Path, platforms: Sequence[str] | None,
                   log: Callable[[str], None] | None, linux: Callable[[Path], list[Path]],
                   win64: Callable[[Path], list[Path]],
                   win64_ready: Callable[[], str | None] = mingw_missing
                   ) -> dict[str, list[Path]]:
    """The one rule of which platforms get built: ``{"linux64": linux(dir), "win64":
    win64(dir)}`` in ``build_dir/<platform>``; ``platforms=None``: linux64, and win64 when
    ``win64_ready()`` finds nothing missing (else ``log`` says why); named platforms are
    required. Both libraries must export the same functions. ``label`` names the FMU in
    messages."""
    if log is None:
        def log(text: str) -> None:
            print(text, file=sys.stderr)
    wanted = list(PLATFORMS if platforms is None else platforms)
    unknown = [p for p in wanted if p not in PLATFORMS]
    if unknown or not wanted:
        raise FmuError(f"platforms {wanted}: choose from {list(PLATFORMS)}")
    build_dir = Path(build_dir)
    out = {}
    if "linux64" in wanted:
        out["linux64"] = linux(build_dir / "linux64")
    if "win64" in wanted:
        why = win64_ready() if platforms is None else mingw_missing()
        if why is None:
            out["win64"] = win64(build_dir / "win64")
        elif platforms is None:
            log(f"warning: {label} is built for linux64 only: {why}")
        else:
            raise FmuError(f"cannot build {label} for win64: {why}")
    if "linux64" in out and "win64" in out:
        linux_exports = {n for d, _, n in _dynamic_symbols(out["linux64"][0]) if d}
        win = set(pe_exports(out["win64"][0]))
        if linux_exports != win:
            raise FmuError(f"{label}: linux64 and win64 export different functions: only "
                           f"linux64 {sorted(linux_exports - win)}, only win64 "
                           f"{sorted(win - linux_exports)}")
    return out


def compile_plain_platforms(identifier: str, build_dir: Path,
                            platforms: Sequence[str] | None = None, *,
                            log: Callable[[str], None] | None = None,
                            fmi_version: str = "2.0") -> dict[str, list[Path]]:
    """The binaries of the plain C model ``identifier`` for each platform, as
    :func:`compile_platforms` does for SeatedHuman (``None``: linux64, and win64 if
    mingw-w64 is installed; named platforms are required)."""
    return _for_platforms(
        f"{identifier}.fmu", build_dir, platforms, log,
        lambda d: compile_plain(identifier, d, fmi_version=fmi_version),
        lambda d: compile_plain_win64(identifier, d, fmi_version=fmi_version))


def compile_platforms(build_dir: Path, platforms: Sequence[str] | None = None, *,
                      log: Callable[[str], None] | None = None,
                      fmi_version: str = "2.0") -> dict[str, list[Path]]:
    """The FMU's binaries for each platform: ``{"linux64": [...], "win64": [...]}``, built
    in ``build_dir/<platform>``.

    ``platforms=None``: linux64, and win64 if this machine has mingw-w64 and MuJoCo's
    Windows DLL (cached, or downloadable now); if not, ``log`` (default: stderr) says why
    (how to install mingw-w64) and the FMU is linux64 only. Naming the platforms makes each
    of them required (:class:`FmuError` if it cannot be built). A compiler or check
    failure is an error either way. ``fmi_version``: the FMI functions the libraries
    export (:func:`compile_seated_human`); the platform names are the FMI 2.0 ones either
    way (the FMU's folder names are the builder's business).
    """
    def win64_ready() -> str | None:
        why = mingw_missing()
        if why is None:
            try:  # a first build offline: no mujoco.dll to ship yet
                win64_mujoco()
            except FmuError as exc:
                why = str(exc)
        return why

    label = "SeatedHuman.fmu" + ("" if fmi_version == "2.0" else f" (FMI {fmi_version})")
    return _for_platforms(
        label, build_dir, platforms, log,
        lambda d: compile_seated_human(d, fmi_version=fmi_version),
        lambda d: compile_seated_human_win64(d, fmi_version=fmi_version), win64_ready)
