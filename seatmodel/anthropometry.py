"""Segment masses, lengths and inertias of the 12-segment occupant (de Leva 1996).

Source: de Leva P., "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
J Biomech 29(9):1223-1230 (1996), Table 4 (male), as reproduced in
``shared/reference/deleva1996_male_segments.csv`` (status CONFIRMED, secondary). The numbers
below are copied from that table; the package does not read the reference folder at run time.

The 12 rigid segments and how they are formed from de Leva's segments:

====== ================ ===================================================================
 #      segment          formed from
====== ================ ===================================================================
 1      pelvis           lower trunk LPT (omphalion - mid hip joint centre)
 2      lumbar           middle trunk MPT (xiphoid - omphalion) less the viscera share
 3      viscera          abdominal viscera, VISCERA_SHARE of MPT (our assumption, as in the
                         lumped models' "lower torso (viscera)" mass)
 4      thorax           upper trunk UPT (suprasternale - xiphoid)
 5      neck             NECK_SHARE of de Leva's head (vertex - C7) mass (our assumption)
 6      head             the rest of the head
 7, 8   arm_l, arm_r     upper arm + forearm + hand (elbow held flexed, hands in the lap)
 9, 10  thigh_l, thigh_r thigh (hip joint centre - knee joint centre)
 11, 12 leg_l, leg_r     shank (knee - ankle joint centre) + foot
====== ================ ===================================================================

Masses scale linearly with body mass, lengths with stature, inertias with mass * length**2,
from the 73.0 kg / 1.741 m reference man of the table (mass fractions sum to 1).
"""

from __future__ import annotations

from dataclasses import dataclass

from .config import check_parameter

REF_STATURE_M = 1.741

#: de Leva 1996 Table 4, male: segment -> (length_m_ref, mass_frac, com_frac_from_first_endpoint,
#: r_sagittal, r_transverse, r_longitudinal) with radii of gyration as fractions of length.
DE_LEVA_MALE: dict[str, tuple[float, float, float, float, float, float]] = {
    "head": (0.2429, 0.0694, 0.5002, 0.303, 0.315, 0.261),          # vertex - C7 (head2)
    "upper_trunk": (0.1707, 0.1596, 0.2999, 0.716, 0.454, 0.659),   # suprasternale - xiphoid
    "middle_trunk": (0.2155, 0.1633, 0.4502, 0.482, 0.383, 0.468),  # xiphoid - omphalion
    "lower_trunk": (0.1457, 0.1117, 0.6115, 0.615, 0.551, 0.587),   # omphalion - mid hip JC
    "upper_arm": (0.2817, 0.0271, 0.5772, 0.285, 0.269, 0.158),
    "forearm": (0.2689, 0.0162, 0.4574, 0.276, 0.265, 0.121),
    "hand": (0.0862, 0.0061, 0.7900, 0.628, 0.513, 0.401),
    "thigh": (0.4222, 0.1416, 0.4095, 0.329, 0.329, 0.149),
    "shank": (0.4403, 0.0433, 0.4395, 0.251, 0.246, 0.102),          # knee JC - ankle JC
    "foot": (0.2581, 0.0137, 0.4415, 0.257, 0.245, 0.124),
}

VISCERA_SHARE = 0.40
"""Share of the middle-trunk mass carried by the viscera segment (assumption)."""
NECK_SHARE = 0.20
"""Share of de Leva's head-neck mass given to the neck segment (assumption)."""

SEGMENT_NAMES: tuple[str, ...] = (
    "pelvis", "lumbar", "viscera", "thorax", "neck", "head",
    "arm_l", "arm_r", "thigh_l", "thigh_r", "leg_l", "leg_r",
)


@dataclass(frozen=True)
class Segment:
    """Inertial data of one rigid segment.

    ``length_m`` is the segment's characteristic length along its long axis,
    ``com_frac`` the centre of mass position from its proximal end as a fraction of the
    length, ``inertia_kg_m2`` the principal moments (sagittal, transverse, longitudinal)
    about the centre of mass: sagittal is about the lateral (y) axis, transverse about the
    fore-aft (x) axis, longitudinal about the long axis.
    """

    name: str
    mass_kg: float
    length_m: float
    com_frac: float
    inertia_kg_m2: tuple[float, float, float]


@dataclass(frozen=True)
class Anthropometry:
    """An occupant of given body mass (kg) and stature (m)."""

    body_mass_kg: float = 75.0
    stature_m: float = 1.75

    def __post_init__(self) -> None:
        # the contract's ranges (body.mass, body.stature), by its one checker
        check_parameter("body.mass", self.body_mass_kg)
        check_parameter("body.stature", self.stature_m)

    @property
    def length_scale(self) -> float:
        """Stature relative to the reference man (-)."""
        return self.stature_m / REF_STATURE_M

    def _raw(self, key: str, mass_share: float = 1.0) -> Segment:
        length, frac, com, rs, rt, rl = DE_LEVA_MALE[key]
        mass = frac * mass_share * self.body_mass_kg
        length_m = length * self.length_scale
        inertia = tuple(mass * (r * length_m) ** 2 for r in (rs, rt, rl))
        return Segment(key, mass, length_m, com, inertia)  # type: ignore[arg-type]

    def segments(self) -> dict[str, Segment]:
        """The 12 segments keyed by :data:`SEGMENT_NAMES`."""
        head_neck = self._raw("head")
        mid = self._raw("middle_trunk")
        segs: dict[str, Segment] = {
            "pelvis": _renamed(self._raw("lower_trunk"), "pelvis"),
            "lumbar": _scaled(mid, "lumbar", 1.0 - VISCERA_SHARE),
            "viscera": _scaled(mid, "viscera", VISCERA_SHARE),
            "thorax": _renamed(self._raw("upper_trunk"), "thorax"),
            "neck": _scaled(head_neck, "neck", NECK_SHARE),
            "head": _scaled(head_neck, "head", 1.0 - NECK_SHARE),
        }
        arm = _combine("arm", [self._raw("upper_arm"), self._raw("forearm"), self._raw("hand")])
        leg = _combine("leg", [self._raw("shank"), self._raw("foot")])
        thigh = self._raw("thigh")
        for side in ("l", "r"):
            segs[f"arm_{side}"] = _renamed(arm, f"arm_{side}")
            segs[f"thigh_{side}"] = _renamed(thigh, f"thigh_{side}")
            segs[f"leg_{side}"] = _renamed(leg, f"leg_{side}")
        return {name: segs[name] for name in SEGMENT_NAMES}

    def total_mass_kg(self) -> float:
        """Sum of the segment masses (kg); equals ``body_mass_kg``."""
        return sum(s.mass_kg for s in self.segments().values())


def _renamed(seg: Segment, name: str) -> Segment:
    return Segment(name, seg.mass_kg, seg.length_m, seg.com_frac, seg.inertia_kg_m2)


def _scaled(seg: Segment, name: str, share: float) -> Segment:
    inertia = tuple(i * share for i in seg.inertia_kg_m2)
    return Segment(name, seg.mass_kg * share, seg.length_m, seg.com_frac, inertia)  # type: ignore[arg-type]


def _combine(name: str, parts: list[Segment]) -> Segment:
    """Lump segments into one (inertias summed about their own centres: an approximation
    adequate for limbs that move little)."""
    mass = sum(p.mass_kg for p in parts)
    length = sum(p.length_m for p in parts)
    inertia = tuple(sum(p.inertia_kg_m2[k] for p in parts) for k in range(3))
    return Segment(name, mass, length, 0.45, inertia)  # type: ignore[arg-type]
