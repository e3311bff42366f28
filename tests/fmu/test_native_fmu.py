"""SeatedHuman.fmu is a native program: a C library over libmujoco and the model's data.

What the contract's "Portability" section promises, checked as a user would: no Python in
the FMU or needed by it, the same model as ``seatmodel.simulate`` field by field and number
by number, MuJoCo errors as fmi2Error, many instances and runs in one process, a sandbox
with no Python on the file system.
"""

from __future__ import annotations

import ctypes
import functools
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import mujoco
import numpy as np
import pytest

from seatmodel.config import FIELD_OF, ModelConfig, model_config
from seatmodel.interface import OUTPUT_NAMES, PARAMETER_BY_NAME, PARAMETERS, enum_name, enum_value
from seatmodel.parametric import parametric_model
from seatmodel.errors import SimulationError
from seatmodel.simulator import Simulator, simulate

from .conftest import Logged, clean_env, sandbox_rows
from .fmu_runs import H

pytestmark = pytest.mark.integration
ERROR = 3
FIELDS = ("body_pos", "body_quat", "body_ipos", "body_mass", "body_inertia", "jnt_stiffness",
          "dof_damping", "geom_size", "geom_pos", "site_pos", "actuator_gainprm",
          "actuator_biasprm", "pair_friction", "flex_friction", "qpos0")
CONTINUOUS = tuple(v.name for v in PARAMETERS if v.kind == "Real")


# ------------------------------------------------------------------ what the FMU holds
def test_fmu_holds_a_native_library_and_data_only(built):
    with zipfile.ZipFile(built / "SeatedHuman.fmu") as z:
        names = z.namelist()
    binaries = sorted(n for n in names if n.startswith("binaries/"))
    assert "binaries/linux64/SeatedHuman.so" in binaries
    assert any(re.fullmatch(r"binaries/linux64/libmujoco\.so\.[\d.]+", n) for n in binaries)
    resources = [n for n in names if n.startswith("resources/")]
    assert "resources/models/index.txt" in resources
    assert all(re.fullmatch(r"resources/models/[\w.]+\.(xml|par|out|settled|txt)", n)
               for n in resources), resources
    assert len([n for n in resources if n.endswith(".settled")]) == 18


def _dynamic(path: Path) -> str:
    return subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True,
                          check=True).stdout


