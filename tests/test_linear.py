"""The linearised occupant (seatmodel.linear): analytic oscillators, the output timing against
simulate, agreement with the random-input H1 estimate, reduction, files and the CLI."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal
from scipy.io import loadmat

import mujoco

from seatmodel.cli import main
from seatmodel.excitation import random_noise
from seatmodel.interface import INPUT_NAMES, OUTPUT_NAMES
from seatmodel.linear import (LinearModel, h1_agreement, linearize, linearize_mujoco,
                              load_linear_model)
from seatmodel.simulator import simulate

SEGMENTS = ("pelvis", "trunk", "head")
MAG_TOL_PCT, PHASE_TOL_DEG = 5.0, 10.0


# -- analytic oscillators ------------------------------------------------------------------

def chain_mjcf(masses, stiffness, damping, dt: float) -> str:
    """Masses in a chain of slide joints (x) on a 1e8 kg base driven by its acceleration,
    as the seat base is; joint j has a spring and damper to the previous body."""
    bodies, close = [], []
    for j, (m, k, c) in enumerate(zip(masses, stiffness, damping), start=1):
        bodies.append(f'<body name="m{j}"><joint name="x{j}" type="slide" axis="1 0 0" '
                      f'stiffness="{k!r}" damping="{c!r}"/>'
                      f'<inertial pos="0 0 0" mass="{m!r}" diaginertia="0.01 0.01 0.01"/>'
                      f'<site name="s{j}"/>')
        close.append("</body>")
    sensors = "".join(f'<framelinacc name="m{j}-acc" objtype="site" objname="s{j}"/>'
                      f'<jointpos name="x{j}-pos" joint="x{j}"/>'
                      for j in range(1, len(masses) + 1))
    return f"""<mujoco><option timestep="{dt!r}" integrator="Euler"/>
      <worldbody><body name="base"><joint name="base_x" type="slide" axis="1 0 0"/>
        <inertial pos="0 0 0" mass="1e8" diaginertia="1e8 1e8 1e8"/>
        {''.join(bodies)}{''.join(close)}</body></worldbody>
      <actuator><motor name="drive" joint="base_x" gear="1e8"/></actuator>
      <sensor>{sensors}</sensor></mujoco>"""


def chain_matrices(masses, stiffness, damping):
    """Mass, stiffness, damping matrices in the relative joint coordinates x_j."""
    n = len(masses)
    M = np.array([[sum(masses[max(i, j):]) for j in range(n)] for i in range(n)])
    return M, np.diag(stiffness), np.diag(damping)


def analytic_continuous(M, K, Cd, f):
    """Absolute acceleration of every mass per base acceleration, and relative joint
    positions per base acceleration: (M s^2 + C s + K) x = -M e1 u."""
    n = M.shape[0]
    S = np.tril(np.ones((n, n)))
    e1 = np.eye(n)[:, 0]
    acc, pos = [], []
    for s in 2j * np.pi * np.asarray(f):
        x = np.linalg.solve(M * s * s + Cd * s + K, -M @ e1)
        pos.append(x)
        acc.append(1.0 + s * s * (S @ x))
    return np.array(acc), np.array(pos)


def analytic_discrete(M, K, Cd, h, f):
    """The same for MuJoCo's Euler step (semi-implicit, implicit joint damping) with the
    Simulator's output timing, in closed form: (M + hC)(v' - v) = h(-Kx - Cv - M e1 u),
    x' = x + h v'; accelerations reported one sample after the state they come from."""
    n = M.shape[0]
    S = np.tril(np.ones((n, n)))
    e1 = np.eye(n)[:, 0]
    acc, pos = [], []
    for z in np.exp(2j * np.pi * np.asarray(f) * h):
        lhs = (z - 1) * (M + h * Cd) + h * Cd + h * h * z / (z - 1) * K
        v = np.linalg.solve(lhs, -h * M @ e1)
        x = h * z * v / (z - 1)
        pos.append(x)
        acc.append(S @ np.linalg.solve(M, -K @ x - Cd @ v) / z)
    return np.array(acc), np.array(pos)


def linear_chain(masses, stiffness, damping, dt):
    model = mujoco.MjModel.from_xml_string(chain_mjcf(masses, stiffness, damping, dt))
    data = mujoco.MjData(model)
    return linearize_mujoco(model, data, [model.actuator("drive").id])


def oscillator_errors(masses, stiffness, damping, dt, reference):
    f = np.linspace(0.5, 20.0, 80)
    lm = linear_chain(masses, stiffness, damping, dt)
    H = lm.frequency_response(f)[:, :, 0]
    M, K, Cd = chain_matrices(masses, stiffness, damping)
    acc, pos = (analytic_discrete(M, K, Cd, dt, f) if reference == "discrete"
                else analytic_continuous(M, K, Cd, f))
    errors = []
    for j in range(len(masses)):
        for got, want in ((H[:, lm.outputs.index(f"m{j + 1}-acc[0]")], acc[:, j]),
                          (H[:, lm.outputs.index(f"x{j + 1}-pos")], pos[:, j])):
            errors.append(float(np.max(np.abs(got - want) / np.abs(want))))
    return errors


ONE_DOF = ([10.0], [10.0 * (2 * np.pi * 4.0) ** 2], [2 * 0.2 * 10.0 * 2 * np.pi * 4.0])
TWO_DOF = ([20.0, 10.0], [20.0 * (2 * np.pi * 3.0) ** 2, 10.0 * (2 * np.pi * 7.0) ** 2],
           [150.0, 40.0])


@pytest.mark.parametrize("chain", [ONE_DOF, TWO_DOF], ids=["1dof", "2dof"])
def test_oscillator_equals_the_analytic_step_recurrence(chain):
    # dt = 1 ms as the occupant: the exact z-domain response of MuJoCo's Euler step
    assert max(oscillator_errors(*chain, 1e-3, "discrete")) < 0.005


@pytest.mark.parametrize("chain", [ONE_DOF, TWO_DOF], ids=["1dof", "2dof"])
def test_oscillator_approaches_the_analytic_continuous_frf(chain):
    # small step: the sampled system tends to (M s^2 + C s + K) x = -M e1 u
    assert max(oscillator_errors(*chain, 1e-5, "continuous")) < 0.005


def test_oscillator_reduces_to_its_minimal_order_and_to_scipy():
    lm = linear_chain(*ONE_DOF, 1e-3).select(["m1-acc[0]", "x1-pos"])
    f = np.linspace(0.5, 20.0, 40)
    # the base's position and velocity (eigenvalues at 1) reach no output: dropped
    assert np.sum(np.abs(np.linalg.eigvals(lm.A) - 1) < 1e-6) == 2
    red = lm.reduced(3)  # spring-mass (2) and the one-sample delay of the acceleration (1)
    assert red.n_states == 3
    np.testing.assert_allclose(red.frequency_response(f), lm.frequency_response(f),
                               rtol=1e-6, atol=1e-9)
    ss = lm.to_scipy()
    assert ss.dt == lm.dt
    u = np.sin(2 * np.pi * 3.0 * np.arange(500) * lm.dt)[:, None]
    _, y, _ = signal.dlsim(ss, u)
    np.testing.assert_allclose(y, lm.simulate(u), rtol=1e-12, atol=1e-15)


# -- the occupant ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def linear_models():
    cache: dict[str, LinearModel] = {}

    def get(contact_model: str) -> LinearModel:
        if contact_model not in cache:
            cache[contact_model] = linearize(contact_model)
        return cache[contact_model]

    return get


def test_occupant_model_has_the_contract_names_and_timing(linear_models):
    lm = linear_models("MB_shear")
    assert lm.inputs == INPUT_NAMES and lm.outputs == OUTPUT_NAMES and lm.dt == 1e-3
    assert lm.B.shape == (lm.n_states, 6) and lm.C.shape == (72, lm.n_states)
    assert not np.any(lm.D)  # no output at t_k depends on the input held from t_k
    # the seat base's rigid-body modes: eigenvalues at z = 1
    assert np.sum(np.abs(np.linalg.eigvals(lm.A) - 1) < 1e-6) >= 6
    np.testing.assert_allclose(lm.y_eq[OUTPUT_NAMES.index("seat.F_z")], -75 * 9.80665,
                               rtol=1e-3)


def test_small_input_gives_the_same_sequence_as_simulate(linear_models):
    """All six inputs at once (0.003 m/s2, rad/s2 rms), every output, sample for sample."""
    lm = linear_models("MB_shear")
    n = 2001
    t = np.arange(n) / 1000.0
    u = np.column_stack([random_noise(2.001, 1000.0, rms=0.003, seed=10 + k)[:n]
                         for k in range(6)])
    dy_sim = simulate(t, u, "MB_shear").outputs - simulate(t, 0 * u, "MB_shear").outputs
    dy_lin = lm.simulate(u)
    scale = np.abs(dy_sim).max(axis=0)
    assert np.all(scale > 0)
    err = np.abs(dy_lin - dy_sim).max(axis=0) / scale
    assert err.max() < 0.01, OUTPUT_NAMES[int(np.argmax(err))]
    # one sample off is clearly wrong, for the position and the acceleration outputs alike
    shifted = np.abs(dy_lin[1:] - dy_sim[:-1]).max(axis=0) / scale
    for name in ("head.d_z", "trunk.r_y", "head.a_z", "seat.F_z"):
        assert shifted[OUTPUT_NAMES.index(name)] > 0.01, name


def test_linearize_from_the_settled_state_cache_is_the_same_model(tmp_path, monkeypatch):
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", str(tmp_path))
    heavier = {"body.mass": 80.0}  # the default occupant's settled state ships instead
    settled = linearize("MB_shear", heavier, settled_cache=False)
    cold = linearize("MB_shear", heavier)  # settles and stores
    assert len(list(tmp_path.glob("*.state"))) == 1
    warm = linearize("MB_shear", heavier)  # loads
    for lm in (cold, warm):
        for key in ("A", "B", "C", "D", "y_eq"):
            assert np.array_equal(getattr(lm, key), getattr(settled, key)), key
    assert warm.state_names == settled.state_names


def test_fe_linear_model_does_not_depend_on_the_warm_start():
    """Newton accepts a warm start that passes its tolerance test after zero iterations, so a
    warm-started step is discontinuous in the state. The finite differences must not see
    it: with a looser tolerance (1e-8) every warm-started column would keep the operating
    point's constraint forces (the response then differs by 4e5 of its peak; at 1e-10 this
    hit MuJoCo 4.1's settled state of 2026-12-17: |z| up to 4.2)."""
    from seatmodel.linear import linearize_simulator
    from seatmodel.simulator import Simulator

    sim = Simulator({"contact_model": "FE"})
    ref = linearize_simulator(sim)
    tol = sim.model.opt.tolerance
    sim.model.opt.tolerance = 1e-8
    try:
        loose = linearize_simulator(sim)
    finally:
        sim.model.opt.tolerance = tol
    f = np.array([1.0, 3.0, 5.0, 8.0])
    h, h_ref = loose.frequency_response(f), ref.frequency_response(f)
    assert np.abs(h - h_ref).max() < 1e-4 * np.abs(h_ref).max()
    assert np.abs(np.linalg.eigvals(ref.A)).max() < 1 + 1e-5


