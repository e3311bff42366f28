"""Occupant geometry: the 12-segment body in its sitting posture, in seat coordinates.

:func:`occupant_layout` places every segment frame, centre of mass, contact shape and
measurement point in the seat frame at t = 0 (x forward, y left, z up, origin at the seat
reference point). The MJCF writer (:mod:`seatmodel.scene`) turns this layout into bodies,
joints and geoms; keeping the geometry here, as plain numbers, lets the seat be fitted to
the body and tests check it without MuJoCo.

Segment frames: the origin sits at the segment's proximal joint; local z runs along the
segment (upwards for the axial segments, hip-to-knee for thighs, knee-to-ankle for legs);
local y is lateral (left). Joints are named ``<joint>_<axis>`` with the axis in the
segment's local frame (``l5_ry`` is lumbar flexion-extension, ``l5_rx`` lateral bending);
each segment's joints are those of :data:`seatmodel.names.SEGMENT_JOINTS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .anthropometry import Anthropometry, Segment
from .names import SEGMENT_JOINTS, SIDES, joint_dof


@dataclass(frozen=True)
class PostureGeometry:
    """Segment inclinations of a sitting posture (degrees).

    Axial tilts are measured from vertical, positive when the segment's top leans back;
    ``thigh_elevation_deg`` is the thigh's rise above horizontal from hip to knee,
    ``shank_angle_deg`` the lower leg's forward inclination from vertical (foot ahead of
    the knee).
    """

    pelvis_tilt_deg: float
    lumbar_tilt_deg: float
    thorax_tilt_deg: float
    neck_tilt_deg: float
    head_tilt_deg: float
    thigh_elevation_deg: float = 12.0
    shank_angle_deg: float = 28.0


POSTURES: dict[str, PostureGeometry] = {
    # erect: pelvis upright-ish, lumbar lordosis kept, back parallel to a 22 deg backrest
    "erect": PostureGeometry(pelvis_tilt_deg=20.0, lumbar_tilt_deg=22.0, thorax_tilt_deg=20.0,
                             neck_tilt_deg=0.0, head_tilt_deg=-5.0),
    # slouched: pelvis rolled back, lumbar spine flexed (kyphotic), head brought forward
    "slouched": PostureGeometry(pelvis_tilt_deg=38.0, lumbar_tilt_deg=30.0,
                                thorax_tilt_deg=16.0, neck_tilt_deg=-12.0,
                                head_tilt_deg=-10.0),
}


@dataclass
class ContactShape:
    """A collision shape: MJCF geom type, size (m), centre and long-axis end points (seat
    coordinates, m). ``surface`` names the seat part it touches."""

    name: str
    kind: str  # "sphere" | "capsule"
    radius: float
    p0: np.ndarray
    p1: np.ndarray | None
    surface: str  # "pan" | "backrest" | "floor"


@dataclass
class SegmentFrame:
    """Pose and inertial data of one segment at t = 0 (seat coordinates)."""

    name: str
    parent: str | None
    pos: np.ndarray
    rot: np.ndarray  # 3x3, columns = local axes in seat coordinates
    segment: Segment
    com: np.ndarray
    joints: tuple[tuple[str, str, np.ndarray], ...]  # (name, "hinge"|"slide", local axis)
    visual: list[tuple[str, float, np.ndarray, np.ndarray]] = field(default_factory=list)


@dataclass
class OccupantLayout:
    frames: dict[str, SegmentFrame]
    contacts: list[ContactShape]
    sites: dict[str, tuple[str, np.ndarray]]  # name -> (segment, seat coordinates)

    def translate(self, shift: np.ndarray) -> None:
        """Move the whole occupant by ``shift`` (m, seat coordinates)."""
        for fr in self.frames.values():
            fr.pos = fr.pos + shift
            fr.com = fr.com + shift
            fr.visual = [(k, r, a + shift, b + shift) for k, r, a, b in fr.visual]
        for c in self.contacts:
            c.p0 = c.p0 + shift
            if c.p1 is not None:
                c.p1 = c.p1 + shift
        self.sites = {n: (s, p + shift) for n, (s, p) in self.sites.items()}


def _joints(segment: str) -> tuple[tuple[str, str, np.ndarray], ...]:
    """(name, "hinge"|"slide", local axis) of the joints of ``segment`` (the table of names)."""
    out = []
    for name in SEGMENT_JOINTS[segment]:
        kind, axis = joint_dof(name)
        out.append((name, kind, np.eye(3)[axis]))
    return tuple(out)


def rot_y(angle_rad: float) -> np.ndarray:
    """Rotation matrix about y (right-handed)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _axial_rot(tilt_deg: float) -> np.ndarray:
    # local z leans back (towards -x) by tilt: rotation about y by -tilt
    return rot_y(-math.radians(tilt_deg))


