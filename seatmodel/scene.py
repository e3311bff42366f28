"""Compose occupant, seat, postural control, restraints and sensors into ONE MJCF model.

The generated XML is the single source of truth of the physics: :func:`build_scene` returns
it with the index tables the simulator needs; :func:`export_scene` writes it for MuJoCo's
viewer; the FMU ships it in its resources.

Seat. A seat base body ("seat") carries the pan (cushion), the backrest and the floor. It
follows the 6-DOF input exactly by the large-mass method: 1e8 kg and 1e8 kg.m2 (isotropic,
so angular acceleration equals torque / inertia without gyroscopic terms), gravity
compensated, driven by six ``motor`` actuators on a site at its centre of mass, the seat
reference point (SRP), whose gears are the mass or inertia: the control value of each is the
commanded acceleration (m/s2 or rad/s2) in seat axes. The occupant's reaction disturbs it by
less than 1e-5 m/s2.

Seat reference point: the origin of the seat frame, on the centre line where the uncompressed
pan surface meets the backrest surface. ``seat.M_*`` are moments about it.

Contact models:
- ``MB_friction``: soft compression contacts (buttocks and thighs on the pan, the back shapes
  on the MB backrest's plates) with Coulomb friction ``contact.friction``, plus weak lateral
  springs at the thighs and the pelvis (``WEAK_SPRING_*``) that stop lateral drift.
- ``MB_shear``: frictionless pan and backrest contacts; 2D linear spring-damper point
  restraints in the contact planes at both thighs, the pelvis and the back (and the back's
  torsion about its contact normal), as site actuators between a site on the body and a
  seat-fixed reference site, valued by :mod:`seatmodel.seat.restraints`.
- ``FE``: the backrest is a deformable foam block (MuJoCo flex of about 1500 tetrahedra,
  :mod:`seatmodel.seat.foam`) with friction 1.2; the pan is the MB pan with its cushion's
  shear as restraints.
The MB backrest (both MB models) is the FE foam under the FE occupant's back, one plate per
back shape that rests on the foam (:mod:`seatmodel.seat.backrest`).
Feet keep friction on the floor in every model.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .anthropometry import Anthropometry
from .body import POSTURES, OccupantLayout, SegmentFrame, lowest_along, occupant_layout, rot_y
from .config import ModelConfig
from .control import ModelTuning, PosturalControl, model_tuning, scaled_to_body
from .interface import G_STANDARD
from .mjcf import fmt as _fmt
from .mjcf import quat as _quat
from .names import (ACC, ANGACC, ANGVEL, AXES, BASE_JOINT, CONTACT, CONTACT_SHAPES,
                    DRIVE_ACTUATORS, FOAM_FRAME, FORCE, HEAD_CTRL, HEAD_SPACE_REF, OCCUPANT_JOINT,
                    OCCUPANT_ROOT, POS, QUAT, RESTRAINT_POINTS, SEAT_BASE, SEAT_PARTS, SEAT_REF,
                    SEGMENTS_ALL, SEGMENTS_ROT, SIDES, WORLD_REF, head_space_actuator,
                    SETTLE_FLOOR_PREFIX, pid_actuator, restraint_actuator, restraint_site)
from .names import sensor as sensor_name

if TYPE_CHECKING:
    from .seat.backrest import BackrestPlates

BASE_MASS_KG = 1e8
BASE_INERTIA_KG_M2 = 1e8
PAN_ANGLE_DEG = 12.0
BACKREST_ANGLE_DEG = 22.0
BACKREST_HEIGHT_M = {"low": 0.26, "middle": 0.44, "high": 0.68}
PAN_DEPTH_M, PAN_WIDTH_M = 0.52, 0.50
WEAK_SPRING_N_PER_M, WEAK_SPRING_N_S_PER_M = 300.0, 30.0

# Cushion compliance (ModelTuning.cushion_*) is the total normal stiffness and damping of the
# compliant plates of a seat part, shared among its plates by contact share. The body-seat
# contact itself is hard (CONTACT_SOLREF): MuJoCo's soft contacts pass a fraction "d" of the
# base acceleration straight through, so compliance lives in physical springs instead.
#: Moving mass of one cushion plate (kg): cushion foam plus the skin and soft tissue that move
#: with it. With less, the most damped calibrated cushions (c ~ 2 kN.s/m) start a limit cycle
#: with the hard body-plate contact under the 1 ms Euler step (measured with 0.25 kg).
PLATE_MASS_KG = 1.0
#: Moving mass of one MB backrest plate (kg). Its spring and damping are the foam's under one
#: back shape (up to 96 kN/m, 2.9 kN.s/m); with 1.5 kg the plate and the hard contact start a
#: limit cycle at the 1 ms step (slouched on the low and the high backrest, measured), with
#: 2 kg none does. Its own mode stays above 20 Hz.
BACKREST_PLATE_MASS_KG = 2.0
CONTACT_SOLREF = "0.004 1"
FRICTION_SOLREF = "0.005 1"
CONTACT_SOLIMP = "0.95 0.99 0.001 0.5 2"
#: Foam-back contact of ``FE`` (time constant s, damping ratio): stiff against the soft foam
#: it is in series with; with 5 ms the contact set at rest was not steady (see the cone).
FOAM_SOLREF = (0.002, 1.0)

# Names (seatmodel.names): RESTRAINT_POINTS, the restraint points of MB_shear (point, seat
# part); DRIVE_ACTUATORS, the six seat-base drive actuators, the first actuators of every
# model (x, y, z, rx, ry, rz); SEAT_PARTS, the seat parts whose contact forces are measured
# (the contract's ``contact.<part>.F_*``).


@dataclass
class SceneInfo:
    """The generated MJCF and what the simulator needs to read its outputs."""

    xml: str
    config: ModelConfig
    tuning: ModelTuning
    restraints: list[tuple[str, str, str, np.ndarray, np.ndarray]] = field(default_factory=list)
    """(actuator name, seat part, occupant site, axis in seat frame, site position at t=0)"""


@dataclass
class CushionPlate:
    """A compliant element of the pan cushion: a light plate on a normal slide spring under
    one body contact shape (seat coordinates)."""

    name: str
    part: str
    shapes: tuple[str, ...]
    centre: np.ndarray
    rot: np.ndarray
    half: np.ndarray
    share: float


def _pan_plates(layout: OccupantLayout) -> list[CushionPlate]:
    """The pan's cushion plates under the occupant (:data:`_PAN_PLATES`)."""
    shapes = {c.name: c for c in layout.contacts}
    rot = _pan_axes()
    normal = rot[:, 2]
    plates = []
    for name, member, share, half in _PAN_PLATES:
        c = shapes[member]
        ends = [c.p0] if c.p1 is None else [c.p0, c.p1]
        centre = np.mean([e - normal * c.radius for e in ends], axis=0)
        # the plate's top lies on the seat surface plane (through the origin)
        centre = centre - normal * float(normal @ centre)
        plates.append(CushionPlate(name, "pan", (member,), centre, rot, np.array(half, float),
                                   share))
    return plates


