"""A plain install (the wheel, no checkout) builds the FMUs and its commands find them.

The wheel is built offline from a copy of what ``pip install .`` reads (pyproject.toml,
setup.py, README.md, LICENSE, seatmodel/, fmu_src/) and installed with ``--no-deps`` into a
fresh venv; a ``.pth`` file lends it this environment's dependencies. Everything then runs
from a folder outside the checkout.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "setup.py", "README.md", "LICENSE", "seatmodel", "fmu_src")
SKIP = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
G = 9.80665


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=900,
                         **kw)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}:\n{res.stdout}\n{res.stderr}"
    return res


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv python, environment, work folder) of a wheel install outside the checkout."""
    import setuptools

    if int(setuptools.__version__.split(".")[0]) < 77:
        pytest.skip(f"setuptools {setuptools.__version__} < 77 (pip install -e '.[dev]')")
    tmp = tmp_path_factory.mktemp("plain_install")
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name, ignore=SKIP)
        else:
            shutil.copy2(REPO / name, src / name)
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "--no-index", "-q", "-w", tmp / "dist", src])
    wheel, = (tmp / "dist").glob("seatmodel-*.whl")
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv])
    py = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", py, "install", "--no-deps", "--no-index",
          "-q", wheel])
    site = Path(_run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
                .stdout.strip())
    deps = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "_seatmodel_test_deps.pth").write_text("\n".join(sorted(deps)) + "\n")
    work = tmp / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(XDG_DATA_HOME=str(tmp / "data"), PATH=f"{venv / 'bin'}:{env.get('PATH', '')}",
               MPLBACKEND="Agg")
    return py, env, work


@pytest.mark.slow
@pytest.mark.integration
def test_plain_install_builds_fmus_that_the_commands_find(installed):
    py, env, work = installed
    where = json.loads(_run([py, "-c", "import json, seatmodel; from seatmodel.fmu import "
                             "project as p; print(json.dumps([seatmodel.__file__, "
                             "str(p.repo_root()), str(p.fmu_src_dir()), "
                             "[str(d) for d in p.fmu_search_dirs()]]))"],
                            cwd=work, env=env).stdout)
    venv = py.parent.parent
    user_dir = Path(env["XDG_DATA_HOME"]) / "seatmodel" / "fmu"
    assert Path(where[0]).is_relative_to(venv)  # the installed package, not the checkout
    assert where[1] == "None"
    assert Path(where[2]) == Path(where[0]).parent / "fmu_src"
    assert where[3] == [str(user_dir)]

    # no FMU yet: one line that says how to build it
    res = subprocess.run(["seatmodel", "validate", "--out", str(work / "v")], cwd=work, env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode != 0
    assert res.stderr.strip().splitlines() == [
        f"error: no SeatedHuman.fmu in {user_dir}: build it with 'seatmodel build-fmu' "
        "(about a minute) or pass --fmu PATH"]

    built = _run(["seatmodel", "build-fmu", "--out", user_dir, "--platforms", "linux64"],
                 cwd=work, env=env)
    assert built.stdout.splitlines() == [f"built and validated {user_dir / n}.fmu"
                                         for n in ("SeatedHuman", "fmi3/SeatedHuman",
                                                   "VehicleRide")]

    # the shipped reference cases are in the wheel: check-fmu runs them from the install
    checked = _run(["seatmodel", "check-fmu", user_dir / "SeatedHuman.fmu", "--junit",
                    work / "report.xml"], cwd=work, env=env)
    assert "all 39 outputs of 3 cases within tolerance" in checked.stdout
    ref_dir = Path(where[0]).parent / "data" / "fmu_reference"
    assert sorted(p.name for p in ref_dir.iterdir()) == [
        f"SeatedHuman_{cm}" for cm in ("FE", "MB_friction", "MB_shear")]

    # the native FMU at rest: outputs zero from the first step, seat.F_z = -m g
    check = _run([py, "-c", f"""
import json, numpy as np
from fmpy import simulate_fmu
r = simulate_fmu({str(user_dir / 'SeatedHuman.fmu')!r}, stop_time=0.05, output_interval=0.001,
                 start_values={{'body.mass': 75.0}})
acc = [n for n in r.dtype.names if '.a_' in n]
print(json.dumps({{'n': len(r), 'a_max': float(max(np.abs(r[n]).max() for n in acc)),
                  'Fz': [float(r['seat.F_z'].min()), float(r['seat.F_z'].max())]}}))
"""], cwd=work, env=env)
    rest = json.loads(check.stdout.strip().splitlines()[-1])
    assert rest["n"] == 51
    assert rest["a_max"] < 0.01
    assert rest["Fz"] == pytest.approx([-75.0 * G] * 2, rel=5e-5)

    # a two-FMU command without --fmu: both found in the user folder and run (both native)
    ride = _run(["seatmodel", "ride", "--out", work / "ride", "--duration", "8",
                 "--road-class", "D", "--no-progress", "--workers", "1"], cwd=work, env=env)
    assert f"using {user_dir / 'VehicleRide.fmu'}" in ride.stderr
    assert f"using {user_dir / 'SeatedHuman.fmu'}" in ride.stderr
    with open(work / "ride" / "comfort_feedback.csv", newline="") as fh:
        seat_z = next(r for r in csv.DictReader(fh) if (r["position"], r["axis"]) == ("seat", "z"))
    assert float(seat_z["a_w"]) > 0.05  # the road shakes the seat


@pytest.mark.slow
@pytest.mark.integration
def test_the_wheel_carries_the_compiled_core_and_the_api_runs_on_it(installed, tmp_path):
    """pip install compiles the C core into the wheel: the installed API loads that library
    (nothing compiled into an empty user cache) and simulate runs the default occupant from
    its shipped settled state, at rest under 1 g (seat.F_z = -m g)."""
    py, env, work = installed
    env = dict(env, SEATMODEL_CACHE=str(tmp_path / "cache"))
    res = _run([py, "-c", """
import json, numpy as np, seatmodel
from seatmodel.core import _library_path
from seatmodel.simulator import Simulator
sim = Simulator({'contact_model': 'MB_shear', 'body.mass': 75.0})
r = seatmodel.simulate(np.arange(51) * 1e-3, np.zeros((51, 6)))
print(json.dumps({'lib': str(_library_path()), 'pkg': seatmodel.__file__,
                  'origin': sim.settled_origin, 'Fz': float(r['seat.F_z'][-1])}))
"""], cwd=work, env=env)
    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert Path(got["lib"]) == Path(got["pkg"]).parent / "_core" / "libseatcore.so"
    assert not (tmp_path / "cache" / "core").exists()  # nothing compiled at run time
    assert got["origin"].endswith("settled state from MB_shear_erect_high.settled")
    assert got["Fz"] == pytest.approx(-75.0 * G, rel=5e-5)
