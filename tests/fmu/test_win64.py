"""SeatedHuman.fmu's win64 binaries, run under wine by a plain C host built with mingw-w64.

The FMU's ``binaries/win64/SeatedHuman.dll`` is the same C as ``binaries/linux64`` built
with mingw-w64 (``seatmodel/fmu/native_build.py``) next to MuJoCo's own ``mujoco.dll``.
The host (``fmu_src/seated_human/c_host.c``, built for Windows here) loads it with a plain
``LoadLibraryW`` from a directory that holds a broken ``mujoco.dll`` and is also the working
directory, with the FMU in a path with a space and a non-ASCII letter: the DLL must find the
``mujoco.dll`` beside itself. The same host built for Linux runs ``binaries/linux64`` the
same way, and the two transcripts are compared.

Skipped only where wine or mingw-w64 is missing (``scripts/setup.sh`` installs both).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from seatmodel.fmu import wine
from seatmodel.fmu.native_build import check_win64_binary, mingw_missing, pe_exports, pe_imports

pytestmark = pytest.mark.integration

H = 0.001
N_STEPS = 2000  # 2 s
CONTACT_MODELS = (1, 2, 3)  # MB_friction, MB_shear, FE
FMU_DIR_NAME = "FMU dir \u00fc"  # a space and a non-ASCII letter in the path
REL_TOL = 1e-6
# Non-default parameters for the model text (the MB model settles fastest).
PARAMS = {"contact_model": 1, "body.mass": 83.7, "body.stature": 1.8130000000000002,
          "contact.friction": 0.7333, "restraint.stiffness": 12345.678,
          "restraint.damping": 271.828, "solver.dt": 0.00075}


# ------------------------------------------------------------------ fixtures
@pytest.fixture(scope="session")
def win_tools():
    why = mingw_missing()
    if why:
        pytest.skip(f"the win64 binaries are not built or checked here: {why}")


_win_path = wine.win_path  # the Windows path under wine (drive Z: is the Linux root)


@pytest.fixture(scope="session")
def hosts(win_tools, tmp_path_factory) -> dict[str, Path]:
    """The C host built for Linux and for Windows; the Windows one sits beside a broken
    mujoco.dll (a DLL that searched for mujoco.dll by name would get it)."""
    d = tmp_path_factory.mktemp("c_hosts")
    linux = wine.build_c_host(d / "linux" / "c_host", "linux64")
    win = wine.build_c_host(d / "win" / "c_host.exe", "win64")
    (win.parent / "mujoco.dll").write_bytes(b"not a DLL " * 400)
    return {"linux": linux, "win": win}


@pytest.fixture(scope="session")
def fmu_dir(human_dir, win_tools, tmp_path_factory) -> Path:
    """The unzipped FMU (both platforms) at a path with a space and a non-ASCII letter."""
    assert (human_dir / "binaries" / "win64" / "SeatedHuman.dll").is_file(), \
        "mingw-w64 is installed, but the FMU has no win64 binaries"
    dest = tmp_path_factory.mktemp("win64") / FMU_DIR_NAME
    shutil.copytree(human_dir, dest)
    return dest


@pytest.fixture(scope="session")
def vr(human_dir) -> dict[str, int]:
    from fmpy import read_model_description

    return {v.name: v.valueReference for v in read_model_description(str(human_dir))
            .modelVariables}


def run_hosts(hosts, fmu_dir, wine_env, *args: str, win_args=None, locale=None,
              timeout=600) -> dict[str, subprocess.CompletedProcess]:
    """The same host command on linux64 and (under wine) win64; ``args`` after the FMU
    directory and model identifier, ``win_args`` in their place for Windows if given."""
    mode, rest = args[0], list(args[1:])
    lin = subprocess.run([str(hosts["linux"]), mode, str(fmu_dir), "SeatedHuman", *rest],
                         capture_output=True, text=True, timeout=timeout, cwd=fmu_dir.parent)
    pre = ["-L", locale] if locale else []
    win = subprocess.run(["wine", str(hosts["win"]), *pre, mode, _win_path(fmu_dir),
                          "SeatedHuman", *(win_args if win_args is not None else rest)],
                         capture_output=True, text=True, timeout=timeout,
                         cwd=hosts["win"].parent, env=wine_env)
    return {"linux64": lin, "win64": win}


def _transcript(res: subprocess.CompletedProcess) -> list[str]:
    return [ln for ln in res.stdout.splitlines() if not ln.startswith("LOCALE ")]


# ------------------------------------------------------------------ the binaries
def test_win64_dll_imports_only_windows_and_its_c_runtime(human_dir, win_tools):
    win = human_dir / "binaries" / "win64"
    dll, mj = win / "SeatedHuman.dll", win / "mujoco.dll"
    assert dll.is_file() and mj.is_file(), "mingw-w64 is installed, but the FMU has no win64"
    check_win64_binary(dll, mj)  # what the build checks, on the shipped files
    assert sorted(n.lower() for n in pe_imports(dll)) == ["kernel32.dll", "msvcrt.dll"]
    # mujoco.dll is not imported but loaded by full path; it needs the MSVC runtime
    assert any(n.upper().startswith("VCRUNTIME140") for n in pe_imports(mj))
    linux = subprocess.run(["objdump", "-T", str(human_dir / "binaries" / "linux64" /
                                                  "SeatedHuman.so")],
                           capture_output=True, text=True, check=True).stdout
    linux_exports = {ln.split()[-1] for ln in linux.splitlines()
                     if " DF .text" in ln and "*UND*" not in ln}
    assert set(pe_exports(dll)) == linux_exports


# ------------------------------------------------------------------ the same numbers
def _runs(stdout: str) -> dict[int, np.ndarray]:
    runs: dict[int, list[list[float]]] = {}
    current = None
    for line in stdout.splitlines():
        if line.startswith("RUN "):
            current = int(line.split()[1])
            runs[current] = []
        elif line[:1].isdigit() or line[:1] == "-":
            runs[current].append([float(x) for x in line.split()])
    return {k: np.array(v) for k, v in runs.items()}


INPUTS = ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x", "seat.alpha_y", "seat.alpha_z")
#: 4 Hz sines on all six seat axes (amplitude m/s2 or rad/s2, phase rad), so that every output
#: carries a response and not just rounding noise
AMPLITUDE_PHASE = ((0.8, 0.0), (0.6, 1.0), (1.0, 2.0), (0.3, 3.0), (0.3, 4.0), (0.3, 5.0))


def _write_inputs(path: Path, u: np.ndarray) -> None:
    path.write_text("".join(" ".join(f"{float(x)!r}" for x in row) + "\n" for row in u))


def test_win64_runs_each_contact_model_like_linux64(hosts, fmu_dir, wine_env, vr, tmp_path):
    """2 s of 4 Hz seat input on all six axes, each contact model, all outputs: every output
    within 1e-6 of its own rms of the linux64 binary's."""
    from fmpy import read_model_description

    outs = [v for v in read_model_description(str(fmu_dir)).modelVariables
            if v.causality == "output"]
    t = np.arange(N_STEPS) * H
    u = np.column_stack([a * np.sin(2.0 * np.pi * 4.0 * t + p) for a, p in AMPLITUDE_PHASE])
    inputs = tmp_path / "inputs.txt"
    _write_inputs(inputs, u)
    common = [",".join(str(vr[n]) for n in INPUTS), str(vr["contact_model"]),
              ",".join(map(str, CONTACT_MODELS)), *(str(v.valueReference) for v in outs)]
    res = run_hosts(hosts, fmu_dir, wine_env, "-s", str(H), str(inputs), *common,
                    win_args=[str(H), _win_path(inputs), *common])
    for platform, r in res.items():
        assert r.returncode == 0, (platform, r.stdout[-2000:], r.stderr[-2000:])
        assert "STATUS" not in r.stdout and "LOG" not in r.stdout, (platform, r.stdout[:2000])
    lin, win = _runs(res["linux64"].stdout), _runs(res["win64"].stdout)
    # the model's own sensitivity to rounding: linux64 with one input sample changed by a
    # relative 1e-13 (a few hundred ulp; one ulp of a seat input is lost in the base's drive)
    nudged = u.copy()
    nudged[1, 2] *= 1.0 + 1e-13
    _write_inputs(inputs, nudged)
    ulp = subprocess.run([str(hosts["linux"]), "-s", str(fmu_dir), "SeatedHuman", str(H),
                          str(inputs), *common], capture_output=True, text=True, timeout=600)
    assert ulp.returncode == 0, ulp.stderr[-2000:]
    ulp_runs = _runs(ulp.stdout)
    measured = []  # (report line, max |win - lin|, rms, max |nudged - lin|) per model
    for cm in CONTACT_MODELS:
        a, b = lin[cm][:, 1:], win[cm][:, 1:]
        assert a.shape == b.shape == (N_STEPS + 1, len(outs))
        np.testing.assert_array_equal(lin[cm][:, 0], win[cm][:, 0])  # the times
        # t = 0: the shipped settled state, the same model: the same numbers for the MB
        # models; FE's t = 0 goes through MuJoCo's constraint solver on the foam (elliptic
        # cones, flex), where the two MuJoCo builds (MSVC and gcc) round differently: at the
        # state settled 2026-12-18 by up to 2.3e-13 (m/s2, N; measured), at the one before
        # not at all
        if cm == 3:
            np.testing.assert_allclose(a[0], b[0], rtol=0.0, atol=1e-12)
        else:
            np.testing.assert_array_equal(a[0], b[0])
        rms = np.sqrt(np.mean(a**2, axis=0))
        diff = np.abs(a - b).max(axis=0)
        nudge_diff = np.abs(a - ulp_runs[cm][:, 1:]).max(axis=0)
        worst = int(np.argmax(diff / rms))
        line = (f"contact_model {cm}: max |win64 - linux64| {diff.max():.3g}, max / own rms "
                f"{np.max(diff / rms):.3g} ({outs[worst].name}); a 1e-13 input change on "
                f"linux64: {np.max(nudge_diff / rms):.3g}")
        measured.append((line, diff, rms, nudge_diff))
    print("\n" + "\n".join(m[0] for m in measured))
    for line, diff, rms, nudge_diff in measured:
        assert np.all(diff <= REL_TOL * rms), line
        # the difference is rounding, amplified as the model amplifies any last bits
        assert np.max(diff / rms) <= 100 * max(np.max(nudge_diff / rms), 1e-15), line