_PAN_PLATES = (("pan_buttock_l", "buttock_l", 0.275, (0.10, 0.07, 0.01)),
               ("pan_buttock_r", "buttock_r", 0.275, (0.10, 0.07, 0.01)),
               ("pan_thigh_l", "thigh_l", 0.225, (0.16, 0.07, 0.01)),
               ("pan_thigh_r", "thigh_r", 0.225, (0.16, 0.07, 0.01)))
"""Pan cushion plates: (name, body contact shape it carries, share, half sizes m). The
backrest's plates are :mod:`seatmodel.seat.backrest`'s."""


@dataclass(frozen=True)
class SeatFit:
    """How the seat is fitted to the occupant: the backrest height and which body shapes the
    backrest supports (the occupant is placed to just touch pan and backrest).

    Made once per posture and backrest height, for the reference occupant
    (:data:`~seatmodel.control.REFERENCE_BODY`); other occupants are the same body scaled, so
    the same anatomy rests on the backrest (the backrest support levels of the contract are
    anatomical: lumbar only, up to mid thorax, up to the shoulders). Every number of the
    model then follows the occupant's size by its scaling law (see
    :mod:`seatmodel.parametric`).
    """

    height_m: float
    supported: tuple[str, ...]


def _backrest_supported(layout: OccupantLayout, shift: np.ndarray, up_back: np.ndarray,
                        height: float) -> list:
    return [c for c in layout.contacts if c.surface == "backrest"
            and float(up_back @ (c.p0 + shift)) < height - 0.6 * c.radius]


def seat_fit(posture: str, support: str) -> SeatFit:
    """The :class:`SeatFit` of the reference occupant in ``posture`` on a backrest of height
    ``support``."""
    from .control import REFERENCE_BODY

    layout = occupant_layout(Anthropometry(*REFERENCE_BODY), POSTURES[posture])
    height = BACKREST_HEIGHT_M[support]
    up_back = _backrest_axes()[1]
    shift = np.zeros(3)
    for _ in range(4):  # the supported set and the fit depend on each other
        supported = _backrest_supported(layout, shift, up_back, height)
        shift = _fit_shift(layout, supported)
    return SeatFit(height, tuple(c.name for c in supported))


