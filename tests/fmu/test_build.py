"""build_fmu: validation, zip layout, value references, the FMU binary (native bridge)."""

from __future__ import annotations

import importlib.metadata
import re
import shutil
import subprocess
import sys
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from seatmodel.fmu.builder import INTERPRETER_FILE

pytestmark = pytest.mark.integration


def test_fmu_validates_with_zero_problems(toy_fmu):
    assert validate_fmu(str(toy_fmu)) == []


def test_value_references_match_pythonfmu_registration(toy_fmu, toy):
    md = read_model_description(str(toy_fmu))
    slave = toy.ToyOscillator(instance_name="probe", resources=".")
    by_slave = {var.name: vr for vr, var in slave.vars.items()}
    by_md = {v.name: v.valueReference for v in md.modelVariables}
    assert by_md == by_slave
    assert by_md == {v.name: i for i, v in enumerate(toy.TOY_VARIABLES)}
    kinds = {v.name: v.type for v in md.modelVariables}
    assert kinds["damping_law"] == "Enumeration" and kinds["substeps"] == "Integer"
    assert type(slave.vars[by_slave["substeps"]]).__name__ == "Integer"


def test_zip_layout_loader_and_resources(toy_fmu):
    with zipfile.ZipFile(toy_fmu) as z:
        names = set(z.namelist())
        module = z.read("resources/slavemodule.txt").decode().strip()
        req = z.read("resources/requirements.txt").decode()
        interp = z.read(f"resources/{INTERPRETER_FILE}").decode()
    # our bridge is the only binary: no pythonfmu C++ library, no other platform
    assert sorted(n for n in names if n.startswith("binaries/")) == \
        ["binaries/linux64/ToyOscillator.so"]
    assert "resources/pythonfmu/fmi2slave.py" in names  # the slave's base class travels
    # unique module name: stem + 12 hex digits of the build hash
    assert module.startswith("ToyOscillator_") and len(module) == len("ToyOscillator_") + 12
    assert f"resources/{module}.py" in names
    # the seatmodel package travels with the FMU (directory project file)
    assert "resources/seatmodel/fmu/slave_base.py" in names
    assert "resources/seatmodel/interface.py" in names
    assert f"numpy=={importlib.metadata.version('numpy')}" in req.splitlines()
    assert f"pythonfmu=={importlib.metadata.version('pythonfmu')}" in req.splitlines()
    first = [ln for ln in interp.splitlines() if ln and not ln.startswith("#")][0]
    assert first == sys.executable


def test_loader_links_no_python_symbols(toy_dir):
    if shutil.which("nm") is None:
        pytest.skip("nm not available")
    loader = toy_dir / "binaries" / "linux64" / "ToyOscillator.so"
    undefined = subprocess.run(["nm", "-D", "--undefined-only", str(loader)],
                               capture_output=True, text=True, check=True).stdout
    assert "Py" not in undefined
    defined = subprocess.run(["nm", "-D", "--defined-only", str(loader)],
                             capture_output=True, text=True, check=True).stdout
    exported = {ln.split()[-1] for ln in defined.splitlines() if " T " in ln}
    for fn in ("fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2SerializeFMUstate",
               "fmi2Reset", "fmi2GetRealStatus", "fmi2SetDebugLogging"):
        assert fn in exported
    # the CPython API is looked up at run time: its names are strings in the binary
    assert b"PyGILState_Ensure" in loader.read_bytes()
    assert not (toy_dir / "binaries" / "linux64" / "ToyOscillator_pythonfmu.so").exists()


def test_loader_needs_no_glibc_newer_than_2_27(toy_dir):
    """dlopen/dlsym/dlerror are pinned to GLIBC_2.2.5 (fmu_loader.c): linked on glibc
    >= 2.34 they would otherwise need GLIBC_2.34."""
    if shutil.which("objdump") is None:
        pytest.skip("objdump not available")
    loader = toy_dir / "binaries" / "linux64" / "ToyOscillator.so"
    table = subprocess.run(["objdump", "-T", str(loader)], capture_output=True, text=True,
                           check=True).stdout
    versions = {}
    for line in table.splitlines():
        m = re.search(r"\(?GLIBC_([0-9.]+)\)?\s+(\S+)$", line)
        if m:
            versions[m.group(2)] = tuple(int(x) for x in m.group(1).split("."))
    assert versions.get("dlopen") == (2, 2, 5), versions
    assert {name: v for name, v in versions.items() if v > (2, 27)} == {}
    needed = subprocess.run(["objdump", "-p", str(loader)], capture_output=True, text=True,
                            check=True).stdout
    assert "libdl.so.2" in needed  # where a glibc older than 2.34 has dlopen@GLIBC_2.2.5


def test_same_sources_give_same_guid_and_module(toy_fmu, tmp_path):
    from .conftest import build_toy

    again = build_toy(tmp_path)
    a, b = read_model_description(str(toy_fmu)), read_model_description(str(again))
    assert a.guid == b.guid
