"""Virtual tests of the FE foam backrest under the FE occupant's own back: the MB backrest.

One seat in all three contact models: the multibody backrest of ``MB_friction`` and
``MB_shear`` is the ``FE`` foam as these tests measure it, under the contact patch and the
load of the settled ``FE`` occupant (nothing here is fitted to a response).

1. **Contact patch** (:func:`contact_patch`). The default ``FE`` occupant of a posture and
   backrest height is settled; every back contact shape touching the foam is one patch
   shape: its normal load (N), its contact point and contact normal (load-weighted over its
   contacts, seat frame; the normal in the sagittal plane), and the body point under it
   (where the shape's surface meets the contact normal). The patch is where the FE occupant
   actually rests: on the high backrest only the upper back touches; on the middle and low
   ones a shape may rest on the block's top edge, whose normal points up more than the
   backrest face's.
2. **Patch test** (:func:`patch_test`). The foam block of the ``FE`` scene (material, mesh,
   height, pinning, contact softness, friction 1.2) and each patch shape as a rigid indenter
   at its ``FE`` pose, with six joints in its contact frame: along the contact normal it is
   pushed into the foam with its ``FE`` load on a weak spring (force control); in the other
   five directions stiff springs hold it (displacement control). After the indenters come to
   rest, one physics step is linearised (``mujoco.mjd_transitionFD``) and the dynamic
   stiffness matrix at :data:`TEST_FREQUENCY_HZ` follows from the linear model with the rig's
   springs and inertia taken out: per shape the real part is the stiffness, the imaginary
   part over the angular frequency the damping, along the normal ("normal"), tilt about the
   contact plane's up axis ("tilt", the rotation about the vertical), up the contact plane
   ("up"), lateral ("lateral") and about the normal ("torsion"); between two shapes the
   coupling of their normal directions. The same rig measures the MB backrest built from the
   table (``backrest="plates"``), so the two can be compared (tests).
3. **FE's static in-plane forces** at the restraint points: the pan shear restraints' forces
   and lengths, and per patch shape the foam's in-plane force on it and the settled shift of
   its body point: ``MB_shear``'s restraints carry the same static forces at the ``FE``
   occupant's pose, so that both occupants sit on the seat with the same load paths; and
   the floor's in-plane force on each foot (:func:`floor_static`), which ``MB_shear``'s
   settling puts on its feet, so that the floor's share of that load path is ``FE``'s too.

The foam is linear elastic (Saint Venant-Kirchhoff), so stiffness and damping are stored per
Pa of Young's modulus and scaled by the occupant's modulus (:func:`patch_values`). The
table is read by :mod:`seatmodel.seat.indentation_table` (a leaf: the seat models read it
there, never importing this rig); its names are importable from here too.
``python -m seatmodel.seat.indentation`` measures the table (a fixed point: the FE
occupant's pan shear comes from it, see :func:`pan_shear`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..mjcf import fmt as _fmt
from ..mjcf import quat as _quat
from ..names import FOAM_FRAME
from .foam import FoamParams, add_foam_backrest
# the table the rig measures is looked up in a leaf module; its names stay importable here
from .indentation_table import (PAN_SHEAR_SHARES, PLATE_DIRECTIONS,  # noqa: F401
                                PROVISIONAL_ENTRY, PROVISIONAL_RATIO, RATIO_REFERENCE, STORED,
                                TABLE_FILE, PatchValues, _key, contact_frame, load_table,
                                pan_shear, pan_static, patch_matrix, patch_values,
                                shear_ratios, table_entry)

#: Frequency (Hz) of the dynamic stiffness the patch test reads: the middle of the 0.5-8 Hz
#: band in which MB_shear is compared with FE. The foam's stiffness varies by < 3 % over
#: 1-6 Hz; below 1 Hz the friction contact creeps and adds damping (docs/one_seat.md).
TEST_FREQUENCY_HZ = 3.0
#: Settling time (s) of the indenters before the linearisation.
SETTLE_S = 3.0
#: Indenter mass (kg) and rotational inertia (kg.m2) of the rig; taken out of the result.
INDENTER_MASS_KG, INDENTER_INERTIA_KG_M2 = 3.0, 0.05
#: Rig springs: along the normal a weak one (N/m) under the constant load, in the other
#: directions stiff holding springs (N/m, N.m/rad); taken out of the result.
RIG_NORMAL_N_PER_M = 50.0
RIG_HOLD_N_PER_M, RIG_HOLD_N_M_PER_RAD = 2e5, 2e3
#: Largest indenter speed (m/s) at the end of the settling for the test to count as static.
REST_SPEED_M_S = 1e-3
#: Directions of the patch test, in the order of its joints: (key, slide or hinge).
DIRECTIONS = (("normal", "slide"), ("lateral", "slide"), ("up", "slide"),
              ("roll", "hinge"), ("tilt", "hinge"), ("torsion", "hinge"))
#: The places of the MB backrest plates' directions in :data:`DIRECTIONS`.
PLATE_DIRECTION_INDEX = tuple([d for d, _ in DIRECTIONS].index(k) for k in PLATE_DIRECTIONS)
#: A shape counts as touching the foam from this normal load (N) on.
MIN_PATCH_LOAD_N = 1.0


@dataclass(frozen=True)
class PatchContact:
    """One back shape of the settled ``FE`` occupant on the foam (seat frame, m, N).

    ``normal``: unit contact normal in the sagittal plane, from the foam to the occupant;
    ``up``: the contact plane's up direction (``normal`` turned by 90 deg about y);
    ``point_m``: load-weighted contact point; ``body_point_m``: where the shape's surface
    meets ``normal`` (the point the MB backrest plate and the restraint act on);
    ``shift_m``: that body point's displacement from its place in the fitted layout;
    ``force_n``: the foam's force on the shape (normal and friction); ``centre_m``,
    ``axis``, ``radius_m``, ``half_length_m``: the capsule's pose and size.
    """

    name: str
    load_n: float
    normal: np.ndarray
    up: np.ndarray
    point_m: np.ndarray
    body_point_m: np.ndarray
    shift_m: np.ndarray
    force_n: np.ndarray
    centre_m: np.ndarray
    axis: np.ndarray
    radius_m: float
    half_length_m: float


def sagittal_normal(v: np.ndarray) -> np.ndarray:
    """``v`` projected onto the sagittal plane (y = 0) and normalised."""
    w = np.array([v[0], 0.0, v[2]], float)
    return w / np.linalg.norm(w)


def _layout_body_point(layout, name: str, normal: np.ndarray) -> np.ndarray:
    """Where the layout shape ``name``'s surface meets ``normal`` (seat frame, m)."""
    c = next(c for c in layout.contacts if c.name == name)
    mid = c.p0 if c.p1 is None else 0.5 * (c.p0 + c.p1)
    return mid - normal * c.radius