def _backrest_axes() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(normal, up direction, frame with local z = normal) of the backrest surface."""
    b = math.radians(BACKREST_ANGLE_DEG)
    back_normal = np.array([math.cos(b), 0.0, math.sin(b)])
    up_back = np.array([-math.sin(b), 0.0, math.cos(b)])
    return back_normal, up_back, np.column_stack([up_back, [0.0, -1.0, 0.0], back_normal])


def _fit_shift(layout: OccupantLayout, supported: list) -> np.ndarray:
    """Translation that makes the occupant just touch pan and backrest (1 mm gap), given the
    shapes the backrest supports."""
    a = math.radians(PAN_ANGLE_DEG)
    n_pan = np.array([-math.sin(a), 0.0, math.cos(a)])
    n_back = _backrest_axes()[0]
    g_pan = lowest_along(layout.contacts, n_pan, "pan")
    g_back = lowest_along(supported, n_back, "backrest")
    # solve n_pan.t = gap - g_pan, n_back.t = gap - g_back in the sagittal plane
    m = np.array([[n_pan[0], n_pan[2]], [n_back[0], n_back[2]]])
    tx, tz = np.linalg.solve(m, np.array([0.001 - g_pan, 0.001 - g_back]))
    return np.array([tx, 0.0, tz])


def _rest_thighs_on_pan(layout: OccupantLayout) -> None:
    """Thighs rest on the pan too: their soft tissue reaches down to it (1 mm gap)."""
    a = math.radians(PAN_ANGLE_DEG)
    n_pan = np.array([-math.sin(a), 0.0, math.cos(a)])
    for c in layout.contacts:
        if c.name.startswith("thigh_"):
            gap = min(float(n_pan @ c.p0), float(n_pan @ c.p1)) - c.radius
            c.p0 = c.p0 - n_pan * (gap - 0.001)
            c.p1 = c.p1 - n_pan * (gap - 0.001)


def _fit_occupant(layout: OccupantLayout, fit: SeatFit) -> None:
    """Translate the occupant so that it just touches pan and backrest (1 mm gap), with the
    backrest supporting the shapes of ``fit``."""
    supported = [c for c in layout.contacts if c.name in fit.supported]
    layout.translate(_fit_shift(layout, supported))
    _rest_thighs_on_pan(layout)


def build_scene(config: ModelConfig, tuning: ModelTuning | None = None) -> SceneInfo:
    """Generate the MJCF of the occupant on the seat for ``config``: the part builders below,
    in the order their elements appear in the MJCF."""
    if tuning is None:
        tuning = model_tuning(config.posture, config.contact_model, config.backrest_support)
    # the tuning is that of the reference body; this occupant gets dynamically similar joints
    control = scaled_to_body(tuning.control, config.body_mass_kg, config.stature_m)
    layout, fit = _seated_occupant(config)
    root = ET.Element("mujoco", model=f"seatmodel_{config.contact_model}_{config.posture}_"
                                      f"{config.backrest_support}")
    _options(root, config)
    _assets(root)
    world = _worldbody(root)
    seat = _seat(world, config, tuning, layout)
    plate_of, backrest = _cushions(seat, config, tuning, layout)
    bodies = _occupant(world, layout, control)
    _contact_shapes(bodies, layout, config.contact_model)
    _occupant_sites(world, bodies, layout)
    _contact_pairs(root, layout, plate_of, config)
    _settle_floor_loads(root, config)
    if backrest is not None:
        from .seat.backrest import add_plate_couplings

        add_plate_couplings(root, backrest)
    actuator = ET.SubElement(root, "actuator")
    _drive_actuators(actuator)
    restraints = _restraints(actuator, bodies, seat, layout, config, tuning, backrest)
    _control_actuators(actuator, layout, control)
    _sensors(root, [name for name, *_ in restraints])
    ET.indent(root, space="  ")
    return SceneInfo(xml=ET.tostring(root, encoding="unicode"), config=config, tuning=tuning,
                     restraints=restraints)


def _seated_occupant(config: ModelConfig) -> tuple[OccupantLayout, SeatFit]:
    """The occupant's layout of ``config``, fitted to the seat, and the seat's fit."""
    layout = occupant_layout(Anthropometry(config.body_mass_kg, config.stature_m),
                             POSTURES[config.posture])
    fit = seat_fit(config.posture, config.backrest_support)
    _fit_occupant(layout, fit)
    return layout, fit


# --- options and assets -------------------------------------------------------------------

def _solver_options(contact_model: str) -> dict[str, str]:
    """The constraint solver's ``<option>`` attributes of ``contact_model``."""
    # Friction without creep. With many sticking contacts (MB_friction) the friction forces
    # are statically indeterminate and MuJoCo's noslip pass alternates between solutions
    # (250 Hz chatter); there, elliptic cones with a high impratio (stiff friction) and two
    # noslip iterations do it (measured: creep < 0.4 mm and chatter < 0.006 m/s2 in 20 s).
    # Elsewhere only the feet (and the foam) carry friction and noslip removes the creep.
    opts = dict(tolerance="1e-10", iterations="50", ls_iterations="20",
                cone="pyramidal", noslip_iterations="4")
    if contact_model == "MB_friction":
        # the stiff friction makes Newton's problem badly conditioned: stopped at 1e-10 it
        # left the friction forces unconverged and a heavy occupant (100 kg, 1.87 m)
        # chattered at rest (0.58 m/s2); 1e-14 costs no measurable time. Eight noslip
        # iterations: with two, the slouched occupant on the middle backrest (its mid back on
        # a plate tilted towards the block's edge) chatters at 0.011 m/s2 within 20 s at rest,
        # with four at 0.034 m/s2, with eight at 0.0004 m/s2 (every posture, backrest and body
        # size of the at-rest tests below 0.005 m/s2, measured 2026-12-18)
        opts.update(cone="elliptic", impratio="60", noslip_iterations="8", tolerance="1e-14")
    elif contact_model == "FE":
        # on the pyramidal cone a foam element at the rim of the back's contact patch entered
        # and left contact every few steps at rest (222 Hz chatter, slouched / low backrest);
        # the elliptic cone with the stiffer foam contact (FOAM_SOLREF) keeps the contact set
        # fixed. The foam flex is integrated implicitly (MuJoCo's discrete integrator): under
        # the explicit Euler step the earlier calibrated foam (98.5 kPa, 0.0025 s) sat at the
        # step's stability limit (damping_s * E * dt ~ 0.5) and the rim element still entered
        # and left contact at rest (slouched / low backrest, seat.F_z by > 0.5 % of the body
        # weight) and the small-signal response was not linear. discrete refuses noslip; the
        # elliptic cone's friction creeps < 0.1 mm in 10 s at rest without it (docs/one_seat.md)
        opts.update(cone="elliptic", integrator="discrete", noslip_iterations="0")
    return opts


def _options(root: ET.Element, config: ModelConfig) -> None:
    """Adds the compiler, the simulation options (step, gravity, solver) and the memory."""
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    opts = dict(integrator="Euler", jacobian="dense")
    opts.update(_solver_options(config.contact_model))
    opt = ET.SubElement(root, "option", timestep=f"{config.timestep_s:.9g}",
                        gravity=f"0 0 {-G_STANDARD}", **opts)
    # autoreset off: an unstable state stays visible (non-finite) to the checks of the
    # simulator and the FMU instead of MuJoCo silently resetting the model to qpos0
    ET.SubElement(opt, "flag", warmstart="enable", autoreset="disable")
    ET.SubElement(root, "size", memory="20M")


def _assets(root: ET.Element) -> None:
    """Adds the offscreen size, the materials and the default geom (no collisions)."""
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="960", offheight="720")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "material", name="skin", rgba="0.85 0.68 0.55 1")
    ET.SubElement(asset, "material", name="seat", rgba="0.25 0.3 0.4 1")
    ET.SubElement(asset, "material", name="contact", rgba="0.9 0.45 0.3 0.6")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1")