def _glibc_versions(path: Path) -> list[tuple[int, ...]]:
    out = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True,
                         check=True).stdout
    return [tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([\d.]+)", out)]


def test_binary_links_libmujoco_by_origin_no_python_no_newer_glibc(human_dir):
    lib = human_dir / "binaries" / "linux64"
    so = lib / "SeatedHuman.so"
    dyn = _dynamic(so)
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", dyn)
    assert any(n.startswith("libmujoco.so") for n in needed), needed
    assert not any("python" in n for n in needed), needed
    assert re.search(r"\((RUNPATH|RPATH)\)\s+Library (runpath|rpath): \[\$ORIGIN\]", dyn), dyn
    mujoco_lib = next(lib.glob("libmujoco.so*"))
    assert max(_glibc_versions(so)) <= max(_glibc_versions(mujoco_lib))
    # it loads with no library path set, from any working directory
    res = subprocess.run([sys.executable, "-c", f"import ctypes; ctypes.CDLL({str(so)!r})"],
                         env=clean_env(), cwd="/", capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


# ------------------------------------------------------------------ the same model as Python
def _native(run: Logged) -> ctypes.CDLL:
    dll = run.fmu.dll
    dll.seatmodel_model_xml.restype = ctypes.c_char_p
    dll.seatmodel_model_xml.argtypes = [ctypes.c_void_p]
    dll.seatmodel_save_model.restype = ctypes.c_int
    dll.seatmodel_save_model.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    return dll


def _draws(n: int, seed: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        p = {}
        for name in CONTINUOUS:
            var = PARAMETER_BY_NAME[name]
            if var.sentinel is not None and rng.uniform() < 0.3:
                p[name] = var.sentinel  # the shipped value, one draw in three
            else:
                low = var.min if var.explicit_min is None else var.explicit_min
                p[name] = float(rng.uniform(low, var.max))
        p["contact_model"] = int(rng.integers(1, 4))
        p["posture"] = int(rng.integers(1, 3))
        p["backrest_support"] = int(rng.integers(1, 4))
        out.append(p)
    return out


def _initialised(human_dir: Path, name: str, params: dict, exit_init: bool = True) -> Logged:
    """An instance with ``params`` set in initialization mode (left there if not
    ``exit_init``)."""
    run = Logged(human_dir, name)
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    for key, value in params.items():
        if PARAMETER_BY_NAME[key].kind == "Real":
            run.fmu.setReal([run.vr[key]], [value])
        else:
            run.fmu.setInteger([run.vr[key]], [value])
    if exit_init:
        run.fmu.exitInitializationMode()
    return run


def test_a_wrong_state_pointer_is_an_error_not_a_crash(human_dir):
    """The host passes the state itself to fmi2FreeFMUstate where a pointer to it belongs (the
    Reference-FMUs' fmusim v0.0.39 does), or a freed state: fmi2Error with a message, the
    FMU's memory untouched; the state still restores."""
    run = _initialised(human_dir, "states", {})
    run.fmu.doStep(0.0, H)
    state = run.fmu.getFMUstate()
    after = [run.fmu.doStep(H * (1 + k), H) or run.fmu.getReal(run.outs) for k in range(3)]
    run.expect_error(run.fmu.fmi2FreeFMUstate, run.fmu.component,
                     ctypes.cast(state, ctypes.POINTER(ctypes.c_void_p)),
                     match="fmi2FreeFMUstate: got the state itself where a pointer to it is "
                     "expected (pass &state); nothing freed")
    run.fmu.setFMUstate(state)
    again = [run.fmu.doStep(H * (1 + k), H) or run.fmu.getReal(run.outs) for k in range(3)]
    assert again == after
    run.fmu.freeFMUstate(state)
    run.expect_error(run.fmu.setFMUstate, state, match="fmi2SetFMUstate: not a state of this FMU")
    run.free()


def _python_settles(params: dict) -> bool:
    return _settles(tuple(sorted(params.items())))


@functools.lru_cache(maxsize=None)
def _settles(items: tuple) -> bool:
    try:
        Simulator(dict(items))
    except (SimulationError, mujoco.FatalError):
        return False
    return True


@pytest.mark.parametrize("params", [{}] + _draws(12, seed=3),
                         ids=["default"] + [f"draw{k}" for k in range(12)])
def test_compiled_model_equals_pythons_field_by_field(human_dir, tmp_path, params):
    """The default occupant and 12 draws of every continuous parameter across its range
    (and of the enumerations). A draw the occupant cannot settle in (a heavy FE occupant at
    a long solver.dt blows up) fails in the FMU with fmi2Error, as in Python."""
    config = model_config(params)
    want_xml = parametric_model(config.contact_model, config.posture,
                                config.backrest_support).xml(config)
    if not _python_settles(params):
        run = _initialised(human_dir, "unsettled", params, exit_init=False)
        run.expect_error(run.fmu.exitInitializationMode, match="cannot create the model")
        run.fmu.freeInstance()
        return
    run = _initialised(human_dir, "fields", params)
    dll = _native(run)
    assert dll.seatmodel_model_xml(run.fmu.component).decode() == want_xml
    path = tmp_path / "native.mjb"
    assert dll.seatmodel_save_model(run.fmu.component, str(path).encode()) == 0
    got = mujoco.MjModel.from_binary_path(str(path))
    want = mujoco.MjModel.from_xml_string(want_xml)
    for name in FIELDS:
        assert np.array_equal(getattr(got, name), getattr(want, name)), name
    assert got.opt.timestep == want.opt.timestep == config.timestep_s
    # and it runs as simulate runs it, to the bit (the Python API is the FMU's own core)
    t = np.arange(101) * H
    acc = np.zeros((t.size, 6))
    acc[:, 0] = 0.8 * np.sin(2 * np.pi * 3.0 * t)
    acc[:, 2] = 1.2 * np.sin(2 * np.pi * 5.0 * t)
    acc[:, 4] = 0.3 * np.sin(2 * np.pi * 2.0 * t)
    got_rows = _fmu_rows(run, acc, H)
    run.free()
    rest = {k: v for k, v in params.items() if k != "contact_model"}
    ref = simulate(t, acc, config.contact_model, rest)
    assert got_rows.tobytes() == np.column_stack([ref[n] for n in OUTPUT_NAMES]).tobytes()


def test_most_random_draws_settle():
    """The draws above are no test of the settled ones if nearly all of them fail."""
    assert sum(_python_settles(p) for p in _draws(12, seed=3)) >= 10


def _fmu_rows(run: Logged, acc: np.ndarray, h: float) -> np.ndarray:
    outs = [run.vr[n] for n in OUTPUT_NAMES]
    ins = [run.vr[n] for n in ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x",
                               "seat.alpha_y", "seat.alpha_z")]
    rows = [run.fmu.getReal(outs)]
    for k in range(acc.shape[0] - 1):
        run.fmu.setReal(ins, list(acc[k]))
        run.fmu.doStep(k * h, h)
        rows.append(run.fmu.getReal(outs))
    return np.array(rows)


@pytest.mark.parametrize("params", [
    {"contact_model": 1, "body.mass": 95.0, "body.stature": 1.86, "contact.friction": 0.8},
    {"contact_model": 2, "body.mass": 58.0, "body.stature": 1.62, "restraint.stiffness": 15e3,
     "restraint.damping": 500.0, "solver.dt": 0.0005, "posture": 2},
    {"contact_model": 2, "restraint.pelvis.stiffness_x": 18e3, "restraint.back.damping_z": 350.0,
     "restraint.back.stiffness_torsion": 500.0, "backrest_support": 1},
    {"contact_model": 3, "body.mass": 110.0, "body.stature": 1.95, "backrest_support": 2},
])
def test_other_occupants_settle_in_the_binary_like_simulate(human_dir, params):
    """A non-default occupant settles in C; its run equals simulate's to the bit."""
    t = np.arange(301) * H
    acc = np.zeros((t.size, 6))
    acc[:, 0] = 0.8 * np.sin(2 * np.pi * 3.0 * t)
    acc[:, 2] = 1.2 * np.sin(2 * np.pi * 5.0 * t)
    run = _initialised(human_dir, "other", params)
    got = _fmu_rows(run, acc, H)
    run.free()
    rest = {k: v for k, v in params.items() if k != "contact_model"}
    ref = simulate(t, acc, enum_name("ContactModel", params["contact_model"]), rest)
    want = np.column_stack([ref[n] for n in OUTPUT_NAMES])
    assert got.tobytes() == want.tobytes()
    assert np.ptp(want[:, OUTPUT_NAMES.index("head.a_z")]) > 0.1  # a moving response


def test_default_occupant_starts_from_the_shipped_settled_state(human_dir):
    """At the defaults the FMU loads the settled state that ships with the package: its
    first outputs are the Simulator's at t = 0, at rest."""
    for cm in (1, 2, 3):
        run = _initialised(human_dir, "rest", {"contact_model": cm})
        got = np.array(run.fmu.getReal([run.vr[n] for n in OUTPUT_NAMES]))
        run.free()
        sim = Simulator({"contact_model": cm})
        np.testing.assert_array_equal(got, sim.outputs())
        acc = [OUTPUT_NAMES.index(f"{s}.a_{a}") for s in ("pelvis", "head") for a in "xyz"]
        assert np.max(np.abs(got[acc])) < 0.01


# ------------------------------------------------------------------ the files Python and C share
def test_the_fmus_output_programs_are_the_ones_python_executes(human_dir):
    """Every <base>.out in the FMU parses to the OutputProgram of the compiled model of
    that combination (the C runtime runs the same data: see the bit-for-bit runs below)."""
    from seatmodel.fmu.model_files import combinations
    from seatmodel.outputs import OutputProgram

    models = human_dir / "resources" / "models"
    for _, (cm, po, su) in combinations():
        got = OutputProgram.parse((models / f"{cm}_{po}_{su}.out").read_text(encoding="ascii"))
        want = Simulator({"contact_model": cm, "posture": po, "backrest_support": su})
        assert got == want.outmap.program, (cm, po, su)


@pytest.mark.parametrize("ext, change, match", [
    (".out", lambda b: b.replace(b"seatmodel-outputs 2", b"seatmodel-outputs 1", 1),
     "not a seatmodel-outputs 2 program"),
    (".settled", lambda b: b"SMSETTL2" + b[8:], "does not belong to"),
    (".settled", lambda b: b[:-8], "does not belong to"),
    (".settled", lambda b: b[:8] + (1).to_bytes(8, "little") + b[16:], "does not belong to"),
])
def test_c_runtime_refuses_a_file_of_another_version_or_size(human_dir, tmp_path, ext, change,
                                                            match):
    """The C readers check what the Python writers write: the version and the sizes."""
    copy = tmp_path / "fmu"
    shutil.copytree(human_dir, copy)
    for path in (copy / "resources" / "models").glob(f"*{ext}"):
        path.write_bytes(change(path.read_bytes()))
    run = Logged(copy, "refused")
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    run.fmu.setInteger([run.vr["contact_model"]], [2])
    run.expect_error(run.fmu.exitInitializationMode, match=match)
    run.fmu.freeInstance()


# ------------------------------------------------------------------ one step-splitting rule
AWKWARD_SPANS = [(0.0015, 1e-3), (1e-3 * (1 + 1e-12), 1e-3), (1e-3 * (1 - 1e-12), 1e-3),
                 (0.0025, 1e-3), (0.0035, 1e-3), (0.003 - 1e-11, 1e-3), (0.003 - 1e-13, 1e-3),
                 (0.1, 1e-3), (0.3, 1e-3), (1e-10, 1e-3), (0.0007, 5e-4), (0.001, 3e-4),
                 (7.0, 7e-4), (0.01 / 3, 1e-3 / 3), (1e3, 1e-3)]


def test_c_runtime_splits_steps_by_the_python_rule(human_dir):
    """seatmodel.steps.whole_steps and the C runtime's whole_steps give the same split."""
    from seatmodel.steps import whole_steps

    run = Logged(human_dir, "split")
    fn = run.fmu.dll.seatmodel_whole_steps
    fn.restype = ctypes.c_longlong
    fn.argtypes = [ctypes.c_double, ctypes.c_double, ctypes.POINTER(ctypes.c_int)]
    whole = ctypes.c_int(-1)
    for span, step in AWKWARD_SPANS:
        n = fn(span, step, ctypes.byref(whole))
        assert (n, bool(whole.value)) == whole_steps(span, step), (span, step)
    run.free()
    assert whole_steps(0.0015, 1e-3) == (1, False)  # a whole step and a remainder
    assert whole_steps(1e-3 * (1 + 1e-12), 1e-3) == (1, True)


@pytest.mark.parametrize("dt", [0.0015, 1e-3 * (1 + 1e-12), 0.0025])
def test_awkward_communication_steps_equal_simulator_advance(human_dir, dt):
    """doStep of a span that is not whole physics steps (or only nearly) gives the
    Simulator.advance outputs bit for bit (both run the one C core on the same files)."""
    run = _initialised(human_dir, "awkward", {"contact_model": 2})
    sim = Simulator({"contact_model": 2})
    ins = [run.vr[n] for n in ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x",
                               "seat.alpha_y", "seat.alpha_z")]
    outs = [run.vr[n] for n in OUTPUT_NAMES]
    got, want = [], []
    for k in range(40):
        u = [0.5 * np.sin(0.3 * k), 0.0, 1.5 * np.sin(0.2 * k), 0.0, 0.1 * np.cos(0.1 * k), 0.0]
        run.fmu.setReal(ins, u)
        run.fmu.doStep(k * dt, dt)
        got.append(run.fmu.getReal(outs))
        sim.advance(np.array(u), dt)
        want.append(sim.outputs())
    run.free()
    np.testing.assert_array_equal(np.array(got), np.array(want))
    assert np.ptp(np.array(want)[:, OUTPUT_NAMES.index("head.a_z")]) > 0.0  # it moved


# ------------------------------------------------------------------ MuJoCo errors
def _host_mujoco_error() -> None:
    """A MuJoCo error raised in this process's own mujoco (an invalid state signature)."""
    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    with pytest.raises(mujoco.FatalError, match="invalid state signature"):
        mujoco.mj_stateSize(model, 1 << 30)


def test_a_mujoco_error_is_fmi2error_and_leaves_the_hosts_mujoco_alone(human_dir):
    _host_mujoco_error()  # Python's own handler before ...
    run = _initialised(human_dir, "mjerror", {})
    dll = run.fmu.dll
    dll.seatmodel_provoke_mujoco_error.restype = ctypes.c_int
    dll.seatmodel_provoke_mujoco_error.argtypes = [ctypes.c_void_p]
    start = len(run.messages)
    assert dll.seatmodel_provoke_mujoco_error(run.fmu.component) == ERROR
    errors = [m for s, m in run.messages[start:] if s == ERROR]
    assert errors and "MuJoCo" in errors[-1], run.messages[start:]
    _host_mujoco_error()  # ... and after: the host's handler is intact
    with pytest.raises(ValueError):
        mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom/></worldbody></mujoco>")
    run.fmu.freeInstance()


# ------------------------------------------------------------------ many runs, one process
def test_runs_and_instances_of_other_contact_models_in_one_process(built, tmp_path):
    out = tmp_path / "runs.npz"
    res = subprocess.run([sys.executable, str(Path(__file__).with_name("many_runs.py")),
                          str(built / "SeatedHuman.fmu"), str(tmp_path), str(out)],
                         capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    data = np.load(out)
    t = np.arange(501) * H
    acc = np.zeros((t.size, 6))
    acc[:, 2] = np.sin(2 * np.pi * 4.0 * t)
    ref = {cm: simulate(t, acc, cm)["head.a_z"] for cm in ("MB_shear", "FE")}
    runs, alternating = data["simulate_fmu"], data["alternating"]
    np.testing.assert_allclose(runs[0], ref["MB_shear"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(runs[1], ref["FE"], rtol=0, atol=1e-9)
    # alternating instances, the first one's extraction deleted: as their single runs
    np.testing.assert_array_equal(alternating[0], runs[0][1:])
    np.testing.assert_array_equal(alternating[1], runs[1][1:])
    # 20 create/free cycles: no memory growth after the first few (a leaked FE model and
    # data would add megabytes per cycle)
    rss = data["rss"]
    assert rss[-1] - rss[4] < 4e6, rss


# ------------------------------------------------------------------ no Python at all
def test_the_fmu_alone_runs_in_a_sandbox_without_python(built, c_host, tmp_path):
    from fmpy import extract, read_model_description

    fmu_dir = Path(extract(str(built / "SeatedHuman.fmu"), str(tmp_path / "fmu")))
    so = fmu_dir / "binaries" / "linux64" / "SeatedHuman.so"
    md = read_model_description(str(fmu_dir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    picks = ["pelvis.a_x", "head.a_z", "seat.F_z", "trunk.r_y"]
    n, u, t_switch = 200, 1.5, 0.02
    rows = sandbox_rows(c_host, fmu_dir, so, "SeatedHuman", str(n), str(H),
                        str(vr["seat.a_x"]), str(u), str(t_switch), *[str(vr[p]) for p in picks])
    # fmpy's run of the same FMU with the same input
    run = Logged(fmu_dir, "fmpy")
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    run.fmu.exitInitializationMode()
    want = [run.fmu.getReal([vr[p] for p in picks])]
    for k in range(n):
        run.fmu.setReal([vr["seat.a_x"]], [u if k * H >= t_switch - 1e-12 else 0.0])
        run.fmu.doStep(k * H, H)
        want.append(run.fmu.getReal([vr[p] for p in picks]))
    run.free()
    assert rows.shape == (n + 1, 1 + len(picks))
    np.testing.assert_allclose(rows[:, 1:], np.array(want), rtol=0, atol=1e-9)
    assert np.ptp(rows[:, 1]) > 1e-3


def test_the_plain_c_host_runs_the_fmu_from_a_relative_folder(built, c_host, tmp_path):
    """``c_host fmu_dir ...`` with a relative folder, as a user types it: the host passes an
    absolute resource URI and the occupant sits with its weight on the seat."""
    from fmpy import extract, read_model_description

    fmu_dir = Path(extract(str(built / "SeatedHuman.fmu"), str(tmp_path / "unpacked")))
    vr = {v.name: v.valueReference for v in read_model_description(str(fmu_dir)).modelVariables}
    res = subprocess.run([str(c_host), fmu_dir.name, "SeatedHuman", "5", str(H),
                          str(vr["seat.a_z"]), "0", "0", str(vr["seat.F_z"])],
                         cwd=fmu_dir.parent, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, (res.stdout[-2000:], res.stderr[-2000:])
    rows = [ln.split() for ln in res.stdout.splitlines() if ln[:1].isdigit()]
    assert len(rows) == 6
    assert all(float(r[1]) == pytest.approx(-75.0 * 9.80665, rel=1e-4) for r in rows)


def test_enumerations_and_parameters_reach_the_native_model(human_dir):
    """Every parameter of the contract is accepted and changes the response."""
    base = _initialised(human_dir, "base", {})
    y0 = np.array(base.fmu.getReal([base.vr["seat.F_z"]]))
    base.free()
    heavy = _initialised(human_dir, "heavy", {"body.mass": 100.0})
    y1 = np.array(heavy.fmu.getReal([heavy.vr["seat.F_z"]]))
    heavy.free()
    # at rest the seat carries the body's weight (static load equals body weight)
    assert y0[0] == pytest.approx(-75.0 * 9.80665, rel=1e-3)
    assert y1[0] == pytest.approx(-100.0 * 9.80665, rel=1e-3)
    assert enum_value("ContactModel", "FE") == 3


@pytest.mark.parametrize("name", CONTINUOUS)
def test_fmu_and_python_api_accept_exactly_the_contracts_parameter_range(human_dir, name):
    """One table of ranges: its min and max are accepted, the next double beyond either is
    rejected, by the FMU and by the Python API (model_config and ModelConfig) alike."""
    var = PARAMETER_BY_NAME[name]
    field = FIELD_OF[name]
    run = Logged(human_dir, f"range_{name}")
    run.fmu.setupExperiment(startTime=0.0)
    run.fmu.enterInitializationMode()
    vr = run.vr[name]
    # a restraint parameter also takes -1, the shipped value, besides [0, max]
    low = var.min if var.explicit_min is None else var.explicit_min
    shipped = "" if var.sentinel is None else f" (or {var.sentinel!r}: the shipped value)"
    accepted = (low, var.max) if var.sentinel is None else (var.sentinel, low, var.max)
    for ok in accepted:
        assert getattr(model_config({name: ok}), field) == ok
        assert getattr(ModelConfig(**{field: ok}), field) == ok
        run.fmu.setReal([vr], [ok])
        assert run.fmu.getReal([vr]) == [ok]
    for bad in (np.nextafter(low, -np.inf), np.nextafter(var.max, np.inf)):
        # the Python API's words are the FMU's (one check, in the C core)
        words = (f"parameter '{name}' = {float(bad)!r} {var.unit} is outside "
                 f"[{low!r}, {var.max!r}]{shipped}")
        with pytest.raises(ValueError, match=f"^{re.escape(words)}$"):
            model_config({name: float(bad)})
        with pytest.raises(ValueError, match=f"^{re.escape(words)}$"):
            ModelConfig(**{field: float(bad)})
        run.expect_error(run.fmu.setReal, [vr], [float(bad)], match=f"{words}; rejected")
        assert run.fmu.getReal([vr]) == [var.max]  # the last accepted value is kept
    run.fmu.freeInstance()


# ------------------------------------------------------------------ bad input, broken physics
@pytest.mark.parametrize("value", [1000.5, -2e3, float("nan"), float("inf")])
def test_out_of_range_input_is_rejected_and_the_old_value_kept(human_dir, value):
    run = _initialised(human_dir, "range", {})
    vr = run.vr["seat.a_z"]
    run.fmu.setReal([vr], [1000.0])  # the limit itself is accepted
    match = ("non-finite value" if not np.isfinite(value)
             else "is outside [-1000.0, 1000.0]")
    run.expect_error(run.fmu.setReal, [vr], [value], match=match)
    assert run.fmu.getReal([vr]) == [1000.0]
    run.free()


@pytest.mark.parametrize("contact_model", [1, 2, 3])
def test_a_step_that_goes_unstable_is_reported_like_simulate(human_dir, contact_model):
    """The largest accepted accelerations on all six inputs, held, at the largest accepted
    step (2 ms), break every contact model (tests/test_simulator.py measures when): the FMU
    says so with simulate's message at simulate's step, refuses to go on, and recovers from
    a state."""
    dt = 0.002
    run = _initialised(human_dir, "unstable", {"contact_model": contact_model, "solver.dt": dt})
    ins = [run.vr[n] for n in ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x",
                               "seat.alpha_y", "seat.alpha_z")]
    run.fmu.doStep(0.0, dt)
    good = run.fmu.getFMUstate()
    run.fmu.setReal(ins, [1000.0] * 6)
    start, t = len(run.messages), dt
    with pytest.raises(Exception) as info:
        for _ in range(500):
            run.fmu.doStep(t, dt)
            t += dt
    assert getattr(info.value, "status", None) == ERROR
    time = np.arange(502) * dt
    acc = np.zeros((502, 6))
    acc[1:, :] = 1000.0
    with pytest.raises(SimulationError) as whole:
        simulate(time, acc, enum_name("ContactModel", contact_model), {"solver.dt": dt})
    assert any(str(whole.value) in m for s, m in run.messages[start:] if s == ERROR)
    run.expect_error(run.fmu.doStep, t + dt, dt, match="in the error state")
    run.fmu.setFMUstate(good)  # back to a good state: it steps again
    run.fmu.setReal(ins, [0.0] * 6)
    run.fmu.doStep(dt, dt)
    assert np.all(np.isfinite(run.fmu.getReal([run.vr[n] for n in OUTPUT_NAMES])))
    run.fmu.freeFMUstate(good)
    run.free()


# ------------------------------------------------------------------ model structure
def test_outputs_declare_no_dependencies_and_no_input_moves_one_before_a_step(human_dir):
    """No direct feedthrough, declared (contract v3) and held: an input set between steps
    changes no output until the next fmi2DoStep."""
    import xml.etree.ElementTree as ET

    root = ET.parse(human_dir / "modelDescription.xml").getroot()
    unknowns = root.findall("ModelStructure/Outputs/Unknown")
    assert len(unknowns) == len(OUTPUT_NAMES)
    assert all(u.get("dependencies") == "" for u in unknowns)
    assert all(u.get("dependencies") == ""
               for u in root.findall("ModelStructure/InitialUnknowns/Unknown"))
    run = _initialised(human_dir, "feedthrough", {"contact_model": 2})
    outs = [run.vr[n] for n in OUTPUT_NAMES]
    ins = [run.vr[n] for n in ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x",
                               "seat.alpha_y", "seat.alpha_z")]
    run.fmu.setReal(ins, [0.5, -0.3, 1.0, 0.2, -0.1, 0.05])
    run.fmu.doStep(0.0, H)
    before = run.fmu.getReal(outs)
    run.fmu.setReal(ins, [-40.0, 25.0, 60.0, -9.0, 7.0, -3.0])  # a very different input
    assert run.fmu.getReal(outs) == before
    run.fmu.doStep(H, H)
    assert run.fmu.getReal(outs) != before
    run.free()
