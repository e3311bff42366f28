"""Where MB_shear misses FE, measured (docs/one_seat.md, "Why erect / middle and slouched /
high miss"): python scripts/mb_shear_misses.py [--time].

Every figure of that section comes from here. Linear models (seatmodel.linearize) of FE and
MB_shear, and of MB_shear with a probe: the terms of the foam's patch-test matrix that the MB
backrest and the back restraints do not represent, added as a spring-damper between each
patch shape and the backrest (a MuJoCo passive-force callback; the probe is a measuring tool,
not a model: its forces bypass the plates' contacts and are not counted in seat.F).
``--time`` adds the time-domain checks (60 s random runs, seatmodel.reduction.fidelity).
The erect / middle figures of docs/one_seat.md were measured before the plates slid in-plane
(2026-12-18): since then the MB backrest carries the terms this probe adds, and a rerun
measures what is left.
"""

from __future__ import annotations

import argparse
import contextlib

import mujoco
import numpy as np

import seatmodel
import seatmodel.scene as scene
from seatmodel.control import model_tuning
from seatmodel.linear import linearize_simulator
from seatmodel.seat.backrest import backrest_plates
from seatmodel.seat.foam import FoamParams
from seatmodel.seat.indentation import contact_patch, fitted_layout, patch_test
from seatmodel.seat.restraints import back_shares, default_values, parameter_name, physical_values
from seatmodel.parametric import _cached as _parametric_programs
from seatmodel.simulator import Simulator

LAT = np.array([0.0, 1.0, 0.0])
BAND = np.arange(0.5, 8.0001, 0.05)
OUTPUTS = {"x": ("pelvis.a_x", "trunk.a_x", "head.a_x", "pelvis.alpha_y", "trunk.alpha_y",
                 "head.alpha_y"),
           "y": ("pelvis.a_y", "trunk.a_y", "head.a_y", "pelvis.alpha_x", "trunk.alpha_x",
                 "head.alpha_x"),
           "z": ("pelvis.a_z", "trunk.a_z", "head.a_z")}


@contextlib.contextmanager
def solver_options(contact_model: str, **options):
    """``contact_model``'s MJCF built with these solver options changed (e.g.
    noslip_iterations="0") while inside: the scene's options patched and the parameter
    programs the model files come from rebuilt (their per-process cache emptied on the way in
    and out), so that Simulator and simulate compile the changed text; its settled state is
    then settled by the core (the shipped one belongs to another text)."""
    original = scene._solver_options
    scene._solver_options = lambda cm: ({**original(cm), **options} if cm == contact_model
                                        else original(cm))
    _parametric_programs.cache_clear()
    try:
        yield
    finally:
        scene._solver_options = original
        _parametric_programs.cache_clear()


def run_in_python(sim, t, acc):
    """Outputs of ``sim``'s model stepped by the mujoco package (not the core), with the C
    core's timing (per physics step mj_step2, the sensors as the step's acceleration rows,
    then mj_step1; one physics step per sample): for a probe set as a mujoco-package
    callback, which the core's steps would not see."""
    m, d = sim.model, sim.data
    if not np.isclose(t[1] - t[0], m.opt.timestep):
        raise ValueError("one physics step per sample")
    posvel, accs = [d.sensordata.copy()], [d.sensordata.copy()]
    for k in range(1, t.size):
        d.ctrl[:6] = acc[k - 1] + sim._bias
        mujoco.mj_step2(m, d)
        accs.append(d.sensordata.copy())
        mujoco.mj_step1(m, d)
        posvel.append(d.sensordata.copy())
    return sim.outmap.outputs(np.array(posvel), np.array(accs))


def matrices(posture: str, support: str):
    """The patch test of the foam and of the MB backrest (plates) under the FE patch, and the
    back restraints' stiffness and damping in the patch test's coordinates (per shape:
    normal, lateral, up, roll, tilt, torsion about the capsule's centre)."""
    e = model_tuning(posture, "FE", support).foam_young_modulus_pa
    patch = contact_patch(posture, support)
    fe = patch_test(patch, FoamParams(height_m=scene.BACKREST_HEIGHT_M[support],
                                      young_modulus_pa=e))
    mb = patch_test(patch, plates=backrest_plates(posture, support, e,
                                                  fitted_layout(posture, support)))
    tuning = model_tuning(posture, "MB_shear", support)
    values, shares = default_values(posture, support, tuning), back_shares(posture, support,
                                                                           tuning)
    n6 = 6 * len(patch)
    kr, cr = np.zeros((n6, n6)), np.zeros((n6, n6))
    for i, p in enumerate(patch):
        arm = -p.normal * p.radius_m  # the restraint acts at the body point
        for ax, a in (("y", LAT), ("z", p.up), ("torsion", None)):
            if a is None:
                j = np.array([0, 0, 0, 0, 0, 1.0])
            else:
                ra = np.cross(arm, a)
                j = np.array([a @ p.normal, a @ LAT, a @ p.up, ra @ LAT, ra @ p.up, ra @ p.normal])
            s = slice(6 * i, 6 * i + 6)
            kr[s, s] += values[parameter_name("back", "stiffness", ax)] * shares[p.name][ax][0] \
                * np.outer(j, j)
            cr[s, s] += values[parameter_name("back", "damping", ax)] * shares[p.name][ax][1] \
                * np.outer(j, j)
    return patch, fe, mb, kr, cr