def _worldbody(root: ET.Element) -> ET.Element:
    """Adds the worldbody with its light, the side camera and the world reference site."""
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="1.5 -1.5 2.5", dir="-0.5 0.5 -1", diffuse="0.8 0.8 0.8")
    ET.SubElement(world, "camera", name="side", pos="0.45 -2.3 0.45", xyaxes="1 0 0 0 0.2 1")
    ET.SubElement(world, "site", name=WORLD_REF, pos="0 0 0", size="0.005")
    return world


# --- seat ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class SeatBodies:
    """The seat's ``<body>`` elements: the driven base and its pan, backrest and floor."""

    base: ET.Element
    pan: ET.Element
    backrest: ET.Element
    floor: ET.Element


def _pan_axes() -> np.ndarray:
    """Frame of the pan surface: local x forward along the surface, local z its normal."""
    return rot_y(-math.radians(PAN_ANGLE_DEG))


def _seat(world: ET.Element, config: ModelConfig, tuning: ModelTuning,
          layout: OccupantLayout) -> SeatBodies:
    """Adds the driven seat base with the pan, the backrest (frame or foam) and the floor."""
    base = _seat_base(world)
    return SeatBodies(base, _pan(base), _backrest(base, config, tuning), _floor(base, layout))


def _seat_base(world: ET.Element) -> ET.Element:
    """Adds the seat base: a free 1e8 kg body, gravity compensated, with the SRP site."""
    seat = ET.SubElement(world, "body", name=SEAT_BASE, pos="0 0 0", gravcomp="1")
    ET.SubElement(seat, "freejoint", name=BASE_JOINT)
    ET.SubElement(seat, "inertial", pos="0 0 0", mass=f"{BASE_MASS_KG:g}",
                  diaginertia=_fmt([BASE_INERTIA_KG_M2] * 3))
    ET.SubElement(seat, "site", name=SEAT_REF, pos="0 0 0", size="0.01", rgba="1 0 0 1")
    return seat


def _pan(seat: ET.Element) -> ET.Element:
    """Adds the pan body with its frame geom under the pan surface."""
    r_pan = _pan_axes()
    pan = ET.SubElement(seat, "body", name="pan", pos="0 0 0")
    ET.SubElement(pan, "geom", name="pan_frame", type="box",
                  size=_fmt([PAN_DEPTH_M / 2, PAN_WIDTH_M / 2, 0.03]),
                  pos=_fmt(r_pan @ np.array([PAN_DEPTH_M / 2, 0, -0.06])),
                  quat=_fmt(_quat(r_pan)), material="seat", rgba="0.2 0.22 0.28 1")
    return pan


def _backrest(seat: ET.Element, config: ModelConfig, tuning: ModelTuning) -> ET.Element:
    """Adds the backrest body: a rigid frame geom, or for ``FE`` the foam block."""
    back_normal, up_back, r_back = _backrest_axes()
    height = BACKREST_HEIGHT_M[config.backrest_support]
    backrest = ET.SubElement(seat, "body", name="backrest", pos="0 0 0")
    if config.contact_model == "FE":
        _foam(backrest, config, tuning)
        return backrest
    thickness = 0.06
    ET.SubElement(backrest, "geom", name="backrest_frame", type="box",
                  size=_fmt([height / 2, 0.25, thickness / 2]),
                  pos=_fmt(up_back * (height / 2) - back_normal * (thickness / 2 + 0.03)),
                  quat=_fmt(_quat(r_back)), material="seat", rgba="0.2 0.22 0.28 1")
    return backrest


def _foam(backrest: ET.Element, config: ModelConfig, tuning: ModelTuning) -> None:
    """Adds the ``FE`` foam block (a flex on a frame body) on the backrest."""
    from .seat.foam import FoamParams, add_foam_backrest

    back_normal, up_back, r_back = _backrest_axes()
    height = BACKREST_HEIGHT_M[config.backrest_support]
    foam = FoamParams(height_m=height, friction=config.friction,
                      young_modulus_pa=tuning.foam_young_modulus_pa)
    frame = ET.SubElement(backrest, "body", name=FOAM_FRAME,
                          pos=_fmt(up_back * (height / 2) - back_normal * foam.thickness_m),
                          quat=_fmt(_quat(r_back)))
    add_foam_backrest(frame, foam, contype=2, conaffinity=2, solref=FOAM_SOLREF)


def _floor(seat: ET.Element, layout: OccupantLayout) -> ET.Element:
    """Adds the floor body with its box 1 mm under the occupant's feet."""
    floor = ET.SubElement(seat, "body", name="floor", pos="0 0 0")
    floor_z = lowest_along(layout.contacts, np.array([0, 0, 1.0]), "floor") - 0.001
    ET.SubElement(floor, "geom", name="floor", type="box", size="0.35 0.35 0.02",
                  pos=_fmt([0.55, 0, floor_z - 0.02]), material="seat")
    return floor


# --- cushions -----------------------------------------------------------------------------

def _cushions(seat: SeatBodies, config: ModelConfig, tuning: ModelTuning,
              layout: OccupantLayout) -> tuple[dict[str, str], BackrestPlates | None]:
    """Adds the pan's cushion plates (their shares of the tuning's pan stiffness and damping)
    and, but for ``FE`` (the foam is its backrest's cushion), the MB backrest plates
    (:mod:`seatmodel.seat.backrest`). Returns contact shape -> plate geom, and the MB
    backrest (None for ``FE``)."""
    from .control import REFERENCE_BODY
    from .seat.backrest import add_backrest_plates, backrest_plates

    plate_of = {}
    for plate in _pan_plates(layout):
        _plate(seat.pan, plate, *tuning.cushion_pan)
        plate_of.update({shape: plate.name for shape in plate.shapes})
    if config.contact_model == "FE":
        return plate_of, None
    backrest = backrest_plates(config.posture, config.backrest_support,
                               tuning.foam_young_modulus_pa, layout,
                               config.body_mass_kg / REFERENCE_BODY[0])
    add_backrest_plates(seat.backrest, backrest, BACKREST_PLATE_MASS_KG)
    plate_of.update({p.shape: p.name for p in backrest.plates})
    return plate_of, backrest


