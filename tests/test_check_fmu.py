"""``seatmodel check-fmu``: the shipped reference cases against a SeatedHuman FMU.

The built FMU passes; FMUs whose model data were altered (the pan cushion's slide joints in
every ``resources/models/*.xml``, 10 % stiffer or 10 % more damped) fail and the failing
outputs are named; files that are no SeatedHuman FMU exit 2 with one line.

About the stiffer pan: the FMU still ships ``<base>.settled``, the occupant settled on the
original pan, and the C runtime loads it at the default parameters (it checks the file's
sizes, not whether it is the equilibrium of the model). So that FMU loads and runs, but its
occupant starts out of equilibrium: its deviation is the start-up transient (pelvis.a_z
2.1 m/s2 within 1 s at zero input, FE) plus the changed dynamics (~0.1 of the rms once
the runtime settles the occupant on the stiffer pan itself). The damping change leaves the
equilibrium, hence the shipped settled state, exactly valid: its deviation is the changed
dynamics alone, and check-fmu must see it too.
"""

from __future__ import annotations

import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from seatmodel.fmu.check import DEFAULT_TOLERANCE, RMS_FLOOR, compare
from seatmodel.fmu.reference import cases

REPO = Path(__file__).resolve().parents[1]
PAN_JOINT = re.compile(r'(<joint name="pan_\w+_tz" [^>]*?\b{attr}=")([^"]+)(")')
N_PAN_JOINTS = 4  # pan_buttock_l/r, pan_thigh_l/r: one slide joint each, per model file


