"""The FMU in native hosts (ecos, a plain C program) with a clean environment."""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from .conftest import clean_env

pytestmark = pytest.mark.integration

SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<ecos:Scenario xmlns:ecos="http://github.com/Ecos-platform/libecos/resources/schema/Scenario">
  <ecos:action t="{t}">
    <ecos:variable id="instance::seat.a_z"><ecos:real value="{u}"/></ecos:variable>
  </ecos:action>
</ecos:Scenario>
"""
N, H, T_SWITCH, U = 40, 0.001, 0.012, 2.5  # steps, step (s), input switch (s), seat.a_z (m/s2)


def fmpy_reference(make_instance) -> np.ndarray:
    """Rows (t, mass.a_z, seat.F_z, mass.d_z) after init and after each of N steps."""
    inst = make_instance("ref").init()
    rows = [np.r_[0.0, inst.get(*inst.OUT)]]
    for k in range(N):
        y = inst.run([H], u=U if k * H >= T_SWITCH - 1e-12 else 0.0)[0]
        rows.append(np.r_[(k + 1) * H, y])
    return np.array(rows)


def run_ecos(ecos_exe: Path, fmu: Path, cwd: Path, *extra: str, env=None):
    cwd.mkdir(parents=True, exist_ok=True)
    (cwd / "scenario.xml").write_text(SCENARIO.format(t=T_SWITCH, u=U))
    # ecos divides by (steps / 10): fewer than 10 steps crash it with SIGFPE
    return subprocess.run([str(ecos_exe), "simulate", "--path", str(fmu), "--stopTime",
                           str(N * H), "--stepSize", str(H), "--scenarioConfig",
                           str(cwd / "scenario.xml"), *extra],
                          cwd=cwd, env=env or clean_env(), capture_output=True, text=True,
                          timeout=120)


def test_ecos_runs_the_fmu_and_matches_fmpy(ecos_exe, toy_fmu, make_instance, tmp_path):
    res = run_ecos(ecos_exe, toy_fmu, tmp_path / "ecos", "-l", "warn")
    assert res.returncode == 0, (res.returncode, res.stdout, res.stderr)  # not 134/139
    with open(tmp_path / "ecos" / "ToyOscillator.csv") as f:
        rows = list(csv.reader(f, skipinitialspace=True))
    head = rows[0]
    col = {name: head.index(f"instance::{name}[REAL]")
           for name in ("mass.a_z", "seat.F_z", "mass.d_z", "seat.a_z")}
    ref = fmpy_reference(make_instance)
    data = rows[1:]
    assert len(data) >= N - 1
    assert any(float(r[col["seat.a_z"]]) == U for r in data)  # the scenario acted
    for r in data:
        k = int(r[0])
        assert float(r[1]) == pytest.approx(ref[k, 0], abs=1e-12)
        # ecos writes 6 decimals ("{:f}"): the same double formatted the same way must
        # give the same text, so the comparison is as tight as the CSV allows
        for j, name in enumerate(("mass.a_z", "seat.F_z", "mass.d_z")):
            assert r[col[name]] == f"{ref[k, j + 1]:f}", (k, name)


def test_ecos_shows_the_missing_python_message(ecos_exe, toy_fmu, tmp_path):
    res = run_ecos(ecos_exe, toy_fmu, tmp_path / "ecos_bad", "-l", "debug", "--noCsv",
                   env=clean_env(SEATMODEL_FMU_PYTHON="/nonexistent/bin/python"))
    out = res.stdout + res.stderr
    assert "the Python interpreter '/nonexistent/bin/python' (from environment variable " \
           "SEATMODEL_FMU_PYTHON) does not exist" in out
    # ecos itself ignores the failed fmi2Instantiate and exits 0 without simulating
    assert "Wrote CSV" not in out


def run_c_host(c_host: Path, fmu_dir: Path, env=None):
    args = [str(c_host), str(fmu_dir), "ToyOscillator", str(N), str(H), "0", str(U),
            str(T_SWITCH), "7", "8", "9"]
    return subprocess.run(args, env=env or clean_env(), capture_output=True, text=True,
                          timeout=120)


def test_plain_c_host_runs_the_fmu_bit_identically(c_host, toy_dir, make_instance):
    res = run_c_host(c_host, toy_dir)
    assert res.returncode == 0, (res.stdout, res.stderr)
    got = np.array([[float(x) for x in ln.split()] for ln in res.stdout.splitlines()
                    if not ln.startswith(("LOG", "STATUS"))])
    ref = fmpy_reference(make_instance)
    assert got.shape == ref.shape
    # same code, same doubles, same operations: identical up to 1e-12
    np.testing.assert_allclose(got[:, 1:], ref[:, 1:], rtol=0, atol=1e-12)
    assert np.ptp(got[:, 3]) > 1e-4


def copy_fmu_dir(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def test_c_host_with_missing_or_broken_python_fails_clearly(c_host, toy_dir, tmp_path):
    res = run_c_host(c_host, toy_dir, clean_env(SEATMODEL_FMU_PYTHON="/no/such/python"))
    assert res.returncode == 2
    assert "'/no/such/python' (from environment variable SEATMODEL_FMU_PYTHON) does not " \
           "exist or is not executable" in res.stdout
    assert "resources/python_interpreter.txt" in res.stdout  # how to fix it
    broken = copy_fmu_dir(toy_dir, tmp_path / "broken")
    (broken / "resources" / "python_interpreter.txt").write_text("# comment\n/bin/false\n")
    res = run_c_host(c_host, broken)
    assert res.returncode == 2
    assert "the Python interpreter '/bin/false' (from " in res.stdout
    assert "is not runnable" in res.stdout


def test_environment_variable_overrides_the_resources_file(c_host, toy_dir, tmp_path):
    import sys

    moved = copy_fmu_dir(toy_dir, tmp_path / "moved")
    (moved / "resources" / "python_interpreter.txt").write_text("/bin/false\n")
    assert run_c_host(c_host, moved).returncode == 2
    res = run_c_host(c_host, moved, clean_env(SEATMODEL_FMU_PYTHON=sys.executable))
    assert res.returncode == 0, res.stdout


def test_ecos_runs_the_build_venv_and_the_fmus_own_seatmodel(ecos_exe, toy_fmu, tmp_path):
    import sys

    res = run_ecos(ecos_exe, toy_fmu, tmp_path / "ecos_dbg", "-l", "debug", "--noCsv",
                   "--debugLogging")
    assert res.returncode == 0
    line = next(ln for ln in res.stdout.splitlines() if "ToyOscillator: Python" in ln)
    assert f"executable {sys.executable}, prefix {sys.prefix})" in line
    # the package copy inside the FMU is imported, not the source tree
    assert "/resources/seatmodel;" in line