class PatchSprings:
    """Passive callback: force -(K d + C v) on each patch shape about its capsule centre, d
    and v its displacement and velocity relative to the backrest since ``sim``'s state."""

    def __init__(self, sim, patch, k, c):
        m, d = sim.model, sim.data
        self.k, self.c, self.nbody = k, c, m.nbody
        self.back = m.body("backrest").id
        self.geoms = [m.geom(p.name).id for p in patch]
        self.bodies = [int(m.geom_bodyid[g]) for g in self.geoms]
        rs = d.xmat[self.back].reshape(3, 3)
        self.c0 = [rs.T @ (d.geom_xpos[g] - d.xpos[self.back]) for g in self.geoms]
        self.r0 = [rs.T @ d.geom_xmat[g].reshape(3, 3) for g in self.geoms]
        self.frames = [np.array([p.normal, LAT, p.up]) for p in patch]

    def __call__(self, m, d):
        if m.nbody != self.nbody:
            return
        rs, xs = d.xmat[self.back].reshape(3, 3), d.xpos[self.back]
        vs, vg = np.zeros(6), np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, self.back, vs, 0)
        dis, vel = [], []
        for g, c0, r0, e in zip(self.geoms, self.c0, self.r0, self.frames):
            x = d.geom_xpos[g]
            dr = (rs.T @ d.geom_xmat[g].reshape(3, 3)) @ r0.T
            w = 0.5 * np.array([dr[2, 1] - dr[1, 2], dr[0, 2] - dr[2, 0], dr[1, 0] - dr[0, 1]])
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_GEOM, g, vg, 0)
            rot = e[[1, 2, 0]]  # roll about lateral, tilt about up, torsion about normal
            dis += [*(e @ (rs.T @ (x - xs) - c0)), *(rot @ w)]
            vel += [*(e @ (rs.T @ (vg[3:] - vs[3:] - np.cross(vs[:3], x - xs)))),
                    *(rot @ (rs.T @ (vg[:3] - vs[:3])))]
        f = -(self.k @ np.array(dis) + self.c @ np.array(vel))
        for i, (g, b, e) in enumerate(zip(self.geoms, self.bodies, self.frames)):
            force = rs @ (e.T @ f[6 * i:6 * i + 3])
            torque = rs @ (e[[1, 2, 0]].T @ f[6 * i + 3:6 * i + 6])
            x = d.geom_xpos[g].copy()
            mujoco.mj_applyFT(m, d, force, torque, x, b, d.qfrc_passive)
            mujoco.mj_applyFT(m, d, -force, -torque, x, self.back, d.qfrc_passive)


def probed(posture, support, patch, k, c):
    """MB_shear's linear model with the probe: the mujoco package's finite differences on the
    settled state (the callback is the package's: no core call while it is set)."""
    from seatmodel.interface import INPUT_NAMES, OUTPUT_NAMES
    from seatmodel.linear import linearize_mujoco, output_map_jacobians

    sim = Simulator({"posture": posture, "backrest_support": support}, contact_model="MB_shear")
    sim.reset()
    m, d = sim.model, sim.data
    outs = output_map_jacobians(sim.outmap, d.sensordata.copy(), OUTPUT_NAMES)
    mujoco.set_mjcb_passive(PatchSprings(sim, patch, k, c))
    try:
        return linearize_mujoco(m, d, list(range(6)), outs, input_names=INPUT_NAMES)
    finally:
        mujoco.set_mjcb_passive(None)


def with_options(posture, support, noslip_after_settling: int | None = None, **options):
    """MB_shear's linear model with solver options changed (e.g. noslip_iterations="0") for
    settling and stepping; ``noslip_after_settling``: the noslip iterations of the steps
    linearised (the settled state stays the one settled with ``options``)."""
    with solver_options("MB_shear", **options):
        sim = Simulator({"posture": posture, "backrest_support": support},
                        contact_model="MB_shear", settled_cache=False)
    if noslip_after_settling is not None:
        sim.model.opt.noslip_iterations = noslip_after_settling
    return linearize_simulator(sim)