# ------------------------------------------------------------------ the same errors
def test_win64_errors_and_mujoco_errors_under_wine(hosts, fmu_dir, wine_env, vr):
    """An input out of range and a MuJoCo error: fmi2Error with the message, the process
    goes on, and the transcript is linux64's word for word (under a German locale)."""
    res = run_hosts(hosts, fmu_dir, wine_env, "-e", str(vr["seat.a_x"]), "1e6",
                    locale="German")
    for platform, r in res.items():
        assert r.returncode == 0, (platform, r.stdout[-3000:], r.stderr[-3000:])
    win = _transcript(res["win64"])
    assert win == _transcript(res["linux64"])
    text = "\n".join(win)
    assert ("LOG errors 3 logStatusError: input 'seat.a_x' = 1000000.0 m/s2 is outside "
            "[-1000.0, 1000.0]; value rejected\nSTATUS setReal 3\n") in text
    assert "VALUE 0\n" in text  # the old value kept
    assert ("seatmodel_provoke_mujoco_error: MuJoCo error: deliberate MuJoCo error (test "
            "hook)\nSTATUS provoke 3\n") in text
    assert "STATUS doStepAfterError 3" in text
    assert "STEPS afterReset 10 ok" in text and "STEPS second 10 ok" in text
    assert win[-1] == "SURVIVED"