def _plate(parent: ET.Element, plate: CushionPlate, k: float, c: float) -> None:
    """Adds one cushion plate body on a normal slide joint with its share of the part's
    stiffness ``k`` (N/m) and damping ``c`` (N.s/m)."""
    el = ET.SubElement(parent, "body", name=plate.name, pos=_fmt(plate.centre),
                       quat=_fmt(_quat(plate.rot)), gravcomp="1")
    ET.SubElement(el, "joint", name=f"{plate.name}_tz", type="slide", axis="0 0 1",
                  stiffness=f"{k * plate.share:.9g}", damping=f"{c * plate.share:.9g}")
    ET.SubElement(el, "inertial", pos="0 0 0", mass=f"{PLATE_MASS_KG:g}",
                  diaginertia="1e-3 1e-3 1e-3")
    ET.SubElement(el, "geom", name=plate.name, type="box", size=_fmt(plate.half),
                  pos=_fmt([0, 0, -plate.half[2]]), material="seat")


# --- occupant -----------------------------------------------------------------------------

def _occupant(world: ET.Element, layout: OccupantLayout,
              control: PosturalControl) -> dict[str, ET.Element]:
    """Adds the occupant's segment bodies (free pelvis, jointed chain, inertia, skin geoms);
    returns them by segment name."""
    bodies: dict[str, ET.Element] = {}
    for name, fr in layout.frames.items():
        parent = world if fr.parent is None else bodies[fr.parent]
        bodies[name] = _segment(parent, name, fr, layout, control)
    return bodies


def _local_pose(layout: OccupantLayout, fr: SegmentFrame) -> tuple[np.ndarray, np.ndarray]:
    """Position and rotation of segment frame ``fr`` in its parent's frame."""
    if fr.parent is None:
        return fr.pos, fr.rot
    pf = layout.frames[fr.parent]
    return pf.rot.T @ (fr.pos - pf.pos), pf.rot.T @ fr.rot


def _segment(parent: ET.Element, name: str, fr: SegmentFrame, layout: OccupantLayout,
             control: PosturalControl) -> ET.Element:
    """Adds one segment body with its joints (spring-damper from ``control``), inertia and
    skin geoms."""
    pos, rot = _local_pose(layout, fr)
    el = ET.SubElement(parent, "body", name=name, pos=_fmt(pos), quat=_fmt(_quat(rot)))
    if fr.parent is None:
        ET.SubElement(el, "freejoint", name=OCCUPANT_JOINT)
    for jname, jtype, axis in fr.joints:
        jc = control.joint(jname)
        ET.SubElement(el, "joint", name=jname, type=jtype, axis=_fmt(axis),
                      stiffness=f"{jc.stiffness:.9g}", damping=f"{jc.damping:.9g}",
                      armature="0.002" if jtype == "hinge" else "0.02")
    inertia = fr.segment.inertia_kg_m2  # sagittal (about y), transverse (about x), long.
    diag = [inertia[1], inertia[0], inertia[2]] if not name.startswith(("thigh", "leg")) \
        else [inertia[0], inertia[1], inertia[2]]
    ET.SubElement(el, "inertial", pos=_fmt(fr.rot.T @ (fr.com - fr.pos)),
                  mass=f"{fr.segment.mass_kg:.9g}", diaginertia=_fmt(diag))
    for kind, radius, p0, p1 in fr.visual:
        l0, l1 = fr.rot.T @ (p0 - fr.pos), fr.rot.T @ (p1 - fr.pos)
        if kind == "sphere" or np.allclose(l0, l1):
            ET.SubElement(el, "geom", type="sphere", size=f"{radius:.6g}", pos=_fmt(l0),
                          material="skin", mass="0")
        else:
            ET.SubElement(el, "geom", type="capsule", size=f"{radius:.6g}",
                          fromto=_fmt(np.concatenate([l0, l1])), material="skin", mass="0")
    return el


def _contact_segment(shape_name: str) -> str:
    """The occupant segment that carries contact shape ``shape_name``
    (:data:`seatmodel.names.CONTACT_SHAPES`)."""
    return CONTACT_SHAPES[shape_name][0]


def _contact_shapes(bodies: dict[str, ET.Element], layout: OccupantLayout,
                    contact_model: str) -> None:
    """Adds the occupant's contact geoms (massless, group 3; the back's collide with the
    ``FE`` foam)."""
    for c in layout.contacts:
        seg = _contact_segment(c.name)
        fr = layout.frames[seg]
        attrs = dict(name=c.name, material="contact", mass="0", group="3")
        if contact_model == "FE" and c.surface == "backrest":
            attrs.update(contype="2", conaffinity="2")  # collides with the foam flex
        if c.kind == "sphere":
            ET.SubElement(bodies[seg], "geom", type="sphere", size=f"{c.radius:.6g}",
                          pos=_fmt(fr.rot.T @ (c.p0 - fr.pos)), **attrs)
        else:
            l0, l1 = fr.rot.T @ (c.p0 - fr.pos), fr.rot.T @ (c.p1 - fr.pos)
            ET.SubElement(bodies[seg], "geom", type="capsule", size=f"{c.radius:.6g}",
                          fromto=_fmt(np.concatenate([l0, l1])), **attrs)


