"""Virtual indentation test of the FE foam backrest under the occupant's back.

One seat in all three contact models: the multibody backrest cushion of ``MB_friction`` and
``MB_shear`` gets the normal stiffness and damping that the ``FE`` foam block shows under the
same contact patch and load. The test:

- the foam block of the FE model (:class:`~seatmodel.seat.foam.FoamParams`, same frame, same
  contact softness) on a fixed backrest;
- a rigid indenter made of the occupant's back contact shapes (those the backrest supports
  at this posture and backrest height, fitted as in :func:`seatmodel.scene.seat_fit`), on
  three slide joints: along the backrest normal, lateral and up the backrest;
- no gravity; a normal force ``F`` pushes the indenter into the foam and the indenter comes
  to rest (the foam's own damping plus a slide damper that does no work at rest). Normal
  stiffness ``k_n = 2 dF / (delta(F0 + dF) - delta(F0 - dF))`` about the preload ``F0``, the
  static normal load of the back on the backrest; lateral and upward shear stiffness the
  same way with a tangential force ``+-dF_t`` at preload ``F0`` (friction 1.2 holds the
  indenter to the foam surface, so the foam shears; the soft friction contact creeps slowly
  under the tangential load, and the creep is extrapolated out of the displacement).

The foam is linear elastic (Saint Venant-Kirchhoff) and the indentation small, so every
stiffness is proportional to Young's modulus: the test returns stiffness per Pa.
:func:`backrest_cushion` turns it into the MB cushion's total normal stiffness (N/m) and,
as the foam's damping matrix is ``damping_s`` times its stiffness matrix (Kelvin-Voigt),
its damping ``damping_s * k`` (N.s/m).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..names import FOAM_FRAME, RESTRAINT_POINTS
from .foam import FoamParams, add_foam_backrest

#: Settling time (s) of each load step of the test.
LOAD_STEP_S = 1.5
#: Duration (s) of a tangential load step (see ``shear`` in :func:`indentation_test`).
SHEAR_STEP_S = 0.4
#: Relative load step for the stiffness about the preload (-).
LOAD_FRACTION = 0.2
#: Slide damping of the indenter (N.s/m): brings it to rest; no force once at rest.
INDENTER_DAMPING_N_S_PER_M = 3000.0
#: Tangential slide damping (N.s/m): near critical on the foam's shear stiffness, so that a
#: tangential step settles in a few tens of milliseconds, before creep builds up.
SHEAR_DAMPING_N_S_PER_M = 300.0
INDENTER_MASS_KG = 5.0


@dataclass(frozen=True)
class Indentation:
    """Result of one virtual indentation test (stiffnesses per Pa of Young's modulus).

    ``preload_n`` (N): normal load of the test; ``depth_m`` (m): indentation at the preload;
    ``k_normal``, ``k_lateral``, ``k_up`` (N/m per Pa): stiffness along the backrest normal,
    laterally and up the backrest, about the preload; ``young_modulus_pa`` (Pa): the modulus
    the test ran at; ``shapes``: the indenter's contact shapes.
    """

    preload_n: float
    depth_m: float
    k_normal: float
    k_lateral: float
    k_up: float
    young_modulus_pa: float
    shapes: tuple[str, ...]


def _fmt(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def indentation_scene(shapes, foam: FoamParams, *, timestep_s: float = 0.001) -> str:
    """MJCF of the test: the foam block in the backrest frame of :mod:`seatmodel.scene`
    and a rigid indenter of ``shapes`` (:class:`seatmodel.body.ContactShape`, seat axes).
    """
    from ..scene import CONTACT_SOLIMP, FOAM_SOLREF, _backrest_axes, _quat

    normal, up, r_back = _backrest_axes()
    root = ET.Element("mujoco", model="foam_indentation")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    opt = ET.SubElement(root, "option", timestep=f"{timestep_s:.9g}", gravity="0 0 0",
                        integrator="discrete", cone="elliptic", jacobian="dense",
                        tolerance="1e-10", iterations="50")
    ET.SubElement(opt, "flag", warmstart="enable")
    ET.SubElement(root, "size", memory="20M")
    world = ET.SubElement(root, "worldbody")
    frame = ET.SubElement(world, "body", name=FOAM_FRAME,
                          pos=_fmt(up * (foam.height_m / 2) - normal * foam.thickness_m),
                          quat=_fmt(_quat(r_back)))
    add_foam_backrest(frame, foam, contype=2, conaffinity=2, solref=FOAM_SOLREF)
    ind = ET.SubElement(world, "body", name="indenter", pos="0 0 0")
    for name, axis, damping in (("indent_n", normal, INDENTER_DAMPING_N_S_PER_M),
                                ("indent_y", (0.0, 1.0, 0.0), SHEAR_DAMPING_N_S_PER_M),
                                ("indent_u", up, SHEAR_DAMPING_N_S_PER_M)):
        ET.SubElement(ind, "joint", name=name, type="slide", axis=_fmt(axis),
                      damping=f"{damping:g}")
    ET.SubElement(ind, "inertial", pos="0 0 0", mass=f"{INDENTER_MASS_KG:g}",
                  diaginertia="0.1 0.1 0.1")
    for c in shapes:
        attrs = dict(name=c.name, contype="2", conaffinity="2", solimp=CONTACT_SOLIMP)
        if c.kind == "sphere" or c.p1 is None:
            ET.SubElement(ind, "geom", type="sphere", size=f"{c.radius:.6g}", pos=_fmt(c.p0),
                          **attrs)
        else:
            ET.SubElement(ind, "geom", type="capsule", size=f"{c.radius:.6g}",
                          fromto=_fmt(np.concatenate([c.p0, c.p1])), **attrs)
    return ET.tostring(root, encoding="unicode")


def back_shapes(posture: str, support: str):
    """The reference occupant's contact shapes that the backrest supports (seat axes)."""
    from ..anthropometry import Anthropometry
    from ..body import POSTURES, occupant_layout
    from ..control import REFERENCE_BODY
    from ..scene import _fit_occupant, seat_fit

    fit = seat_fit(posture, support)
    layout = occupant_layout(Anthropometry(*REFERENCE_BODY), POSTURES[posture])
    _fit_occupant(layout, fit)
    return [c for c in layout.contacts if c.name in fit.supported]


#: Largest indenter speed (m/s) at the end of a load step for the test to count as static.
REST_SPEED_M_S = 1e-4


def _rest(model, data, steps: int, thickness_m: float, dofs: list[int], qpos_n: int) -> None:
    import mujoco

    for _ in range(steps):
        mujoco.mj_step(model, data)
    speed = float(abs(data.qvel[dofs[0]]))  # tangential dofs creep (see shear)
    depth = float(-data.qpos[qpos_n])
    if not (np.all(np.isfinite(data.qpos)) and speed < REST_SPEED_M_S
            and 0.0 < depth < thickness_m):
        raise RuntimeError(f"the indentation test did not come to rest (speed {speed:.3g} m/s, "
                           f"depth {depth:.4g} m): the foam is unstable at this modulus, "
                           "damping and time step, or the load is out of range")


def indentation_test(posture: str, support: str, preload_n: float,
                     foam: FoamParams | None = None) -> Indentation:
    """Run the test for the reference occupant in ``posture`` on a ``support`` backrest
    at the normal ``preload_n`` (N)."""
    import mujoco

    if not (math.isfinite(preload_n) and preload_n > 0.0):
        raise ValueError(f"preload_n must be finite and > 0, got {preload_n!r}")
    foam = foam or FoamParams()
    shapes = back_shapes(posture, support)
    model = mujoco.MjModel.from_xml_string(indentation_scene(shapes, foam))
    data = mujoco.MjData(model)
    n_steps = int(round(LOAD_STEP_S / model.opt.timestep))
    joints = [model.joint(n) for n in ("indent_n", "indent_y", "indent_u")]
    jn, jy, ju = (int(j.dofadr[0]) for j in joints)
    qadr = [int(j.qposadr[0]) for j in joints]

    def load(normal_n: float, lateral_n: float = 0.0, up_n: float = 0.0) -> None:
        data.qfrc_applied[:] = 0.0
        data.qfrc_applied[jn] = -normal_n  # into the foam
        data.qfrc_applied[jy] = lateral_n
        data.qfrc_applied[ju] = up_n

    def settle(normal_n: float) -> np.ndarray:
        load(normal_n)
        _rest(model, data, n_steps, foam.thickness_m, [jn, jy, ju], qadr[0])
        return data.qpos[qadr].copy()

    def shear(k: int, force_n: float) -> float:
        """Elastic tangential displacement (m) of dof ``k`` under ``force_n``: the friction
        contact creeps at a nearly constant speed under a tangential load, so the
        displacement is extrapolated back to the load change from two later samples."""
        q0 = float(data.qpos[qadr[k]])
        load(preload_n, *((force_n, 0.0) if k == 1 else (0.0, force_n)))
        samples = []
        for steps in (n_shear // 2, n_shear - n_shear // 2):
            for _ in range(steps):
                mujoco.mj_step(model, data)
            samples.append(float(data.qpos[qadr[k]]) - q0)
        t1, t2 = (n_shear // 2) * model.opt.timestep, n_shear * model.opt.timestep
        creep = (samples[1] - samples[0]) / (t2 - t1)
        if not np.all(np.isfinite(data.qpos)):
            raise RuntimeError("the indentation test went unstable in shear")
        return samples[1] - creep * t2

    d_f = LOAD_FRACTION * preload_n
    at = settle(preload_n)
    lo, hi = settle(preload_n - d_f), settle(preload_n + d_f)
    k_n = 2.0 * d_f / float(lo[0] - hi[0])
    n_shear = int(round(SHEAR_STEP_S / model.opt.timestep))
    k_t = []
    for k in (1, 2):
        settle(preload_n)
        plus = shear(k, d_f)
        settle(preload_n)
        minus = shear(k, -d_f)
        k_t.append(2.0 * d_f / (plus - minus))
    k_y, k_u = k_t
    e = foam.young_modulus_pa
    return Indentation(preload_n, float(-at[0]), k_n / e, k_y / e, k_u / e, e,
                       tuple(c.name for c in shapes))


# --------------------------------------------------------------------------- the seat's table
#: Package data file holding the measured table (see :func:`measure_table`).
TABLE_FILE = "seat_indentation.json"
#: Pan restraint points and the share of the pan's load each carries (the cushion plates'
#: shares: both buttock plates on the pelvis point, one thigh plate on each thigh point).
PAN_SHEAR_SHARES = tuple(zip((point for point, part in RESTRAINT_POINTS if part == "pan"),
                             (0.225, 0.225, 0.55)))


def _key(posture: str, support: str) -> str:
    return f"{posture}/{support}"


def load_table() -> dict:
    """The measured indentation table shipped with the package (JSON dict)."""
    import json
    from importlib import resources

    return json.loads(resources.files("seatmodel").joinpath("data", TABLE_FILE).read_text())


def table_entry(posture: str, support: str, table: dict | None = None) -> dict:
    """The table's entry for ``posture`` and ``support``."""
    table = table or load_table()
    try:
        return table["entries"][_key(posture, support)]
    except KeyError:
        raise KeyError(f"no indentation entry for {posture} / {support} in {TABLE_FILE}; "
                       "run seatmodel.seat.indentation.measure_table") from None


def backrest_cushion(posture: str, support: str, young_modulus_pa: float,
                     damping_s: float | None = None, table: dict | None = None
                     ) -> tuple[float, float]:
    """MB backrest cushion (total normal stiffness N/m, damping N.s/m) equivalent to the FE
    foam of ``young_modulus_pa`` (Pa) under the occupant's back: ``k = k_normal * E`` and the
    foam's Kelvin-Voigt damping ``c = damping_s * k``."""
    beta = FoamParams().damping_s if damping_s is None else damping_s
    k = table_entry(posture, support, table)["k_normal_per_pa"] * young_modulus_pa
    return k, beta * k


def pan_shear(posture: str, support: str, cushion_pan: tuple[float, float],
              table: dict | None = None) -> dict[str, tuple[float, float]]:
    """Shear stiffness (N/m) and damping (N.s/m) of the pan cushion per pan axis (``x`` fore-
    aft, ``y`` lateral), totals over the pan: the pan's normal stiffness and damping times the
    foam's measured shear-to-normal stiffness ratio (up the backrest for ``x``, lateral for
    ``y``). The foam's damping is stiffness-proportional, so the ratio applies to both."""
    e = table_entry(posture, support, table)
    k, c = cushion_pan
    ratios = {"x": e["k_up_per_pa"] / e["k_normal_per_pa"],
              "y": e["k_lateral_per_pa"] / e["k_normal_per_pa"]}
    return {axis: (k * r, c * r) for axis, r in ratios.items()}


#: Normal load (N) of the first pass of :func:`measure_table`, before the FE occupant's own.
NOMINAL_PRELOAD_N = 100.0


def _entry(r: Indentation) -> dict:
    return {"preload_n": r.preload_n, "depth_m": r.depth_m, "k_normal_per_pa": r.k_normal,
            "k_lateral_per_pa": r.k_lateral, "k_up_per_pa": r.k_up,
            "young_modulus_pa": r.young_modulus_pa, "shapes": list(r.shapes)}


def _fe_backrest_load(posture: str, support: str) -> float:
    """Static normal load (N) of the settled default ``FE`` occupant on the backrest."""
    from ..scene import _backrest_axes
    from ..simulator import Simulator

    sim = Simulator({"contact_model": "FE", "posture": posture, "backrest_support": support})
    out = _outputs_by_name(sim)
    force = np.array([out[f"contact.backrest.F_{a}"] for a in "xyz"])
    return float(-force @ _backrest_axes()[0])


def measure_table(path, passes: int = 2, log=print) -> dict:
    """Measure the table and write it to ``path`` (the package's ``data/seat_indentation.json``).

    The FE occupant's pan shear comes from this table and its backrest load is the test's
    preload, so the table is a fixed point: a first pass at :data:`NOMINAL_PRELOAD_N`, then
    ``passes`` passes at the backrest load of the FE occupant built with the previous pass.
    Each pass is written to ``path`` (the builder reads it from there); the log gives the
    largest relative change of a stiffness per pass.
    """
    import json
    from pathlib import Path

    from ..config import BACKREST_SUPPORTS, POSTURES
    from ..control import model_tuning

    path = Path(path)
    configs = [(p, s) for p in POSTURES for s in BACKREST_SUPPORTS]
    previous: dict | None = None
    for k in range(passes + 1):
        entries = {}
        for posture, support in configs:
            foam = FoamParams(young_modulus_pa=model_tuning(posture, "FE",
                                                            support).foam_young_modulus_pa)
            load = NOMINAL_PRELOAD_N if k == 0 else _fe_backrest_load(posture, support)
            entries[_key(posture, support)] = _entry(indentation_test(posture, support, load,
                                                                      foam))
        if previous is not None:
            change = max(abs(entries[n][q] / previous[n][q] - 1.0) for n in entries
                         for q in ("k_normal_per_pa", "k_lateral_per_pa", "k_up_per_pa"))
            log(f"indentation pass {k}: largest relative change of a stiffness {change:.2e}")
        previous = entries
        table = {"about": "virtual indentation of the FE foam backrest under the reference "
                          "occupant's back at the FE occupant's static backrest load "
                          "(seatmodel.seat.indentation.measure_table)",
                 "passes": k, "foam": {"poisson_ratio": foam.poisson_ratio,
                                       "damping_s": foam.damping_s},
                 "entries": entries}
        path.write_text(json.dumps(table, indent=1) + "\n")
    return table


def _outputs_by_name(sim) -> dict[str, float]:
    from ..interface import OUTPUT_NAMES

    return dict(zip(OUTPUT_NAMES, sim.outputs()))


if __name__ == "__main__":  # python -m seatmodel.seat.indentation: regenerate the table
    from importlib import resources

    measure_table(resources.files("seatmodel").joinpath("data", TABLE_FILE))