def assert_agrees(lm, run, axis):
    outputs = [f"{s}.a_{axis}" for s in SEGMENTS]
    for a in h1_agreement(lm, run, outputs, f"seat.a_{axis}"):
        assert a.n_bins > 0.8 * a.n_band, a
        assert a.magnitude_error_pct < MAG_TOL_PCT, a
        assert a.phase_error_deg < PHASE_TOL_DEG, a


def test_mb_shear_vertical_agrees_with_the_random_estimate(linear_models, lab_runs):
    lm = linear_models("MB_shear")
    run = lab_runs("MB_shear", "z", rms=0.3, seed=0)
    assert_agrees(lm, run, "z")
    # the apparent mass too (seat force per seat acceleration)
    (a,) = h1_agreement(lm, run, ["seat.F_z"], "seat.a_z")
    assert a.magnitude_error_pct < MAG_TOL_PCT and a.phase_error_deg < PHASE_TOL_DEG, a


@pytest.mark.slow
@pytest.mark.parametrize("contact_model, axis, rms", [
    ("MB_shear", "x", 0.3), ("MB_shear", "x", 0.1), ("MB_shear", "y", 0.3), ("FE", "x", 0.3), ("FE", "z", 0.3),
    ("FE", "y", 0.1), ("FE", "y", 0.3),
    ("MB_friction", "x", 0.3),  # sticking friction at 0.3 m/s2 (slip starts near 1 m/s2)
])
def test_linear_agrees_with_the_random_estimate(linear_models, lab_runs, contact_model, axis,
                                                rms):
    assert_agrees(linear_models(contact_model), lab_runs(contact_model, axis, rms=rms, seed=0),
                  axis)