def _occupant_sites(world: ET.Element, bodies: dict[str, ET.Element],
                    layout: OccupantLayout) -> None:
    """Adds the measurement sites on the segments and the head-in-space sites (a world-fixed
    reference aligned with the head at t = 0, and the head's control site)."""
    for sname, (seg, p) in layout.sites.items():
        fr = layout.frames[seg]
        ET.SubElement(bodies[seg], "site", name=sname, pos=_fmt(fr.rot.T @ (p - fr.pos)),
                      size="0.012", rgba="0 0.6 1 1")
    hf = layout.frames["head"]
    ET.SubElement(world, "site", name=HEAD_SPACE_REF, pos=_fmt(hf.com),
                  quat=_fmt(_quat(hf.rot)), size="0.005")
    ET.SubElement(bodies["head"], "site", name=HEAD_CTRL, pos=_fmt(hf.rot.T @ (hf.com - hf.pos)),
                  size="0.005")


# --- contact pairs ------------------------------------------------------------------------

def _pair_friction(config: ModelConfig, surface: str) -> float | None:
    """Friction coefficient of a body contact on ``surface``; None for a frictionless one.

    The friction model follows from the contact model, never from the friction value, so
    that ``contact.friction`` changes numbers only (0 is frictionless on condim 3). Feet keep
    friction on the floor in every model."""
    if surface == "floor":
        return max(config.friction, 1.0)
    return config.friction if config.contact_model == "MB_friction" else None


def _contact_pairs(root: ET.Element, layout: OccupantLayout, plate_of: dict[str, str],
                   config: ModelConfig) -> None:
    """Adds the ``<contact>`` pairs of the occupant's shapes with their cushion plates
    (``plate_of``: shape -> plate geom) and the floor (not the ``FE`` backrest: its foam
    collides by contype)."""
    contact = ET.SubElement(root, "contact")
    for c in layout.contacts:
        geom2 = "floor" if c.surface == "floor" else plate_of.get(c.name)
        if geom2 is None:
            continue
        _pair(contact, c.name, geom2, _pair_friction(config, c.surface))


def _pair(contact: ET.Element, geom1: str, geom2: str, mu: float | None) -> None:
    """Adds one hard contact pair: condim 3 with friction ``mu``, or frictionless condim 1."""
    mu_attr = 1e-6 if mu is None else mu
    ET.SubElement(contact, "pair", name=f"{geom1}-{geom2}", geom1=geom1, geom2=geom2,
                  condim="1" if mu is None else "3",
                  friction=f"{mu_attr:.9g} {mu_attr:.9g} 0.005 0.0001 0.0001",
                  solref=CONTACT_SOLREF, solreffriction=FRICTION_SOLREF, solimp=CONTACT_SOLIMP)


def _settle_floor_loads(root: ET.Element, config: ModelConfig) -> None:
    """``MB_shear``: ``FE``'s static floor load on each foot, for the core's settling (a
    custom numeric per foot, :data:`~seatmodel.names.SETTLE_FLOOR_PREFIX`). MB_shear's feet
    stick where they land (noslip), so without it the floor's share of the static in-plane
    load follows from the path of sinking in, not from the seat (docs/one_seat.md)."""
    if config.contact_model != "MB_shear":
        return
    from .control import REFERENCE_BODY
    from .seat.indentation_table import floor_static

    mass_ratio = config.body_mass_kg / REFERENCE_BODY[0]
    custom = ET.SubElement(root, "custom")
    for foot, force in floor_static(config.posture, config.backrest_support).items():
        ET.SubElement(custom, "numeric", name=f"{SETTLE_FLOOR_PREFIX}{foot}",
                      data=_fmt(np.asarray(force) * mass_ratio))


# --- actuators: seat drive, restraints, postural control ----------------------------------

def _drive_actuators(actuator: ET.Element) -> None:
    """Adds the six seat-base drive motors (x, y, z, rx, ry, rz) whose gears are the base's
    mass or inertia, so that their controls are accelerations."""
    for k, name in enumerate(DRIVE_ACTUATORS):
        gear = np.zeros(6)
        gear[k] = BASE_MASS_KG if k < 3 else BASE_INERTIA_KG_M2
        ET.SubElement(actuator, "motor", name=name, site=SEAT_REF, gear=_fmt(gear))


_Y_AXIS = np.array([0.0, 1.0, 0.0])


def _pan_restraint_points(layout: OccupantLayout) -> dict[str, tuple[str, np.ndarray]]:
    """Pan restraint point -> (occupant segment, seat-frame position on the seat surface):
    the thighs' middles and the mid buttocks."""
    shapes = {c.name: c for c in layout.contacts}
    points = {}
    for side in SIDES:
        th = shapes[f"thigh_{side}"]
        points[f"thigh_{side}"] = (f"thigh_{side}", 0.5 * (th.p0 + th.p1)
                                   - np.array([0, 0, th.radius]))
    bl = [c for c in layout.contacts if c.name.startswith("buttock")]
    points["pelvis"] = ("pelvis", 0.5 * (bl[0].p0 + bl[1].p0) - np.array([0, 0, bl[0].radius]))
    return points


@dataclass(frozen=True)
class RestraintSpec:
    """One restraint spring: ``point`` names it (``thigh_l``, ``pelvis``, ``back_<shape>``),
    on the occupant ``segment`` at ``position`` (seat frame, m), restrained to the seat
    ``part`` along ``axis`` (seat frame; ``torsion``: a torque about it) with ``stiffness``
    and ``damping`` (N/m, N.s/m or N.m/rad, N.m.s/rad). At ``ref_shift`` (m) along the axis
    from its place at t = 0 of settling it pushes the occupant with ``preload`` (N): the
    static force of the seat it stands in for, at that seat's settled pose."""

    point: str
    part: str
    axis_name: str
    axis: np.ndarray
    segment: str
    position: np.ndarray
    stiffness: float
    damping: float
    preload: float = 0.0
    ref_shift: float = 0.0

    @property
    def torsion(self) -> bool:
        return self.axis_name == "torsion"


