"""Physics checks of the FE foam backrest flex (seatmodel.seat.foam) in a standalone scene.

Scene: foam block on a fixed base, a rigid 30 kg ellipsoid "back" (semi-axes
0.18 x 0.15 x 0.10 m) pressed on it by gravity, slide joints only (no rotation).
Default parameters: trilinear dof, cellcount (2, 2, 1), discrete integrator, 1 ms.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from seatmodel.seat.foam import (
    FoamParams,
    add_foam_backrest,
    build_foam_check_scene,
    foam_option_requirements,
)

G = 9.81  # MuJoCo's default gravity magnitude (m/s2)
BACK_MASS = 30.0
SEMI = (0.18, 0.15, 0.10)


def _model(params: FoamParams, **kw) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = mujoco.MjModel.from_xml_string(build_foam_check_scene(params, **kw))
    return m, mujoco.MjData(m)


def _back_contact_force(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """Total contact force on the back geom (N), in the base frame."""
    gid = m.geom("back_geom").id
    total = np.zeros(3)
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if gid not in (c.geom[0], c.geom[1]):
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        world = c.frame.reshape(3, 3).T @ f6[:3]
        # the contact force acts on geom[1] along +normal (normal points from geom[0] to geom[1])
        total += world if c.geom[1] == gid else -world
    rot = d.xmat[m.body("base").id].reshape(3, 3)
    return rot.T @ total


def _qpos(m, d, joint: str) -> float:
    return float(d.qpos[m.joint(joint).qposadr[0]])


@pytest.fixture(scope="module")
def settled_10s():
    """Default foam, horizontal face, 10 s at dt = 1 ms: (model, data, max |qvel| over the last s)."""
    m, d = _model(FoamParams())
    n = int(round(10.0 / m.opt.timestep))
    vmax_late = 0.0
    finite = True
    for i in range(n):
        mujoco.mj_step(m, d)
        if i % 100 == 0 and not np.isfinite(d.qpos).all():
            finite = False
            break
        if i >= n - 1000:
            vmax_late = max(vmax_late, float(np.abs(d.qvel).max()))
    return m, d, vmax_late, finite


# ---------------------------------------------------------------- parameters / builder

def test_defaults_and_element_count():
    p = FoamParams()
    assert p.friction == 1.2
    assert 45.0 <= p.density_kg_m3 <= 70.0
    m, _ = _model(p)
    # (5) 1300-1700 tetrahedra, and the model has what FoamParams predicts
    assert 1300 <= m.nflexelem <= 1700
    assert m.nflexelem == p.n_elements
    assert m.flex_dim[0] == 3
    # flexcomp mass = density x volume (0.99 kg by default), over all points
    assert math.isclose(p.mass_kg, 55.0 * 0.08 * 0.45 * 0.5)


@pytest.mark.parametrize("field, value", [
    ("density_kg_m3", 0.0), ("young_modulus_pa", -1.0), ("poisson_ratio", 0.5),
    ("damping_s", 0.0), ("friction", -0.1), ("thickness_m", float("nan")),
    ("dof", "radial"), ("cellcount", (0, 1, 1)), ("n_elements_target", 3),
])
def test_params_reject_bad_values(field, value):
    with pytest.raises(ValueError, match=field):
        FoamParams(**{field: value})


def test_add_foam_backrest_rejects_non_body():
    with pytest.raises(ValueError, match="body"):
        add_foam_backrest(ET.Element("worldbody"), FoamParams())


@pytest.mark.parametrize("dof, cellcount, free_nodes", [
    ("trilinear", (2, 2, 1), 9),    # 3 x 3 x 2 nodes, rear 3 x 3 pinned
    ("quadratic", (1, 1, 1), 18),   # 3 x 3 x 3 nodes, rear 3 x 3 pinned
])
def test_rear_face_pinned(dof, cellcount, free_nodes):
    p = FoamParams(dof=dof, cellcount=cellcount)
    m, _ = _model(p)
    assert m.nv == 3 * free_nodes + 3  # + the back's 3 slide joints


def test_implicitfast_is_refused_and_requirements_say_discrete():
    req = foam_option_requirements(FoamParams())
    assert req["option"]["integrator"] == "discrete"
    # mujoco 4.0.1 refuses the model when it is compiled
    with pytest.raises(ValueError, match="discrete"):
        _model(FoamParams(), integrator="implicitfast")


# ---------------------------------------------------------------- (1) stability, (2) statics

def test_stable_and_finite_for_10s(settled_10s):
    m, d, vmax_late, finite = settled_10s
    assert finite and np.isfinite(d.qvel).all()
    # at rest: no joint moves faster than 1 mm/s during the last second
    assert vmax_late < 1e-3


def test_static_equilibrium_force_and_indentation(settled_10s):
    m, d, _, _ = settled_10s
    weight = BACK_MASS * G
    f = _back_contact_force(m, d)
    # contact force on the back balances its weight within 1 %; negligible tangential force
    assert f[2] == pytest.approx(weight, rel=0.01)
    assert np.hypot(f[0], f[1]) < 0.01 * weight
    indent = -_qpos(m, d, "back_z")  # back displacement into the foam (m)

    p = FoamParams()
    e, h = p.young_modulus_pa, p.thickness_m
    # Continuum estimate: Winkler layer (contact patch ~0.2 m wide > 0.08 m thick),
    # paraboloid tip radii R1 = a^2/c, R2 = b^2/c:  F = (E/h) pi sqrt(R1 R2) delta^2.
    r1, r2 = SEMI[0] ** 2 / SEMI[2], SEMI[1] ** 2 / SEMI[2]
    winkler = math.sqrt(weight * h / (math.pi * e * math.sqrt(r1 * r2)))  # 16.6 mm
    assert 0.5 * winkler <= indent <= 2.0 * winkler
    # Discretisation-specific estimate: with cellcount (2, 2, 1) the front face can
    # only take a bilinear "hat" around the middle node; Winkler stiffness of the hat
    # k = (E/h) * (2/3 Lx)(2/3 Ly), Lx, Ly the half sizes: 9.4 mm. It ignores Poisson
    # coupling and the contact's own compliance, hence 25 %.
    k_hat = e / h * (2.0 / 3.0 * 0.5 * p.height_m) * (2.0 / 3.0 * 0.5 * p.width_m)
    assert indent == pytest.approx(weight / k_hat, rel=0.25)


# ---------------------------------------------------------------- (3) hysteresis

def _loss_per_cycle(params: FoamParams, freq_hz: float = 2.0, amp_n: float = 100.0) -> float:
    """Loss per cycle / max stored energy of the foam under a sinusoidal force on the back.

    The back is settled 1 s, then pushed with ``amp_n * sin(w t)`` along -z for 4
    cycles; on the last cycle the contact force F and the back displacement x are
    fitted with first harmonics, giving k' (in phase) and k'' (quadrature):
    loss = 2 pi k'' / k' (energy lost per cycle pi k'' X^2 over max stored 1/2 k' X^2).
    The fit is used because the loop integral of the raw contact force is noisy
    (contacts appear and vanish on the flex surface).
    """
    m, d = _model(params)
    dt = m.opt.timestep
    dof = m.joint("back_z").dofadr[0]
    for _ in range(int(round(1.0 / dt))):
        mujoco.mj_step(m, d)
    w = 2.0 * math.pi * freq_hz
    n_cycle = int(round(1.0 / freq_hz / dt))
    t0 = d.time
    ts, fs, xs = [], [], []
    for i in range(4 * n_cycle):
        d.qfrc_applied[dof] = -amp_n * math.sin(w * (d.time - t0))
        mujoco.mj_step(m, d)
        if i >= 3 * n_cycle:
            ts.append(d.time - t0)
            fs.append(_back_contact_force(m, d)[2])
            xs.append(-_qpos(m, d, "back_z"))
    t = np.array(ts)
    basis = np.column_stack([np.ones_like(t), np.sin(w * t), np.cos(w * t)])
    cx = np.linalg.lstsq(basis, np.array(xs), rcond=None)[0]
    cf = np.linalg.lstsq(basis, np.array(fs), rcond=None)[0]
    zx, zf = complex(cx[1], cx[2]), complex(cf[1], cf[2])
    k = zf / zx  # x(t) = Im(zx exp(i w t)) with zx = s + i c, so k = k' + i k''
    return 2.0 * math.pi * k.imag / k.real


@pytest.fixture(scope="module")
def losses():
    # friction 0 here: with friction the back can stick-slip laterally and add
    # frictional loss to the normal loop
    p = FoamParams(friction=0.0)
    return _loss_per_cycle(p), _loss_per_cycle(dataclasses.replace(p, damping_s=p.damping_s / 10.0))


def test_hysteresis_follows_kelvin_voigt_damping(losses):
    loss, loss_small = losses
    p = FoamParams()
    # The foam's own contribution: the Rayleigh term adds 2 pi (w beta) per cycle,
    # i.e. 0.9 * 2 pi eta between beta and beta / 10. 35 % tolerance: part of the
    # back's displacement is the contact's own compliance (in series with the foam),
    # which lowers the loop's loss: measured 1.81 against 1.92 (-6 %; -14 % at 2.5 ms).
    expected = p.loss_per_cycle(2.0) - dataclasses.replace(p, damping_s=p.damping_s / 10).loss_per_cycle(2.0)
    assert loss - loss_small == pytest.approx(expected, rel=0.35)


def test_default_loss_is_the_confirmed_loss_tangent(losses):
    # The default beta matches the CONFIRMED (secondary) loss tangent 0.17 of viscoelastic
    # foam at 1 Hz, the frequency it is tabulated at (FOAM_DAMPING_S). It replaced the
    # 2.5 ms chosen for the UNVERIFIED-RECALL 15-30 % hysteresis band. The check scene's
    # loop at 2 Hz follows the Kelvin-Voigt loss within the contact's series compliance.
    loss, _ = losses
    p = FoamParams()
    assert p.loss_factor(1.0) == pytest.approx(0.17, rel=1e-12)
    assert loss == pytest.approx(p.loss_per_cycle(2.0), rel=0.35)  # measured 1.98, KV 2.14


# ---------------------------------------------------------------- (4) friction

def _tangential_travel(friction: float, seconds: float = 3.0) -> tuple[float, float, float]:
    """Foam face inclined 20 deg: (travel along the slope (m), its speed at the end (m/s), normal force (N))."""
    p = FoamParams(friction=friction)
    m, d = _model(p, incline_rad=math.radians(20.0))
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, d)
    f = _back_contact_force(m, d)
    speed = math.hypot(d.qvel[m.joint("back_x").dofadr[0]], d.qvel[m.joint("back_y").dofadr[0]])
    return math.hypot(_qpos(m, d, "back_x"), _qpos(m, d, "back_y")), speed, f[2]


def test_friction_holds_the_back_on_20deg_incline():
    # tangential gravity W sin 20 = 0.36 W < 1.2 W cos 20: no sliding, only foam shear.
    travel, speed, normal = _tangential_travel(1.2)
    assert normal == pytest.approx(BACK_MASS * G * math.cos(math.radians(20.0)), rel=0.02)
    # Measured: ~15 mm in the first 0.5 s (foam shear of the hat + a little soft-friction
    # slip), then it stops. Hat shear estimate (G/h)(4/9 Lx Ly) = 18 kN/m -> 5.6 mm
    # for W sin 20 = 100 N. Soft friction still creeps (measured 1.5-2.6 mm/s).
    # "Did not slide": < 30 mm after 3 s and < 5 mm/s at the end, where frictionless
    # it would be at 1.3 m/s after 0.4 s and 15 m away after 3 s.
    assert travel < 0.03
    assert speed < 0.005


def test_zero_friction_lets_the_back_slide():
    # frictionless: a = g sin 20 = 3.4 m/s2 down the slope: leaves the foam within 0.5 s
    travel, speed, _ = _tangential_travel(0.0, seconds=0.4)
    assert travel > 0.1
    assert speed > 1.0