def test_reduced_in_line_model_keeps_the_rigid_body_modes(linear_models):
    lm = linear_models("MB_shear")
    inline = lm.select([f"{s}.a_{a}" for a in "xyz" for s in SEGMENTS], INPUT_NAMES[:3])
    f = np.linspace(0.5, 20.0, 200)
    full = inline.frequency_response(f)
    red = inline.reduced(40)
    assert 40 < red.n_states < inline.n_states
    assert np.any(np.abs(np.linalg.eigvals(red.A) - 1) < 1e-6)
    got = red.frequency_response(f)
    for j in range(3):  # in-line: pelvis, trunk, head in the excitation axis
        rows = slice(3 * j, 3 * j + 3)
        err = np.abs(got[:, rows, j] - full[:, rows, j]) / np.abs(full[:, rows, j])
        assert err.max() < 0.01, INPUT_NAMES[j]


# -- files and the command line -------------------------------------------------------------

def test_cli_linearize_writes_npz_and_mat(tmp_path, linear_models):
    assert main(["linearize", "--contact-model", "MB_shear", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "summary.md").read_text().startswith("# Linearised occupant: MB_shear")
    mat = loadmat(tmp_path / "linear_model.mat")
    ref = linear_models("MB_shear")
    for key in "ABCD":
        np.testing.assert_array_equal(mat[key], getattr(ref, key))
    assert float(mat["dt"].squeeze()) == ref.dt
    assert [str(s[0]) for s in mat["outputs"].reshape(-1)] == list(OUTPUT_NAMES)
    assert [str(s[0]) for s in mat["inputs"].reshape(-1)] == list(INPUT_NAMES)
    for path in (tmp_path / "linear_model.mat", tmp_path / "linear_model.npz"):
        back = load_linear_model(path)
        assert back.outputs == OUTPUT_NAMES and back.inputs == INPUT_NAMES
        f = np.array([1.0, 5.0])
        np.testing.assert_array_equal(back.transmissibility(f, "head.a_z", "seat.a_z"),
                                      ref.transmissibility(f, "head.a_z", "seat.a_z"))


def test_cli_transmissibility_linear_writes_the_random_methods_files(tmp_path, linear_models):
    assert main(["transmissibility", "--method", "linear", "--axis", "z",
                 "--out", str(tmp_path)]) == 0
    for name in ("transmissibility_z.csv", "transmissibility_z.png", "summary.md"):
        assert (tmp_path / name).stat().st_size > 0, name
    lines = (tmp_path / "transmissibility_z.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "frequency_hz" and "|head.a_z|" in header and "|trunk.alpha_y|" in header
    table = np.loadtxt(lines[1:], delimiter=",")
    # the random method's bins: 0.1 to 12 Hz every 0.05 Hz (20 s Welch segments)
    np.testing.assert_allclose(table[:, 0], np.arange(2, 241) * 0.05, atol=1e-9)
    want = np.abs(linear_models("MB_shear").transmissibility(table[:, 0], "head.a_z",
                                                              "seat.a_z"))
    np.testing.assert_allclose(table[:, header.index("|head.a_z|")], want, rtol=1e-5)