def test_win64_compiles_the_model_text_of_linux64(hosts, fmu_dir, wine_env, vr):
    """Non-default parameters: the MJCF from the parameter program ("%.17g" of every
    number) is the same text, also when the host runs in a locale with a decimal comma."""
    pairs = [f"{vr[name]}={value!r}" for name, value in PARAMS.items()]
    res = run_hosts(hosts, fmu_dir, wine_env, "-x", *pairs, locale="German")
    for platform, r in res.items():
        assert r.returncode == 0, (platform, r.stdout[-3000:], r.stderr[-3000:])
    win, lin = _transcript(res["win64"]), _transcript(res["linux64"])
    assert lin[0] == "XML" and lin[-1] == "END" and len(lin) > 100
    assert win == lin
    locale_line = res["win64"].stdout.splitlines()[0]
    assert locale_line.startswith("LOCALE "), locale_line
    if locale_line.endswith(" ."):
        pytest.skip(f"wine has no German locale ({locale_line}): the text matched in C")


def test_win64_without_mujoco_dll_fails_instantiate_clearly(hosts, fmu_dir, wine_env, vr,
                                                            tmp_path):
    broken = tmp_path / FMU_DIR_NAME
    shutil.copytree(fmu_dir, broken)
    (broken / "binaries" / "win64" / "mujoco.dll").unlink()
    res = subprocess.run(["wine", str(hosts["win"]), "-e", _win_path(broken), "SeatedHuman",
                          str(vr["seat.a_x"]), "0"], capture_output=True, text=True,
                         timeout=300, cwd=hosts["win"].parent, env=wine_env)
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert "fmi2Instantiate: cannot use MuJoCo: cannot load " in res.stdout, res.stdout
    assert "\\binaries\\win64\\mujoco.dll" in res.stdout, res.stdout