def occupant_layout(anthro: Anthropometry, posture: PostureGeometry) -> OccupantLayout:
    """Layout of the occupant with the mid hip joint centre at the origin."""
    s = anthro.length_scale
    seg = anthro.segments()
    frames: dict[str, SegmentFrame] = {}
    contacts: list[ContactShape] = []
    sites: dict[str, tuple[str, np.ndarray]] = {}

    def local(fr_rot: np.ndarray, origin: np.ndarray, v) -> np.ndarray:
        return origin + fr_rot @ np.asarray(v, float)

    # pelvis: origin at mid hip joint centre, long axis hip -> omphalion
    r_p = _axial_rot(posture.pelvis_tilt_deg)
    o_p = np.zeros(3)
    len_p = seg["pelvis"].length_m
    frames["pelvis"] = SegmentFrame(
        "pelvis", None, o_p, r_p, seg["pelvis"],
        local(r_p, o_p, [-0.01 * s, 0, (1 - seg["pelvis"].com_frac) * len_p]),
        joints=_joints("pelvis"))
    for side, sy in zip(SIDES, (1.0, -1.0)):
        contacts.append(ContactShape(f"buttock_{side}", "sphere", 0.060 * s,
                                     local(r_p, o_p, [-0.035 * s, sy * 0.055 * s, -0.030 * s]),
                                     None, "pan"))
    contacts.append(ContactShape("sacrum", "capsule", 0.045 * s,
                                 local(r_p, o_p, [-0.105 * s, 0.06 * s, 0.07 * s]),
                                 local(r_p, o_p, [-0.105 * s, -0.06 * s, 0.07 * s]), "backrest"))
    sites["pelvis"] = ("pelvis", local(r_p, o_p, [-0.10 * s, 0, 0.06 * s]))  # sacrum
    frames["pelvis"].visual.append(("capsule", 0.11 * s, local(r_p, o_p, [-0.02 * s, 0.07 * s, 0.05 * s]),
                                    local(r_p, o_p, [-0.02 * s, -0.07 * s, 0.05 * s])))

    # lumbar: origin at the spine behind the omphalion
    r_l = _axial_rot(posture.lumbar_tilt_deg)
    o_l = local(r_p, o_p, [-0.05 * s, 0, len_p])
    len_l = seg["lumbar"].length_m
    frames["lumbar"] = SegmentFrame(
        "lumbar", "pelvis", o_l, r_l, seg["lumbar"],
        local(r_l, o_l, [0.03 * s, 0, 0.55 * len_l]),
        joints=_joints("lumbar"))
    frames["lumbar"].visual.append(("capsule", 0.10 * s, local(r_l, o_l, [0.02 * s, 0, 0.05 * s]),
                                    local(r_l, o_l, [0.02 * s, 0, len_l - 0.03 * s])))
    contacts.append(ContactShape("lumbar_back", "capsule", 0.050 * s,
                                 local(r_l, o_l, [-0.065 * s, 0.07 * s, 0.5 * len_l]),
                                 local(r_l, o_l, [-0.065 * s, -0.07 * s, 0.5 * len_l]), "backrest"))

    # viscera: rides on a slide along the lumbar axis, in front of the spine
    o_v = local(r_l, o_l, [0.06 * s, 0, 0.45 * len_l])
    frames["viscera"] = SegmentFrame("viscera", "lumbar", o_v, r_l, seg["viscera"], o_v.copy(),
                                     joints=_joints("viscera"))
    frames["viscera"].visual.append(("sphere", 0.07 * s, o_v, o_v))

    # thorax: xiphoid level to C7/T1
    r_t = _axial_rot(posture.thorax_tilt_deg)
    o_t = local(r_l, o_l, [0, 0, len_l])
    len_t = 0.2421 * s  # de Leva UPT2: C7 - xiphoid
    frames["thorax"] = SegmentFrame(
        "thorax", "lumbar", o_t, r_t, seg["thorax"],
        local(r_t, o_t, [0.04 * s, 0, 0.49 * len_t]),
        joints=_joints("thorax"))
    frames["thorax"].visual.append(("capsule", 0.13 * s, local(r_t, o_t, [0.03 * s, 0, 0.06 * s]),
                                    local(r_t, o_t, [0.01 * s, 0, len_t - 0.07 * s])))
    contacts.append(ContactShape("midback", "capsule", 0.055 * s,
                                 local(r_t, o_t, [-0.075 * s, 0.08 * s, 0.15 * len_t]),
                                 local(r_t, o_t, [-0.075 * s, -0.08 * s, 0.15 * len_t]), "backrest"))
    contacts.append(ContactShape("upperback", "capsule", 0.060 * s,
                                 local(r_t, o_t, [-0.080 * s, 0.09 * s, 0.62 * len_t]),
                                 local(r_t, o_t, [-0.080 * s, -0.09 * s, 0.62 * len_t]), "backrest"))
    sites["trunk"] = ("thorax", local(r_t, o_t, [0, 0, len_t]))  # T1 level

    # neck (C7/T1 to C0/C1) and head
    r_n = _axial_rot(posture.neck_tilt_deg)
    o_n = local(r_t, o_t, [0, 0, len_t])
    len_n = 0.09 * s
    frames["neck"] = SegmentFrame("neck", "thorax", o_n, r_n, seg["neck"],
                                  local(r_n, o_n, [0, 0, 0.5 * len_n]),
                                  joints=_joints("neck"))
    frames["neck"].visual.append(("capsule", 0.045 * s, o_n, local(r_n, o_n, [0, 0, len_n])))
    r_h = _axial_rot(posture.head_tilt_deg)
    o_h = local(r_n, o_n, [0, 0, len_n])
    head_com = local(r_h, o_h, [0.025 * s, 0, 0.055 * s])
    frames["head"] = SegmentFrame("head", "neck", o_h, r_h, seg["head"], head_com,
                                  joints=_joints("head"))
    frames["head"].visual.append(("sphere", 0.095 * s, head_com, head_com))
    sites["head"] = ("head", head_com)

    # arms: shoulder at the top of the thorax, hands resting on the thighs
    for side, sy in zip(SIDES, (1.0, -1.0)):
        sh = local(r_t, o_t, [-0.01 * s, sy * 0.175 * s, len_t - 0.04 * s])
        elbow = sh + 0.2817 * s * np.array([math.sin(math.radians(10)), 0.0,
                                            -math.cos(math.radians(10))])
        hand = elbow + (0.2689 + 0.05) * s * np.array([math.cos(math.radians(15)),
                                                       -sy * 0.12, -math.sin(math.radians(15))])
        m_ua, m_fa = 0.0271, 0.0162 + 0.0061
        com = (m_ua * (sh + 0.577 * (elbow - sh)) + m_fa * (elbow + 0.5 * (hand - elbow))) \
            / (m_ua + m_fa)
        frames[f"arm_{side}"] = SegmentFrame(
            f"arm_{side}", "thorax", sh, np.eye(3), seg[f"arm_{side}"], com,
            joints=_joints(f"arm_{side}"))
        frames[f"arm_{side}"].visual += [("capsule", 0.04 * s, sh, elbow),
                                         ("capsule", 0.035 * s, elbow, hand)]

    # legs
    th_el = math.radians(posture.thigh_elevation_deg)
    d_thigh = np.array([math.cos(th_el), 0.0, math.sin(th_el)])
    r_th = rot_y(math.pi / 2 - th_el)  # local z along d_thigh, local x pointing down
    sh_a = math.radians(posture.shank_angle_deg)
    d_shank = np.array([math.sin(sh_a), 0.0, -math.cos(sh_a)])
    r_sh = rot_y(math.pi - sh_a)
    for side, sy in zip(SIDES, (1.0, -1.0)):
        hip = o_p + np.array([0.0, sy * 0.085 * s, 0.0])
        len_th = seg[f"thigh_{side}"].length_m
        frames[f"thigh_{side}"] = SegmentFrame(
            f"thigh_{side}", "pelvis", hip, r_th, seg[f"thigh_{side}"],
            hip + seg[f"thigh_{side}"].com_frac * len_th * d_thigh,
            joints=_joints(f"thigh_{side}"))
        under = r_th @ np.array([0.012 * s, 0, 0])  # capsule slightly below the femur
        contacts.append(ContactShape(f"thigh_{side}", "capsule", 0.070 * s,
                                     hip + 0.25 * len_th * d_thigh + under,
                                     hip + 0.80 * len_th * d_thigh + under, "pan"))
        frames[f"thigh_{side}"].visual.append(("capsule", 0.075 * s, hip, hip + len_th * d_thigh))
        knee = hip + len_th * d_thigh
        sites[f"knee_{side}"] = (f"thigh_{side}", knee)
        len_sh = 0.4403 * s
        ankle = knee + len_sh * d_shank
        m_sh, m_ft = 0.0433, 0.0137
        com = (m_sh * (knee + 0.44 * len_sh * d_shank)
               + m_ft * (ankle + np.array([0.06 * s, 0, -0.04 * s]))) / (m_sh + m_ft)
        frames[f"leg_{side}"] = SegmentFrame(
            f"leg_{side}", f"thigh_{side}", knee, r_sh, seg[f"leg_{side}"], com,
            joints=_joints(f"leg_{side}"))
        heel = ankle + np.array([-0.04 * s, 0, -0.055 * s])
        toe = ankle + np.array([0.15 * s, 0, -0.055 * s])
        contacts.append(ContactShape(f"foot_{side}", "capsule", 0.03 * s, heel, toe, "floor"))
        frames[f"leg_{side}"].visual.append(("capsule", 0.05 * s, knee, ankle))
    return OccupantLayout(frames, contacts, sites)


def lowest_along(contacts: list[ContactShape], normal: np.ndarray, surface: str) -> float:
    """Smallest signed distance along ``normal`` of the shapes touching ``surface``:
    min over shapes of (normal . centre - radius) (m)."""
    vals = []
    for c in contacts:
        if c.surface != surface:
            continue
        pts = [c.p0] if c.p1 is None else [c.p0, c.p1]
        vals.append(min(float(normal @ p) for p in pts) - c.radius)
    return min(vals)