def _shear_restraints(config: ModelConfig, tuning: ModelTuning,
                      layout: OccupantLayout) -> list[RestraintSpec]:
    """``MB_shear``: point restraints at the thighs and the pelvis along the pan's x and y,
    and at the back shapes that rest on the backrest along their contact plane's y and z and
    in torsion, with the resolved restraint parameters (:mod:`seatmodel.seat.restraints`),
    carrying ``FE``'s static in-plane forces at ``FE``'s settled pose."""
    from .control import REFERENCE_BODY
    from .seat.indentation_table import pan_static, patch_values
    from .seat.restraints import back_shares, default_values, parameter_name, resolve

    posture, support = config.posture, config.backrest_support
    values = resolve(config.restraint_parameters(), default_values(posture, support, tuning))
    mass_ratio = config.body_mass_kg / REFERENCE_BODY[0]
    static = pan_static(posture, support)
    pan_axes = {"x": _pan_axes()[:, 0], "y": _Y_AXIS}
    out = []
    for point, (seg, p) in _pan_restraint_points(layout).items():
        kind = "thigh" if point.startswith("thigh") else "pelvis"
        for ax_name, axis in pan_axes.items():
            force, length = static[f"{point}_{ax_name}"]
            out.append(RestraintSpec(
                point, "pan", ax_name, axis, seg, p,
                values[parameter_name(kind, "stiffness", ax_name)],
                values[parameter_name(kind, "damping", ax_name)],
                preload=force * mass_ratio, ref_shift=length * mass_ratio))
    shapes = {c.name: c for c in layout.contacts}
    shares = back_shares(posture, support, tuning)
    for v in patch_values(posture, support, tuning.foam_young_modulus_pa):
        c = shapes[v.name]
        mid = c.p0 if c.p1 is None else 0.5 * (c.p0 + c.p1)
        p = mid - v.normal * c.radius
        for ax_name, axis, static_key in (("y", _Y_AXIS, "lateral"), ("z", v.up, "up"),
                                          ("torsion", v.normal, None)):
            k_share, c_share = shares[v.name][ax_name]
            out.append(RestraintSpec(
                f"back_{v.name}", "backrest", ax_name, axis, _contact_segment(v.name), p,
                values[parameter_name("back", "stiffness", ax_name)] * k_share,
                values[parameter_name("back", "damping", ax_name)] * c_share,
                preload=0.0 if static_key is None else v.static_n[static_key] * mass_ratio,
                ref_shift=0.0 if static_key is None else float(v.shift_m @ axis) * mass_ratio))
    return out


def _pan_shear_restraints(config: ModelConfig, tuning: ModelTuning,
                          layout: OccupantLayout) -> list[RestraintSpec]:
    """``FE``: the pan cushion's shear at the pan points, in both pan axes."""
    # the pan is the same seat as in the MB models: its cushion's shear, from the pan's
    # normal stiffness and damping and the foam's shear-to-normal ratio, shared among the
    # pan points as the pan's load is (contact.friction and restraint.* play no part)
    from .seat.indentation_table import PAN_SHEAR_SHARES, pan_shear

    shear = pan_shear(tuning.cushion_pan)
    points = _pan_restraint_points(layout)
    axes = {"x": _pan_axes()[:, 0], "y": _Y_AXIS}
    return [RestraintSpec(point, "pan", ax_name, axis, *points[point],
                          shear[ax_name][0] * share, shear[ax_name][1] * share)
            for point, share in PAN_SHEAR_SHARES for ax_name, axis in axes.items()]


def _weak_lateral_springs(config: ModelConfig, tuning: ModelTuning,
                          layout: OccupantLayout) -> list[RestraintSpec]:
    """``MB_friction``: weak lateral springs at the thighs and the pelvis (no drift)."""
    return [RestraintSpec(point, "pan", "y", _Y_AXIS.copy(), seg, p, WEAK_SPRING_N_PER_M,
                          WEAK_SPRING_N_S_PER_M)
            for point, (seg, p) in _pan_restraint_points(layout).items()]


RESTRAINTS_OF = {"MB_shear": _shear_restraints, "FE": _pan_shear_restraints,
                 "MB_friction": _weak_lateral_springs}
"""Contact model -> its restraint springs."""


def _restraints(actuator: ET.Element, bodies: dict[str, ET.Element], seat: SeatBodies,
                layout: OccupantLayout, config: ModelConfig, tuning: ModelTuning,
                backrest: BackrestPlates | None = None
                ) -> list[tuple[str, str, str, np.ndarray, np.ndarray]]:
    """Adds the contact model's restraint springs (a site pair and an affine actuator each);
    returns them as :attr:`SceneInfo.restraints`. A back restraint whose plate in
    ``backrest`` slides in-plane is restrained to that plate, else to the seat part."""
    sliding = {} if backrest is None else {p.name: p for p in backrest.plates if p.in_plane}
    out = []
    for spec in RESTRAINTS_OF[config.contact_model](config, tuning, layout):
        ref_parent, frame = (seat.base if spec.part == "pan" else seat.backrest), None
        if spec.point in sliding:  # a back point whose plate slides: restrained to the plate
            plate = sliding[spec.point]
            ref_parent = seat.backrest.find(f"./body[@name='{plate.name}']")
            frame = plate.loaded_frame  # the reference at FE's pose once the plate is loaded
        out.append(_restraint(actuator, bodies[spec.segment], ref_parent,
                              layout.frames[spec.segment], spec, frame))
    return out