def fitted_layout(posture: str, support: str, body=None):
    """The occupant's layout fitted to the seat (reference body unless ``body`` = (mass kg,
    stature m))."""
    from ..anthropometry import Anthropometry
    from ..body import POSTURES, occupant_layout
    from ..control import REFERENCE_BODY
    from ..scene import _fit_occupant, seat_fit

    layout = occupant_layout(Anthropometry(*(body or REFERENCE_BODY)), POSTURES[posture])
    _fit_occupant(layout, seat_fit(posture, support))
    return layout


def _settled_fe(posture: str, support: str):
    from ..simulator import Simulator

    sim = Simulator({"contact_model": "FE", "posture": posture, "backrest_support": support})
    import mujoco

    mujoco.mj_forward(sim.model, sim.data)
    return sim


def _contact_on(m, d, i: int, geom: int, f6: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Contact ``i`` as it acts on ``geom`` (one of its two objects): normal load (N), unit
    normal and force (N, world frame). The contact normal points from the first object to
    the second and the first's force on the second is +f, so the force on ``geom`` is +f
    when it is second and -f when it is first (``f6``: scratch for mj_contactForce)."""
    import mujoco

    mujoco.mj_contactForce(m, d, i, f6)
    frame = d.contact[i].frame.reshape(3, 3)
    sign = 1.0 if d.contact[i].geom[1] == geom else -1.0
    return float(f6[0]), sign * frame[0], sign * (frame.T @ f6[:3])


def contact_patch(posture: str, support: str, sim=None) -> list[PatchContact]:
    """The back shapes the settled default ``FE`` occupant rests on (see the module doc)."""
    import mujoco

    sim = sim or _settled_fe(posture, support)
    m, d = sim.model, sim.data
    seat = m.body("seat").id
    base, rot = d.xpos[seat].copy(), d.xmat[seat].reshape(3, 3).copy()
    layout = fitted_layout(posture, support)
    acc: dict[int, dict] = {}
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if c.flex[0] < 0 and c.flex[1] < 0:
            continue
        g = int(c.geom[0] if c.geom[0] >= 0 else c.geom[1])
        load, normal, force = _contact_on(m, d, i, g, f6)
        e = acc.setdefault(g, {"load": 0.0, "nrm": np.zeros(3), "pt": np.zeros(3),
                               "force": np.zeros(3)})
        e["load"] += load
        e["nrm"] += normal * load
        e["pt"] += load * c.pos
        e["force"] += force
    out = []
    for g, e in acc.items():
        if e["load"] < MIN_PATCH_LOAD_N:
            continue
        name = m.geom(g).name
        normal = sagittal_normal(e["nrm"] @ rot)
        up = contact_frame(normal)[:, 0]
        centre = (d.geom_xpos[g] - base) @ rot
        axis = d.geom_xmat[g].reshape(3, 3)[:, 2] @ rot
        radius, half = (float(v) for v in m.geom_size[g][:2])
        body_point = centre - normal * radius
        out.append(PatchContact(
            name=name, load_n=float(e["load"]), normal=normal, up=up,
            point_m=(e["pt"] / e["load"] - base) @ rot, body_point_m=body_point,
            shift_m=body_point - _layout_body_point(layout, name, normal),
            force_n=e["force"] @ rot, centre_m=centre, axis=axis, radius_m=radius,
            half_length_m=half))
    if not out:
        raise RuntimeError(f"the FE occupant ({posture} / {support}) does not touch the foam")
    return sorted(out, key=lambda p: p.name)


def floor_static(sim) -> dict[str, list[float]]:
    """The floor's in-plane force on each foot of the settled occupant ``sim`` (a
    :class:`~seatmodel.simulator.Simulator` at t = 0): foot geom -> [F_x, F_y] (N, seat
    frame), summed over its floor contacts."""
    m, d = sim.model, sim.data
    seat, floor = m.body("seat").id, m.geom("floor").id
    rot = d.xmat[seat].reshape(3, 3)
    out: dict[str, np.ndarray] = {}
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if floor not in (c.geom[0], c.geom[1]) or min(c.geom) < 0:
            continue
        foot = int(c.geom[1] if c.geom[0] == floor else c.geom[0])
        force = _contact_on(m, d, i, foot, f6)[2] @ rot
        out[m.geom(foot).name] = out.get(m.geom(foot).name, np.zeros(3)) + force
    return {name: [float(f[0]), float(f[1])] for name, f in sorted(out.items())}


# ------------------------------------------------------------------------- the patch test
def _indenters(world: ET.Element, actuator: ET.Element, patch: list[PatchContact]) -> None:
    from ..scene import CONTACT_SOLIMP

    lat = np.array([0.0, 1.0, 0.0])
    for p in patch:
        b = ET.SubElement(world, "body", name=f"ind_{p.name}", pos=_fmt(p.centre_m))
        axes = (p.normal, lat, p.up, lat, p.up, p.normal)
        for (key, kind), ax in zip(DIRECTIONS, axes):
            k = RIG_NORMAL_N_PER_M if key == "normal" else (
                RIG_HOLD_N_PER_M if kind == "slide" else RIG_HOLD_N_M_PER_RAD)
            ET.SubElement(b, "joint", name=f"ind_{p.name}_{key}", type=kind, axis=_fmt(ax),
                          stiffness=f"{k:g}")
            ET.SubElement(actuator, "motor", name=f"push_{p.name}_{key}",
                          joint=f"ind_{p.name}_{key}")
        ET.SubElement(b, "inertial", pos="0 0 0", mass=f"{INDENTER_MASS_KG:g}",
                      diaginertia=_fmt([INDENTER_INERTIA_KG_M2] * 3))
        ET.SubElement(b, "geom", name=p.name, type="capsule", size=f"{p.radius_m:.9g}",
                      fromto=_fmt(np.concatenate([-p.axis * p.half_length_m,
                                                  p.axis * p.half_length_m])),
                      contype="2", conaffinity="2", solimp=CONTACT_SOLIMP)


def patch_scene(patch: list[PatchContact], foam: FoamParams | None = None, *,
                plates: list | None = None, timestep_s: float = 0.001) -> str:
    """MJCF of the patch test: the ``FE`` foam block (``foam``) in the backrest frame of
    :mod:`seatmodel.scene`, or the MB backrest ``plates``
    (:class:`~seatmodel.seat.backrest.BackrestPlates`, frictionless as in ``MB_shear``), under rigid
    indenters of the ``patch`` shapes."""
    from ..scene import FOAM_SOLREF, _backrest_axes

    normal, up, r_back = _backrest_axes()
    root = ET.Element("mujoco", model="backrest_patch_test")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    opt = ET.SubElement(root, "option", timestep=f"{timestep_s:.9g}", gravity="0 0 0",
                        integrator="discrete", cone="elliptic", jacobian="dense",
                        tolerance="1e-10", iterations="50")
    ET.SubElement(opt, "flag", warmstart="enable")
    ET.SubElement(root, "size", memory="50M")
    world = ET.SubElement(root, "worldbody")
    actuator = ET.SubElement(root, "actuator")
    if plates is None:
        foam = foam or FoamParams()
        frame = ET.SubElement(world, "body", name=FOAM_FRAME,
                              pos=_fmt(up * (foam.height_m / 2) - normal * foam.thickness_m),
                              quat=_fmt(_quat(r_back)))
        add_foam_backrest(frame, foam, contype=2, conaffinity=2, solref=FOAM_SOLREF)
        _indenters(world, actuator, patch)
    else:
        from ..scene import (BACKREST_PLATE_MASS_KG, CONTACT_SOLIMP, CONTACT_SOLREF,
                             FRICTION_SOLREF)
        from .backrest import add_backrest_plates, add_plate_couplings

        back = ET.SubElement(world, "body", name="backrest", pos="0 0 0")
        names = add_backrest_plates(back, plates, BACKREST_PLATE_MASS_KG, material=None)
        _indenters(world, actuator, patch)
        contact = ET.SubElement(root, "contact")
        for p, pname in zip(plates.plates, names):
            # a plate that slides in its plane is held to the indenter by friction, as the
            # foam is (the rig holds the indenter in-plane); a fixed plate is frictionless
            mu = FoamParams().friction
            grip = {"condim": "3", "friction": f"{mu:.9g} {mu:.9g} 0.005 0.0001 0.0001",
                    "solreffriction": FRICTION_SOLREF} if p.in_plane else {"condim": "1"}
            ET.SubElement(contact, "pair", geom1=p.shape, geom2=pname, solref=CONTACT_SOLREF,
                          solimp=CONTACT_SOLIMP, **grip)
        add_plate_couplings(root, plates)
    return ET.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class PatchTest:
    """Result of :func:`patch_test`: ``names`` (patch shapes), ``stiffness`` and ``damping``
    (6n x 6n, directions :data:`DIRECTIONS` per shape; N/m, N/rad, N.m/rad and N.s/m ...)
    at ``frequency_hz``, and the indenters' contact reaction at rest per shape and
    direction (N, N.m)."""

    names: tuple[str, ...]
    stiffness: np.ndarray
    damping: np.ndarray
    frequency_hz: float
    reaction: np.ndarray

    def block(self, name: str, matrix: str = "stiffness") -> np.ndarray:
        i = self.names.index(name)
        return getattr(self, matrix)[6 * i:6 * i + 6, 6 * i:6 * i + 6]

    def value(self, name: str, key: str, matrix: str = "stiffness") -> float:
        k = [d for d, _ in DIRECTIONS].index(key)
        return float(self.block(name, matrix)[k, k])


def patch_test(patch: list[PatchContact], foam: FoamParams | None = None, *,
               plates: list | None = None,
               frequency_hz: float = TEST_FREQUENCY_HZ) -> PatchTest:
    """Run the patch test (module doc, item 2) on the foam, or on MB backrest ``plates``."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(patch_scene(patch, foam, plates=plates))
    d = mujoco.MjData(m)
    for p in patch:
        d.ctrl[m.actuator(f"push_{p.name}_normal").id] = -p.load_n  # into the backrest
    for _ in range(int(round(SETTLE_S / m.opt.timestep))):
        mujoco.mj_step(m, d)
    dofs = [int(m.joint(f"ind_{p.name}_{k}").dofadr[0]) for p in patch for k, _ in DIRECTIONS]
    acts = [m.actuator(f"push_{p.name}_{k}").id for p in patch for k, _ in DIRECTIONS]
    speed = float(np.max(np.abs(d.qvel[dofs])))
    if not (np.all(np.isfinite(d.qpos)) and speed < REST_SPEED_M_S):
        raise RuntimeError(f"the patch test did not come to rest (speed {speed:.3g}): the "
                           "backrest is unstable or the load is out of range")
    nx = 2 * m.nv + m.na
    a_mat, b_mat = np.zeros((nx, nx)), np.zeros((nx, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, a_mat, b_mat, None, None)
    w = 2.0 * math.pi * frequency_hz
    z = np.exp(1j * w * m.opt.timestep)
    g = np.linalg.solve(z * np.eye(nx) - a_mat, b_mat[:, acts])[dofs, :]
    inertia, rig = [], []
    for _ in patch:
        for key, kind in DIRECTIONS:
            inertia.append(INDENTER_MASS_KG if kind == "slide" else INDENTER_INERTIA_KG_M2)
            rig.append(RIG_NORMAL_N_PER_M if key == "normal" else (
                RIG_HOLD_N_PER_M if kind == "slide" else RIG_HOLD_N_M_PER_RAD))
    dyn = np.linalg.inv(g) + w * w * np.diag(inertia) - np.diag(rig)
    reaction = np.array([d.qfrc_constraint[i] for i in dofs]).reshape(len(patch), 6)
    return PatchTest(tuple(p.name for p in patch), dyn.real.copy(), dyn.imag / w,
                     frequency_hz, reaction)


def _entry(posture: str, support: str, sim, foam: FoamParams) -> dict:
    from ..simulator import restraint_actuators

    patch = contact_patch(posture, support, sim)
    test = patch_test(patch, foam)
    e = foam.young_modulus_pa
    lat = np.array([0.0, 1.0, 0.0])
    shapes = {}
    for p in patch:
        shapes[p.name] = {
            "load_n": p.load_n, "normal": p.normal.tolist(), "up": p.up.tolist(),
            "point_m": p.point_m.tolist(), "body_point_m": p.body_point_m.tolist(),
            "shift_m": p.shift_m.tolist(), "half_length_m": p.half_length_m,
            "radius_m": p.radius_m,
            "stiffness_per_pa": {k: test.value(p.name, k) / e for k in STORED},
            "damping_per_pa": {k: test.value(p.name, k, "damping") / e for k in STORED},
            "static_n": {"up": float(p.force_n @ p.up), "lateral": float(p.force_n @ lat)},
            "reaction_n": test.reaction[test.names.index(p.name), 0],
        }
    coupled = None
    if len(patch) > 1:  # the foam couples the shapes: its whole matrix in the plates' directions
        idx = [6 * i + k for i in range(len(patch)) for k in PLATE_DIRECTION_INDEX]
        coupled = {"directions": list(PLATE_DIRECTIONS),
                   "stiffness_per_pa": (test.stiffness[np.ix_(idx, idx)] / e).tolist(),
                   "damping_per_pa": (test.damping[np.ix_(idx, idx)] / e).tolist()}
    m, d = sim.model, sim.data
    pan = {}
    for name, _part, _site in restraint_actuators(m):
        a = m.actuator(name).id
        pan[name[len("restraint_"):]] = [float(d.actuator_force[a]), float(d.actuator_length[a])]
    return {"young_modulus_pa": e, "frequency_hz": test.frequency_hz, "shapes": shapes,
            "coupled": coupled, "pan_static": pan, "floor_static": floor_static(sim)}


def measure_table(path, passes: int = 2, log=print) -> dict:
    """Measure the table and write it to ``path`` (the package's ``data/seat_indentation.json``).

    The FE occupant's pan shear comes from this table (:func:`pan_shear`) and its contact
    patch is the test's, so the table is a fixed point: each pass settles the FE occupants
    built with the table of the pass before and measures again; the log gives the largest
    relative change of a stored stiffness per pass. Pass 0 starts from the table on disk.
    """
    import json
    from pathlib import Path

    from ..config import BACKREST_SUPPORTS, POSTURES
    from ..control import model_tuning
    from ..scene import BACKREST_HEIGHT_M

    path = Path(path)
    configs = [(p, s) for p in POSTURES for s in BACKREST_SUPPORTS]
    previous = json.loads(path.read_text()).get("entries") if path.is_file() else None
    if not previous or not all(isinstance(e.get("shapes"), dict) for e in previous.values()) or \
            _key(*RATIO_REFERENCE) not in previous:
        # no table of this format yet: start the fixed point from a provisional ratio
        previous = None
        _write(path, json.dumps({"entries": {_key(*RATIO_REFERENCE): PROVISIONAL_ENTRY}}))
        log(f"backrest table: starting from the provisional shear ratio "
            f"{PROVISIONAL_RATIO:.3g}")
    # the ratio reference first: every other FE occupant's pan shear depends on its entry
    configs.sort(key=lambda c: c != RATIO_REFERENCE)
    table: dict = {}
    for k in range(passes):
        entries = dict(previous or {})
        for posture, support in configs:
            tuning = model_tuning(posture, "FE", support)
            foam = FoamParams(height_m=BACKREST_HEIGHT_M[support],
                              young_modulus_pa=tuning.foam_young_modulus_pa)
            sim = _settled_fe(posture, support)
            entries[_key(posture, support)] = _entry(posture, support, sim, foam)
            table = _table(entries, foam)
            _write(path, json.dumps(table, indent=1) + "\n")  # the builder reads it here
        if previous is not None:
            log(f"backrest table pass {k}: largest relative change of a stiffness "
                f"{_largest_change(previous, entries):.2e}")
        previous = entries
    return table


def _write(path, text: str) -> None:
    """Replace ``path`` atomically: a process building a model meanwhile reads a whole table."""
    import os
    import tempfile

    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def _table(entries: dict, foam: FoamParams) -> dict:
    return {"about": "virtual tests of the FE foam backrest under the settled FE occupant's "
                     "back contact patch (seatmodel.seat.indentation.measure_table)",
            "foam": {"poisson_ratio": foam.poisson_ratio, "damping_s": foam.damping_s},
            "entries": entries}


def _largest_change(old: dict, new: dict) -> float:
    worst = 0.0
    for key, e in new.items():
        if key not in old or set(old[key]["shapes"]) != set(e["shapes"]):
            return math.inf
        for name, s in e["shapes"].items():
            for q, v in s["stiffness_per_pa"].items():
                ref = old[key]["shapes"][name]["stiffness_per_pa"][q]
                worst = max(worst, abs(v / ref - 1.0))
    return worst


if __name__ == "__main__":  # python -m seatmodel.seat.indentation: regenerate the table
    from importlib import resources

    measure_table(resources.files("seatmodel").joinpath("data", TABLE_FILE))
