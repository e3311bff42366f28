"""Session fixtures for the FMU tests: the project's FMUs built once, hosts, instances."""

from __future__ import annotations

import re
import shutil
import subprocess
from ctypes import byref
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from .fmu_runs import Run

REPO = Path(__file__).resolve().parents[2]
ERROR = 3  # fmi2Error


@pytest.fixture(scope="session")
def c_host(tmp_path_factory) -> Path:
    if shutil.which("gcc") is None:
        pytest.skip("gcc not available")
    import fmpy

    exe = tmp_path_factory.mktemp("c_host") / "c_host"
    headers = Path(fmpy.__file__).resolve().parent / "c-code"
    subprocess.run(["gcc", "-O2", "-Wall", f"-I{headers}", "-o", str(exe),
                    str(REPO / "fmu_src" / "seated_human" / "c_host.c"), "-ldl", "-lm"],
                   check=True)
    return exe


@pytest.fixture(scope="session")
def wine_env() -> dict[str, str]:
    """The environment of every wine run (seatmodel.fmu.wine.wine_env: a wine prefix of
    this project's own, created on first use, kept in the cache; no display, no PATH entry
    for the FMU); skips where mingw-w64 or wine is missing (scripts/setup.sh installs
    both)."""
    from seatmodel.fmu import wine

    why = wine.wine_missing()
    if why:
        pytest.skip(f"the win64 binaries cannot be run here: {why}")
    return wine.wine_env()


def clean_env(**extra: str) -> dict[str, str]:
    """A minimal environment: no PYTHONPATH, LD_PRELOAD, LD_LIBRARY_PATH or venv."""
    env = {"PATH": "/usr/bin:/bin", "HOME": "/root", "LANG": "C.UTF-8"}
    env.update(extra)
    return env


def _libraries(*binaries: Path) -> set[Path]:
    """The shared libraries ``binaries`` load (resolved paths), the loader included."""
    libs = set()
    for b in binaries:
        out = subprocess.run(["ldd", str(b)], capture_output=True, text=True,
                             check=True).stdout
        for m in re.finditer(r"(/\S+\.so[\w.]*)", out):
            libs.add(Path(m.group(1)))
    return libs


def sandbox_rows(host: Path, fmu_dir: Path, library: Path, *args: str,
                 forbidden: tuple[str, ...] = ("python",)) -> np.ndarray:
    """The rows ("t y1 y2 ...") of ``host /fmu *args`` run in a bubblewrap sandbox that holds
    the host, the unzipped FMU and only the shared libraries the host and the FMU's
    ``library`` load from outside the FMU (no environment either). No library they load may
    have a ``forbidden`` word in its path (in its name, for one in the FMU). Skips where
    bubblewrap is not installed."""
    if shutil.which("bwrap") is None:
        pytest.skip("bubblewrap is not installed (scripts/setup.sh installs it)")
    libs = _libraries(host, library)
    outside = {p for p in libs if not str(p).startswith(str(fmu_dir))}
    assert not any(word in (str(p) if p in outside else p.name)
                   for p in libs for word in forbidden), libs
    binds = []
    for lib in outside | {Path("/lib64/ld-linux-x86-64.so.2")}:
        binds += ["--ro-bind", str(lib.resolve()), str(lib)]
    cmd = ["bwrap", "--unshare-all", "--die-with-parent", *binds,
           "--ro-bind", str(fmu_dir), "/fmu", "--ro-bind", str(host), "/host",
           "--proc", "/proc", "--dev", "/dev", "--tmpfs", "/tmp", "--chdir", "/tmp",
           "--clearenv", "/host", "/fmu", *args]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, (res.stdout[-3000:], res.stderr[-3000:])
    return np.array([[float(x) for x in ln.split()] for ln in res.stdout.splitlines()
                     if ln[:1].isdigit()])


def recording_slave(owner, unzip_dir: Path, name: str) -> None:
    """Give ``owner`` an instantiated fmpy FMU2Slave of ``unzip_dir`` (``owner.fmu``) whose
    logger appends (status, text) to ``owner.messages``, and ``owner.md``, ``owner.vr``
    (name -> value reference); the callbacks stay alive in ``owner._cb``."""
    from fmpy import calloc, free, read_model_description
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                           fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    owner.md = read_model_description(str(unzip_dir))
    owner.vr = {v.name: v.valueReference for v in owner.md.modelVariables}
    owner.messages = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(
        lambda env, n, status, cat, msg: owner.messages.append((int(status),
                                                                msg.decode("utf-8"))))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    owner._cb = cb
    owner.fmu = FMU2Slave(guid=owner.md.guid, unzipDirectory=str(unzip_dir),
                          modelIdentifier=owner.md.coSimulation.modelIdentifier,
                          instanceName=name)
    owner.fmu.instantiate(callbacks=cb)


class Instance:
    """An fmpy FMU2Slave with a logger that records the FMU's messages."""

    def __init__(self, unzip_dir: Path, name: str = "inst") -> None:
        recording_slave(self, unzip_dir, name)
        self.t = 0.0

    def text(self) -> str:
        return "\n".join(m for _, m in self.messages)

    def init(self, **params: float | int) -> "Instance":
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**params)
        self.fmu.exitInitializationMode()
        self.t = 0.0
        return self

    def set(self, **values: float | int) -> None:
        for name, x in values.items():
            name = name.replace("__", ".")
            v = next(v for v in self.md.modelVariables if v.name == name)
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(x)])
            else:
                self.fmu.setInteger([v.valueReference], [int(x)])

    def get(self, *names: str) -> np.ndarray:
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


# ------------------------------------------------------------------ the real FMUs
@pytest.fixture(scope="session")
def built(project_fmus) -> Path:
    """The folder of the session's FMUs built by build_fmu.py (tests/conftest.py)."""
    return project_fmus["occupant"].parent


def _unzip(built: Path, model: str, tmp_path_factory) -> Path:
    from fmpy import extract

    return Path(extract(str(built / f"{model}.fmu"),
                        str(tmp_path_factory.mktemp(f"{model}_unzipped"))))


@pytest.fixture(scope="session")
def human_dir(built, tmp_path_factory) -> Path:
    return _unzip(built, "SeatedHuman", tmp_path_factory)


@pytest.fixture(scope="session")
def vehicle_dir(built, tmp_path_factory) -> Path:
    return _unzip(built, "VehicleRide", tmp_path_factory)


def _errors(messages: list[tuple[int, str]], start: int) -> str:
    return "\n".join(m for s, m in messages[start:] if s == ERROR)


class Logged(Run):
    """A Run whose FMU messages are recorded (status, text)."""

    def __init__(self, unzip_dir: Path, name: str) -> None:
        recording_slave(self, unzip_dir, name)
        self.model = "SeatedHuman"
        self.outs = [v.valueReference for v in self.md.modelVariables
                     if v.causality == "output"]
        self.k = 0

    def expect_error(self, call, *args, match: str) -> None:
        n = len(self.messages)
        with pytest.raises(FMICallException) as info:
            call(*args)
        assert info.value.status == ERROR
        assert match in _errors(self.messages, n), _errors(self.messages, n)