def _check(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seatmodel", "check-fmu", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=REPO)


def _rows(stdout: str) -> dict[tuple[str, str], tuple[float, str]]:
    """(case, output) -> (worst/rms, ok|FAIL) of the printed table."""
    names = {c.name for c in cases()}
    rows = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 6 and parts[0] in names:
            rows[(parts[0], parts[1])] = (float(parts[4]), parts[5])
    return rows


def _expected() -> set[tuple[str, str]]:
    out = set()
    for case in cases():
        _, ref = case.read()
        out |= {(case.name, n) for n in ref.dtype.names if n != "time"}
    return out


def _junit(path: Path) -> list[ET.Element]:
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    return root.findall("./testsuite/testcase")


def _altered(fmu: Path, dest: Path, attr: str, factor: float) -> Path:
    """A copy of ``fmu`` with every pan slide joint's ``attr`` times ``factor``."""
    pattern = re.compile(PAN_JOINT.pattern.format(attr=attr))
    changed = {}
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename.startswith("resources/models/") and info.filename.endswith(".xml"):
                text, n = pattern.subn(
                    lambda m: f"{m.group(1)}{float(m.group(2)) * factor!r}{m.group(3)}",
                    data.decode("ascii"))
                changed[info.filename] = n
                data = text.encode("ascii")
            zout.writestr(info, data)
    assert changed and set(changed.values()) == {N_PAN_JOINTS}, changed
    return dest


# ------------------------------------------------------------------ the measure
def test_measure_is_worst_deviation_over_rms_with_a_floor():
    t = np.arange(5) * 1e-3
    dtype = [("time", float), ("a", float), ("zero", float)]
    ref = np.array(list(zip(t, [1.0, -1.0, 1.0, -1.0, 1.0], [0.0] * 5)), dtype=dtype)
    res = ref.copy()
    res["a"][3] += 2e-7      # rms 1: ratio 2e-7
    res["zero"][1] = 5e-13   # rms 0 -> floor 1e-6: ratio 5e-7, not a division by zero
    a, zero = compare("c", res, ref, DEFAULT_TOLERANCE)
    assert (a.worst, a.rms, a.t_worst) == (pytest.approx(2e-7), 1.0, t[3])
    assert zero.rms == RMS_FLOOR and zero.ratio == pytest.approx(5e-7)
    assert a.passed and zero.passed
    assert not compare("c", res, ref, 1e-7)[0].passed
    res["a"][2] = np.nan
    assert not compare("c", res, ref, DEFAULT_TOLERANCE)[0].passed
    short = compare("c", res[:4], ref, DEFAULT_TOLERANCE)  # the FMU stopped early
    assert not any(c.passed for c in short) and "4 samples" in short[0].note


# ------------------------------------------------------------------ the built FMU
@pytest.mark.integration
@pytest.mark.parametrize("fmu, version", [("occupant", "2.0"), ("occupant3", "3.0")])
def test_built_fmu_passes_and_writes_junit(project_fmus, tmp_path, fmu, version):
    junit = tmp_path / "report.xml"
    res = _check(project_fmus[fmu], "--junit", junit)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"FMI {version}" in res.stdout.splitlines()[0]
    rows = _rows(res.stdout)
    assert set(rows) == _expected() and len(rows) == 39  # 3 contact models x 13 outputs
    assert all(status == "ok" for _, status in rows.values())
    # the native FMU is the model the references were taken on: 0 on the machine that took
    # them, rounding of another compiler or CPU elsewhere
    assert max(r for r, _ in rows.values()) < 1e-9
    testcases = _junit(junit)
    assert len(testcases) == len(rows)
    assert {(tc.get("classname").split(".", 1)[1], tc.get("name")) for tc in testcases} \
        == set(rows)
    assert not any(tc.find("failure") is not None or tc.find("error") is not None
                   for tc in testcases)
    # the tolerance is applied: the pan's damping changed by 1e-9 of itself moves the outputs
    # by about 1e-9 of their rms (measured: at most 8.9e-10), which fails a tolerance of
    # 1e-16 and passes the default
    nudged = _altered(project_fmus[fmu], tmp_path / "nudged.fmu", "damping", 1 + 1e-9)
    tight = _check(nudged, "--tolerance", "1e-16")
    assert tight.returncode == 1, tight.stdout + tight.stderr
    assert any(s == "FAIL" for _, s in _rows(tight.stdout).values())
    assert _check(nudged).returncode == 0


@pytest.mark.integration
@pytest.mark.parametrize("built, attr, least", [("occupant", "stiffness", 1e-2),
                                                ("occupant", "damping", 1e-4),
                                                ("occupant3", "damping", 1e-4)])
def test_fmu_with_altered_pan_fails(project_fmus, tmp_path, built, attr, least):
    fmu = _altered(project_fmus[built], tmp_path / "SeatedHuman.fmu", attr, 1.1)
    junit = tmp_path / "report.xml"
    res = _check(fmu, "--junit", junit)
    assert res.returncode == 1, res.stdout + res.stderr
    rows = _rows(res.stdout)
    assert set(rows) == _expected()
    failing = {k for k, (_, s) in rows.items() if s == "FAIL"}
    # every contact model sits on the pan: every case fails, the pelvis' vertical most of all
    assert {case for case, _ in failing} == {c.name for c in cases()}
    for case in {c.name for c in cases()}:
        assert (case, "pelvis.a_z") in failing
        assert max(r for (c, _), (r, _) in rows.items() if c == case) > least
    last = res.stdout.strip().splitlines()[-2]  # the summary, then "wrote ..."
    assert last.startswith(f"FAILED: {len(failing)} of {len(rows)} outputs")
    assert "pelvis.a_z" in last
    failures = {(tc.get("classname").split(".", 1)[1], tc.get("name")): tc.find("failure")
                for tc in _junit(junit) if tc.find("failure") is not None}
    assert set(failures) == failing
    fig = failures[("MB_shear", "pelvis.a_z")].get("message")
    ratio = float(re.search(r"worst \|deviation\| / rms (\S+) >", fig).group(1))
    assert ratio == pytest.approx(rows[("MB_shear", "pelvis.a_z")][0], rel=1e-2)


@pytest.mark.integration
@pytest.mark.parametrize("built, binaries", [("occupant", "win64"),
                                             ("occupant3", "x86_64-windows")])
def test_win64_binaries_under_wine(project_fmus, tmp_path, built, binaries):
    """--platform win64: the FMU's Windows binaries (FMI 2.0: binaries/win64, run by
    c_host.c; FMI 3.0: binaries/x86_64-windows, run by c_host3.c; both built with mingw-w64)
    under wine pass (rounding only: 7.8e-10 measured, the same for both versions); the
    damped pan fails there too."""
    from seatmodel.fmu.wine import wine_missing

    why = wine_missing()
    if why:
        pytest.skip(f"--platform win64 cannot run here: {why}")
    with zipfile.ZipFile(project_fmus[built]) as z:
        assert f"binaries/{binaries}/SeatedHuman.dll" in z.namelist(), \
            "mingw-w64 is installed, but the FMU has no Windows binaries"
    junit = tmp_path / "report.xml"
    res = _check(project_fmus[built], "--platform", "win64", "--junit", junit)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"platform {binaries} (wine)" in res.stdout.splitlines()[0]
    rows = _rows(res.stdout)
    assert set(rows) == _expected() and all(s == "ok" for _, s in rows.values())
    assert 0 < max(r for r, _ in rows.values()) < 1e-7
    assert len(_junit(junit)) == len(rows)
    fmu = _altered(project_fmus[built], tmp_path / "SeatedHuman.fmu", "damping", 1.1)
    bad = _check(fmu, "--platform", "win64")
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert _rows(bad.stdout)[("MB_shear", "pelvis.a_z")][1] == "FAIL"


# ------------------------------------------------------------------ not checkable: exit 2
def _one_error_line(res: subprocess.CompletedProcess) -> str:
    assert res.returncode == 2, res.stdout + res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert res.stdout == ""
    return lines[0]


def test_non_fmu_file_exits_2(tmp_path):
    text = tmp_path / "SeatedHuman.fmu"
    text.write_text("not an FMU\n")
    junit = tmp_path / "report.xml"
    line = _one_error_line(_check(text, "--junit", junit))
    assert line == f"error: {text}: not an FMU (not a zip archive)"
    (tc,) = _junit(junit)  # the CI report says why too
    assert "not an FMU" in tc.find("error").get("message")
    empty = tmp_path / "empty.fmu"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("readme.txt", "no model description")
    assert "not an FMU (cannot read its modelDescription.xml" in _one_error_line(_check(empty))
    assert "no such file" in _one_error_line(_check(tmp_path / "missing.fmu"))


@pytest.mark.integration
def test_other_fmus_exit_2_naming_what_is_missing(project_fmus, tmp_path):
    line = _one_error_line(_check(project_fmus["vehicle"]))
    assert "not a SeatedHuman FMU (model 'VehicleRide' lacks 'pelvis.a_x'" in line
    # a SeatedHuman FMU without one of the references' outputs
    renamed = tmp_path / "SeatedHuman.fmu"
    with zipfile.ZipFile(project_fmus["occupant"]) as zin, \
            zipfile.ZipFile(renamed, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "modelDescription.xml":
                assert data.count(b'name="head.d_z"') == 1
                data = data.replace(b'name="head.d_z"', b'name="head.dz"')
            zout.writestr(info, data)
    line = _one_error_line(_check(renamed))
    assert line == (f"error: {renamed}: not a SeatedHuman FMU (model 'SeatedHuman' lacks "
                    "'head.d_z')")


# ------------------------------------------------------------------ the CI recipe
def test_ci_recipe_and_example_workflow_use_real_options():
    """Every ``seatmodel ...`` command of docs/ci.md and examples/ci/github-actions.yml
    parses with the real command line (no drift), and both build, then check with JUnit."""
    import shlex

    import yaml

    from seatmodel.cli import build_parser

    doc = (REPO / "docs" / "ci.md").read_text()
    recipe = re.search(r"```sh\n(.*?)```", doc, re.S).group(1)
    workflow = yaml.safe_load((REPO / "examples" / "ci" / "github-actions.yml").read_text())
    steps = next(iter(workflow["jobs"].values()))["steps"]
    runs = "\n".join(s["run"] for s in steps if "run" in s)
    for text in (recipe, runs):
        commands = [shlex.split(line.split("#")[0])[1:] for line in text.splitlines()
                    if line.strip().startswith("seatmodel ")]
        assert [c[0] for c in commands] == ["build-fmu", "check-fmu", "check-fmu"], text
        build, check2, check3 = (build_parser().parse_args(c) for c in commands)
        assert check2.fmu == build.out / "SeatedHuman.fmu" and check2.junit is not None
        assert check3.fmu == build.out / "fmi3" / "SeatedHuman.fmu"
        assert check3.junit not in (None, check2.junit)
