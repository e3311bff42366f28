"""The multibody backrest of ``MB_friction`` and ``MB_shear``: the FE foam under the back.

The virtual tests of :mod:`seatmodel.seat.indentation` give, for every back shape the FE
occupant rests on, the foam's contact normal, load and dynamic stiffness. The MB backrest puts
one cushion plate under each of those shapes:

- the plate's top face is the foam's tangent plane at the FE contact (its normal the contact
  normal: the backrest face, or the block's top edge where a shape rests on it), unloaded
  at the FE contact point moved out by the plate's deflection under the FE load, so that the
  MB occupant rests where the FE occupant does;
- a slide joint along the normal carries the foam's normal stiffness and damping, a hinge
  about the plate's up axis the foam's tilt (rotation about the vertical) stiffness and
  damping;
- where two shapes rest on the foam, the foam couples them, also in their contact planes (one
  shape's normal with the other's up direction, the two up and the two lateral directions):
  there each plate also slides up and laterally, and the foam's whole measured matrix over
  the plates' joints (normal, up, lateral, tilt of each) is carried by fixed tendons, one per
  mode of the stiffness matrix (its eigenvectors) and one per mode of the damping's
  off-diagonal part, the damping's diagonal staying on the joints (implicit in the Euler
  step). ``MB_shear``'s back restraints then hold the back to its plate, not to the backrest,
  and ``MB_friction``'s friction acts on a plate that yields in-plane as the foam does.

Plate positions follow the occupant: the body point under a shape is taken from the
occupant's own layout, and the FE occupant's sinking and the plate's deflection scale with
body mass (loads are proportional to it).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..mjcf import fmt, quat
from .indentation_table import PLATE_DIRECTIONS, contact_frame, patch_matrix, patch_values

_LATERAL = np.array([0.0, 1.0, 0.0])
#: Thickness (m) of a backrest plate and its half size up the contact plane.
PLATE_HALF_THICKNESS_M, PLATE_HALF_UP_M = 0.01, 0.05


@dataclass(frozen=True)
class PlateSpec:
    """One MB backrest plate under the contact shape ``shape``: body ``name``, its unloaded
    top-face centre ``surface_m`` and frame ``rot`` (columns up, -lateral, normal; seat
    frame), box half sizes ``half_m`` (m), the slide's stiffness (N/m) and damping (N.s/m)
    and the tilt hinge's (N.m/rad, N.m.s/rad) of its own (zero where the couplings carry
    them), whether it also slides up and laterally in its contact plane (``in_plane``; its
    in-plane joints' damping ``in_plane_damping``), and its top-face centre under the FE load
    ``loaded_m`` (the FE contact point)."""

    name: str
    shape: str
    surface_m: np.ndarray
    rot: np.ndarray
    half_m: np.ndarray
    normal_stiffness: float
    normal_damping: float
    tilt_stiffness: float
    tilt_damping: float
    in_plane: bool = False
    in_plane_damping: tuple[float, float] = (0.0, 0.0)
    loaded_m: np.ndarray | None = None

    @property
    def loaded_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The plate's frame (seat frame) under the FE load: at the FE contact point."""
        return (self.surface_m if self.loaded_m is None else self.loaded_m), self.rot


@dataclass(frozen=True)
class PlateCoupling:
    """A fixed tendon over plate joints ``joints`` with coefficients ``coefs``, with
    stiffness and damping (per unit tendon length): one mode of the foam's coupled stiffness
    or damping matrix over the plates' joints."""

    name: str
    joints: tuple[str, ...]
    coefs: tuple[float, ...]
    stiffness: float
    damping: float


@dataclass(frozen=True)
class BackrestPlates:
    plates: tuple[PlateSpec, ...]
    couplings: tuple[PlateCoupling, ...]


#: Joint name suffix of a plate's direction (:data:`PLATE_DIRECTIONS`).
JOINT_SUFFIX = {"normal": "tz", "up": "up", "lateral": "lat", "tilt": "tilt"}
#: Modes of a coupled matrix below this fraction of its largest are left out (rounding).
MODE_CUTOFF = 1e-9


def plate_name(shape: str) -> str:
    """The backrest plate (body and geom) under contact shape ``shape``."""
    return f"back_{shape}"


def _at_surface(matrix: np.ndarray, radii: list[float]) -> np.ndarray:
    """A matrix over the shapes' capsule centres (:data:`PLATE_DIRECTIONS` per shape) in the
    plates' joint coordinates: a plate tilting by t about its up axis at its top face moves
    the capsule centre a radius r out by r t laterally."""
    n = len(PLATE_DIRECTIONS)
    lever = np.eye(n * len(radii))
    for i, r in enumerate(radii):
        lever[n * i + PLATE_DIRECTIONS.index("lateral"), n * i + PLATE_DIRECTIONS.index("tilt")] = r
    out = lever.T @ matrix @ lever
    return 0.5 * (out + out.T)


def _modes(matrix: np.ndarray, negative: bool = False) -> list[tuple[float, np.ndarray]]:
    """A symmetric matrix as a sum of rank-one terms value * v v^T, v scaled to a largest
    coefficient of 1; negative values are left out unless ``negative``."""
    values, vectors = np.linalg.eigh(matrix)
    largest = np.max(np.abs(values))
    out = []
    for value, v in zip(values, vectors.T):
        if value > MODE_CUTOFF * largest or (negative and value < -MODE_CUTOFF * largest):
            scale = v[np.argmax(np.abs(v))]
            out.append((float(value * scale * scale), v / scale))
    return out


def _couplings(names: list[str], k: np.ndarray, c: np.ndarray) -> tuple[PlateCoupling, ...]:
    joints = tuple(f"{plate_name(n)}_{JOINT_SUFFIX[d]}" for n in names for d in PLATE_DIRECTIONS)
    out = []
    # the damping's diagonal stays on the joints (implicit under MuJoCo's Euler step: the
    # plate's tilt damping is c dt / I ~ 7 explicitly); the tendons carry the rest
    for kind, matrix in (("k", k), ("c", c - np.diag(np.diag(c)))):
        for i, (value, v) in enumerate(_modes(matrix, negative=kind == "c")):
            out.append(PlateCoupling(f"foam_{kind}{i}", joints, tuple(float(x) for x in v),
                                     value if kind == "k" else 0.0,
                                     value if kind == "c" else 0.0))
    return tuple(out)


def backrest_plates(posture: str, support: str, young_modulus_pa: float, layout,
                    mass_ratio: float = 1.0, table: dict | None = None) -> BackrestPlates:
    """The MB backrest of a configuration for the occupant ``layout`` (fitted to the seat)
    whose mass is ``mass_ratio`` times the reference body's; foam modulus in Pa."""
    values = patch_values(posture, support, young_modulus_pa, table)
    shapes = {c.name: c for c in layout.contacts}
    coupled = patch_matrix(posture, support, young_modulus_pa, table)
    n = len(PLATE_DIRECTIONS)
    if coupled is None:
        couplings, own = (), [(v.stiffness["normal"], v.damping["normal"], v.stiffness["tilt"],
                               v.damping["tilt"]) for v in values]
        deflections = [-v.load_n / v.stiffness["normal"] * v.normal for v in values]
    else:
        k, c = (_at_surface(m, [v.radius_m for v in values]) for m in coupled)
        couplings = _couplings([v.name for v in values], k, c)
        # the damping's diagonal on each plate's joints (the tendons carry the stiffness)
        damping = dict(zip(PLATE_DIRECTIONS, np.diag(c).reshape(len(values), n).T))
        own = [(0.0, damping["normal"][i], 0.0, damping["tilt"][i], damping["up"][i],
                damping["lateral"][i]) for i in range(len(values))]
        # the plates' static deflection under the shapes' loads (into the backrest) and the
        # in-plane forces the back carries on them
        force = np.zeros(n * len(values))
        for i, v in enumerate(values):
            force[n * i:n * i + 3] = [-v.load_n, -v.static_n["up"], -v.static_n["lateral"]]
        u = np.linalg.lstsq(k, force, rcond=None)[0].reshape(len(values), n)
        deflections = [ui[0] * v.normal + ui[1] * v.up + ui[2] * _LATERAL
                       for ui, v in zip(u, values)]
    plates = []
    for v, joint, deflection in zip(values, own, deflections):
        c = shapes[v.name]
        mid = c.p0 if c.p1 is None else 0.5 * (c.p0 + c.p1)
        body_point = mid - v.normal * c.radius
        # unloaded where the FE load leaves it at the FE contact point
        surface = body_point + mass_ratio * (v.shift_m - deflection)
        # the seat is the same for every occupant: plate sizes from the reference body's shape
        plates.append(PlateSpec(
            plate_name(v.name), v.name, surface, contact_frame(v.normal),
            np.array([PLATE_HALF_UP_M, v.half_length_m + v.radius_m, PLATE_HALF_THICKNESS_M]),
            *joint[:4], in_plane=coupled is not None, in_plane_damping=joint[4:],
            loaded_m=body_point + mass_ratio * v.shift_m))
    return BackrestPlates(tuple(plates), couplings)


def add_backrest_plates(parent: ET.Element, backrest: BackrestPlates,
                        plate_mass_kg: float, material: str | None = "seat") -> list[str]:
    """Adds the plates as bodies of ``parent`` (the seat's backrest body), their geoms of
    ``material``; returns their geom names, in the order of ``backrest.plates``."""
    names = []
    for p in backrest.plates:
        el = ET.SubElement(parent, "body", name=p.name, pos=fmt(p.surface_m),
                           quat=fmt(quat(p.rot)), gravcomp="1")
        ET.SubElement(el, "joint", name=f"{p.name}_tz", type="slide", axis="0 0 1",
                      stiffness=f"{p.normal_stiffness:.9g}", damping=f"{p.normal_damping:.9g}")
        if p.in_plane:  # local x is up, local y is -lateral
            for suffix, axis, damping in (("up", "1 0 0", p.in_plane_damping[0]),
                                          ("lat", "0 -1 0", p.in_plane_damping[1])):
                ET.SubElement(el, "joint", name=f"{p.name}_{suffix}", type="slide", axis=axis,
                              damping=f"{damping:.9g}")
            # the face tilts on a body of its own: the slides' body (which carries MB_shear's
            # back restraints) only translates, so the restraints keep their directions; the
            # plate's mass is shared by the two (the whole of it translates)
            _plate_inertial(el, p, 0.5 * plate_mass_kg)
            el = ET.SubElement(el, "body", name=f"{p.name}_face", pos="0 0 0", gravcomp="1")
        ET.SubElement(el, "joint", name=f"{p.name}_tilt", type="hinge", axis="1 0 0",
                      stiffness=f"{p.tilt_stiffness:.9g}", damping=f"{p.tilt_damping:.9g}")
        _plate_inertial(el, p, 0.5 * plate_mass_kg if p.in_plane else plate_mass_kg)
        look = {} if material is None else {"material": material}
        ET.SubElement(el, "geom", name=p.name, type="box", size=fmt(p.half_m),
                      pos=fmt([0.0, 0.0, -p.half_m[2]]), **look)
        names.append(p.name)
    return names


def _plate_inertial(body: ET.Element, p: PlateSpec, mass_kg: float) -> None:
    """The inertia of a plate of ``mass_kg``, a uniform box under its top face."""
    h = 2.0 * p.half_m
    inertia = mass_kg / 12.0 * np.array([h[1] ** 2 + h[2] ** 2, h[0] ** 2 + h[2] ** 2,
                                         h[0] ** 2 + h[1] ** 2])
    ET.SubElement(body, "inertial", pos=fmt([0.0, 0.0, -p.half_m[2]]), mass=f"{mass_kg:g}",
                  diaginertia=fmt(inertia))


def add_plate_couplings(root: ET.Element, backrest: BackrestPlates) -> None:
    """Adds the couplings of ``backrest`` as fixed tendons (a ``<tendon>`` section)."""
    if not backrest.couplings:
        return
    tendon = ET.SubElement(root, "tendon")
    for c in backrest.couplings:
        fixed = ET.SubElement(tendon, "fixed", name=c.name, stiffness=f"{c.stiffness:.9g}",
                              damping=f"{c.damping:.9g}")
        for joint, coef in zip(c.joints, c.coefs):
            ET.SubElement(fixed, "joint", joint=joint, coef=f"{coef:.9g}")