def shipped_settling(posture, support, noslip_iterations: int):
    """MB_shear settled as shipped, linearised with ``noslip_iterations``."""
    sim = Simulator({"posture": posture, "backrest_support": support}, contact_model="MB_shear")
    sim.model.opt.noslip_iterations = noslip_iterations
    return linearize_simulator(sim)


def band_errors(ref, model) -> dict[str, float]:
    """Mean relative |H| difference (%) over 0.5-8 Hz, every bin, linear model against
    linear model."""
    out = {}
    for axis, names in OUTPUTS.items():
        for n in names:
            h0 = np.abs(ref.transmissibility(BAND, n, f"seat.a_{axis}"))
            h1 = np.abs(model.transmissibility(BAND, n, f"seat.a_{axis}"))
            out[f"{axis}:{n}"] = 100 * float(np.mean(np.abs(h1 / h0 - 1)))
    return out


def table(ref, models: dict) -> None:
    errs = {name: band_errors(ref, lm) for name, lm in models.items()}
    print("| output | " + " | ".join(errs) + " |")
    for key in next(iter(errs.values())):
        print(f"| {key} | " + " | ".join(f"{e[key]:.1f}" for e in errs.values()) + " |")


def foot_contacts(posture, support, contact_model, settled_cache=True) -> dict[str, list]:
    """Per foot at t = 0: its pitch (deg, the heel-toe capsule's slope), and per floor
    contact its normal load and fore-aft friction (N, world x)."""
    sim = Simulator({"posture": posture, "backrest_support": support},
                    contact_model=contact_model, settled_cache=settled_cache)
    sim.reset()
    m, d, f6, out = sim.model, sim.data, np.zeros(6), {}
    for i in range(d.ncon):
        c = d.contact[i]
        names = [m.geom(int(g)).name for g in c.geom if g >= 0]
        if "floor" in names:
            foot = names[0] if names[1] == "floor" else names[1]
            mujoco.mj_contactForce(m, d, i, f6)
            world = c.frame.reshape(3, 3).T @ f6[:3]
            if foot not in out:
                axis = d.geom_xmat[m.geom(foot).id].reshape(3, 3)[:, 2]
                out[foot] = [round(float(np.degrees(np.arcsin(abs(axis[2])))), 3)]
            out[foot].append((round(float(f6[0]), 1), round(float(abs(world[0])), 1)))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--time", action="store_true", help="also the 60 s time-domain checks")
    ap.add_argument("--noslip-table", action="store_true",
                    help="also the fidelity table of MB_shear without noslip (every case)")
    args = ap.parse_args(argv)
    np.set_printoptions(precision=1, suppress=True, linewidth=200)

    # erect / middle: the foam's coupling of the lumbar back and the mid back
    posture, support = "erect", "middle"
    patch, fe_test, mb_test, kr, cr = matrices(posture, support)
    k_miss = fe_test.stiffness - mb_test.stiffness - kr
    c_miss = fe_test.damping - mb_test.damping - cr
    print("erect / middle, shapes", [p.name for p in patch])
    print("foam (patch test) stiffness, kN/m, kN/rad, kN.m/rad\n", fe_test.stiffness / 1e3)
    print("not represented by the MB backrest and the back restraints\n", k_miss / 1e3)
    idx = np.arange(k_miss.shape[0])
    same = (idx[:, None] // 6) == (idx[None, :] // 6)
    diag = np.eye(idx.size, dtype=bool)
    masks = {"all": np.ones_like(diag), "between shapes": ~same,
             "within a shape": same & ~diag, "diagonal": diag}
    fe = seatmodel.linearize("FE", {"posture": posture, "backrest_support": support})
    models = {"MB_shear": seatmodel.linearize("MB_shear", {"posture": posture,
                                                           "backrest_support": support})}
    for name, mask in masks.items():
        models[f"+ {name}"] = probed(posture, support, patch, np.where(mask, k_miss, 0),
                                     np.where(mask, c_miss, 0))
    table(fe, models)
    f8 = np.array([7.0, 7.5, 8.0])
    for name, lm in [("FE", fe), *models.items()]:
        h = np.abs(lm.transmissibility(f8, "head.a_x", "seat.a_x"))
        print(f"head.a_x |H| at 7, 7.5, 8 Hz, {name}:", ", ".join(f"{v:.3f}" for v in h))

    # slouched / high: the back is not the lever; the feet are
    posture, support = "slouched", "high"
    patch, fe_test, mb_test, kr, cr = matrices(posture, support)
    fe = seatmodel.linearize("FE", {"posture": posture, "backrest_support": support})
    seat_values = physical_values(posture, support, model_tuning(posture, "MB_shear", support))
    params = {"posture": posture, "backrest_support": support}
    models = {"MB_shear": seatmodel.linearize("MB_shear", params),
              "+ all": probed(posture, support, patch, fe_test.stiffness - mb_test.stiffness - kr,
                              fe_test.damping - mb_test.damping - cr),
              "restraints at seat values": seatmodel.linearize("MB_shear",
                                                               {**params, **seat_values}),
              "noslip_iterations 0": with_options(posture, support, noslip_iterations="0"),
              "settled as shipped, stepped without noslip": shipped_settling(posture, support, 0),
              "settled without noslip, stepped with it": with_options(
                  posture, support, noslip_after_settling=4, noslip_iterations="0")}
    print("\nslouched / high")
    table(fe, models)
    for cm in ("FE", "MB_shear"):
        for cfg in (("slouched", "high"), ("erect", "high"), ("slouched", "middle")):
            print("feet (slope deg, per contact: load N, fore-aft friction N)", cm, *cfg,
                  foot_contacts(*cfg, cm))
    with solver_options("MB_shear", noslip_iterations="0"):
        print("feet, MB_shear settled without noslip, slouched high",
              foot_contacts(posture, support, "MB_shear", settled_cache=False))

    for cfg in (("erect", "high"), ("slouched", "high"), ("slouched", "middle"),
                ("erect", "low")):
        print("static fore-aft forces at t = 0 (N)", *cfg, static_forces(*cfg))
    if args.time:
        time_checks()
    if args.noslip_table:
        from seatmodel.reduction import fidelity_report

        with solver_options("MB_shear", noslip_iterations="0"):
            print(fidelity_report())


def static_forces(posture, support) -> dict[str, tuple[float, float]]:
    """contact.<part>.F_x at t = 0, FE and MB_shear (N)."""
    from seatmodel.interface import OUTPUT_NAMES

    out = {}
    for cm in ("FE", "MB_shear"):
        sim = Simulator({"posture": posture, "backrest_support": support}, contact_model=cm)
        sim.reset()
        y = sim.outputs()
        for part in ("pan", "backrest", "floor"):
            out.setdefault(part, []).append(round(float(y[OUTPUT_NAMES.index(
                f"contact.{part}.F_x")]), 1))
    return {k: tuple(v) for k, v in out.items()}


def time_checks() -> None:
    """60 s random runs in x, y, z (seatmodel.reduction.fidelity against FE): erect / middle
    with the between-shape terms (the probe stepped in Python), slouched / high with
    MB_shear's noslip_iterations 0."""
    from seatmodel.reduction import REFERENCE_DURATION_S, REFERENCE_RMS, fidelity, lab_runs
    from seatmodel.simulator import Result
    from seatmodel.studies import LAB_FS_HZ, LabRun

    def report(label, result):
        print(label, {k: round(100 * v, 1) for k, v in result["errors"].items()},
              {k: tuple(round(x, 2) for x in v) for k, v in result["vertical"].items()})

    posture, support = "erect", "middle"
    patch, fe_test, mb_test, kr, cr = matrices(posture, support)
    idx = np.arange(6 * len(patch))
    between = (idx[:, None] // 6) != (idx[None, :] // 6)
    k = np.where(between, fe_test.stiffness - mb_test.stiffness - kr, 0)
    c = np.where(between, fe_test.damping - mb_test.damping - cr, 0)
    runs = {}
    for axis in "xyz":
        t, acc = LabRun("MB_shear", axis, REFERENCE_DURATION_S - 1.0 / LAB_FS_HZ,
                        REFERENCE_RMS, 0).record()
        sim = Simulator({"posture": posture, "backrest_support": support},
                        contact_model="MB_shear")
        sim.reset()
        mujoco.set_mjcb_passive(PatchSprings(sim, patch, k, c))
        try:
            y = run_in_python(sim, t, acc)
        finally:
            mujoco.set_mjcb_passive(None)
        runs[axis] = Result(t.copy(), acc.copy(), y, sim.config)
    report("erect / middle, MB_shear + between-shape terms:",
           fidelity(lab_runs("FE", posture, support), runs))

    posture, support = "slouched", "high"
    fe_runs = lab_runs("FE", posture, support)
    with solver_options("MB_shear", noslip_iterations="0"):
        result = fidelity(fe_runs, lab_runs("MB_shear", posture, support))
    report("slouched / high, MB_shear with noslip_iterations 0:", result)

if __name__ == "__main__":
    main()
