"""Shared fixtures: cached lab runs of the occupant model (60 s, as the reference experiments)."""

from __future__ import annotations

import importlib.util
import os
import shutil
import stat
from pathlib import Path

import pytest

from seatmodel.simulator import simulate
from seatmodel.studies import LabRun

FS_HZ = 1000.0
LAB_DURATION_S = 60.0

def pytest_configure(config):
    """A user's ``seatmodel calibrate --install`` must not change the tests' model: the user
    calibrated-parameter folder is an empty temporary one for the session (subprocesses, such
    as build_fmu.py, inherit it)."""
    import tempfile

    # The installed pythonfmu first: a pythonfmu FMU run in-process (the example of
    # tests/cosim/test_user_python_fmu.py) puts its resources/ (with a pythonfmu copy that is
    # deleted with the FMU) first on sys.path, and a worker that imported pythonfmu from there
    # could no longer build a Python FMU.
    import pythonfmu  # noqa: F401

    config._seatmodel_calibrated = tempfile.TemporaryDirectory(prefix="seatmodel-calibrated-")
    os.environ["SEATMODEL_CALIBRATED_DIR"] = config._seatmodel_calibrated.name


def pytest_unconfigure(config):
    folder = getattr(config, "_seatmodel_calibrated", None)
    if folder is not None:
        folder.cleanup()


class LabRuns:
    """Runs of ``simulate`` on the lab signal, computed once per session and reused."""

    def __init__(self) -> None:
        self._cache: dict = {}

    def __call__(self, contact_model: str, axis: str, rms: float = 0.3, seed: int = 0,
                 duration: float = LAB_DURATION_S, **parameters):
        key = (contact_model, axis, rms, seed, duration, tuple(sorted(parameters.items())))
        if key not in self._cache:
            t, acc = self.record(contact_model, axis, rms, seed, duration)
            self._cache[key] = simulate(t, acc, contact_model, parameters or None)
        return self._cache[key]

    @staticmethod
    def record(contact_model: str, axis: str, rms: float = 0.3, seed: int = 0,
               duration: float = LAB_DURATION_S):
        """The input record (time s, seat accelerations) of that run: duration * FS_HZ
        samples (0 .. duration - 1/FS_HZ), as calibration's runs."""
        return LabRun(contact_model, axis, duration - 1.0 / FS_HZ, rms, seed).record()


@pytest.fixture(scope="session")
def lab_runs() -> LabRuns:
    return LabRuns()


@pytest.fixture(scope="session")
def project_fmus(tmp_path_factory):
    """SeatedHuman.fmu (FMI 2.0 and, in fmi3/, 3.0) and VehicleRide.fmu built once per session
    with build_fmu.py."""
    import subprocess
    import sys
    from pathlib import Path

    out = tmp_path_factory.mktemp("project_fmus")
    root = Path(__file__).resolve().parents[1]
    res = subprocess.run([sys.executable, str(root / "build_fmu.py"), "--out", str(out)],
                         cwd=root, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    return {"occupant": out / "SeatedHuman.fmu", "occupant3": out / "fmi3" / "SeatedHuman.fmu",
            "vehicle": out / "VehicleRide.fmu"}


@pytest.fixture(scope="session")
def ecos_exe(tmp_path_factory) -> str:
    """Path of an executable ecos CLI (copied from ecospy and made executable if needed)."""
    for cand in (shutil.which("ecos"), str(Path(__file__).resolve().parents[1] / ".venv" / "bin" / "ecos")):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return cand
    spec = importlib.util.find_spec("ecospy")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("ecospy (ecos) not installed")
    binaries = Path(list(spec.submodule_search_locations)[0]) / "binaries"
    if not (binaries / "ecos").is_file():
        pytest.skip("ecospy ships no ecos executable for this platform")
    d = tmp_path_factory.mktemp("ecos")
    for name in ("ecos", "proxyfmu", "libecosc.so"):
        if (binaries / name).is_file():
            shutil.copy2(binaries / name, d / name)
            (d / name).chmod((d / name).stat().st_mode | stat.S_IXUSR)
    return str(d / "ecos")