def _restraint(actuator: ET.Element, body: ET.Element, ref_parent: ET.Element,
               fr: SegmentFrame, spec: RestraintSpec,
               frame: tuple[np.ndarray, np.ndarray] | None = None
               ) -> tuple[str, str, str, np.ndarray, np.ndarray]:
    """Adds one restraint: a site on the body and a reference site on the seat body
    ``ref_parent`` (its seat-frame origin and rotation ``frame``, None: the seat frame;
    shifted by ``spec.ref_shift`` along the axis) sharing a frame whose x is the axis, and an
    affine actuator along (or, in torsion, about) that x: force ``preload - k * length - c *
    velocity``."""
    site = restraint_site(spec.point, spec.axis_name)
    axis = spec.axis / np.linalg.norm(spec.axis)
    other = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e2 = np.cross(other, axis)
    e2 /= np.linalg.norm(e2)
    rot = np.column_stack([axis, e2, np.cross(axis, e2)])
    ET.SubElement(body, "site", name=site, pos=_fmt(fr.rot.T @ (spec.position - fr.pos)),
                  quat=_fmt(_quat(fr.rot.T @ rot)), size="0.006")
    # the reference site in its parent's frame: the seat's, or a backrest plate's (``frame``)
    parent_pos, parent_rot = (np.zeros(3), np.eye(3)) if frame is None else frame
    ET.SubElement(ref_parent, "site", name=f"{site}_ref",
                  pos=_fmt(parent_rot.T @ (spec.position + axis * spec.ref_shift - parent_pos)),
                  quat=_fmt(_quat(parent_rot.T @ rot)), size="0.006")
    actuator_name = restraint_actuator(spec.point, spec.axis_name)
    ET.SubElement(actuator, "general", name=actuator_name, site=site, refsite=f"{site}_ref",
                  gear="0 0 0 1 0 0" if spec.torsion else "1 0 0 0 0 0", gaintype="fixed",
                  gainprm="0", biastype="affine",
                  biasprm=f"{spec.preload:.9g} {-spec.stiffness:.9g} {-spec.damping:.9g}")
    return actuator_name, spec.part, site, axis.copy(), spec.position.copy()


def _control_actuators(actuator: ET.Element, layout: OccupantLayout,
                       control: PosturalControl) -> None:
    """Adds the postural control: a lagged PID on every hinge and the head-in-space PD."""
    lag = control.neural_lag_s
    for fr in layout.frames.values():
        for jname, jtype, _ in fr.joints:
            if jtype != "hinge":
                continue
            jc = control.joint(jname)
            ET.SubElement(actuator, "dcmotor", name=pid_actuator(jname), joint=jname, input="pos",
                          motorconst="1", resistance="1", inductance=f"0 {lag:.9g}",
                          controller=f"{jc.kp:.9g} {jc.ki:.9g} {jc.kd:.9g} 0 0 0")
    for k, axis in enumerate(AXES):
        gear = np.zeros(6)
        gear[3 + k] = 1.0
        ET.SubElement(actuator, "dcmotor", name=head_space_actuator(axis), site=HEAD_CTRL,
                      refsite=HEAD_SPACE_REF, gear=_fmt(gear), input="pos",
                      motorconst="1", resistance="1", inductance=f"0 {lag:.9g}",
                      controller=f"{control.head_kp:.9g} 0 {control.head_kd:.9g} 0 0 0")


# --- sensors ------------------------------------------------------------------------------

def _sensors(root: ET.Element, restraint_actuators: list[str]) -> None:
    """Adds the sensors: per segment site its acceleration and seat-frame position, per
    rotating segment its angular velocity, acceleration and seat-frame orientation, the
    seat's pose, the net contact force and torque on each seat part, and each restraint's
    force."""
    sensor = ET.SubElement(root, "sensor")
    for s in SEGMENTS_ALL:
        ET.SubElement(sensor, "framelinacc", name=sensor_name(s, ACC), objtype="site", objname=s)
    for s in SEGMENTS_ROT:
        ET.SubElement(sensor, "frameangvel", name=sensor_name(s, ANGVEL), objtype="site",
                      objname=s)
    for s in SEGMENTS_ROT:
        ET.SubElement(sensor, "frameangacc", name=sensor_name(s, ANGACC), objtype="site",
                      objname=s)
    for s in SEGMENTS_ROT:
        ET.SubElement(sensor, "framequat", name=sensor_name(s, QUAT), objtype="site", objname=s,
                      reftype="site", refname=SEAT_REF)
    for s in SEGMENTS_ALL:
        ET.SubElement(sensor, "framepos", name=sensor_name(s, POS), objtype="site", objname=s,
                      reftype="site", refname=SEAT_REF)
    ET.SubElement(sensor, "framequat", name=sensor_name(SEAT_BASE, QUAT), objtype="site",
                  objname=SEAT_REF)
    ET.SubElement(sensor, "framepos", name=sensor_name(SEAT_BASE, POS), objtype="site",
                  objname=SEAT_REF)
    for part in SEAT_PARTS:
        ET.SubElement(sensor, "contact", name=sensor_name(part, CONTACT), subtree1=OCCUPANT_ROOT,
                      subtree2=part, data="force torque pos", reduce="netforce")
    for name in restraint_actuators:
        ET.SubElement(sensor, "actuatorfrc", name=sensor_name(name, FORCE), actuator=name)


def export_scene(config: ModelConfig, path: str | Path) -> Path:
    """Write the generated MJCF of ``config`` to ``path`` (open it in ``python -m
    mujoco.viewer --mjcf=PATH``)."""
    path = Path(path)
    path.write_text(build_scene(config).xml)
    return path
