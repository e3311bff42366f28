"""The seat's indentation table: the looked-up side of :mod:`seatmodel.seat.indentation`.

The virtual tests of the FE foam backrest (the rig in :mod:`seatmodel.seat.indentation`)
measure a table shipped as package data (:data:`TABLE_FILE`); the MB backrest
(:mod:`seatmodel.seat.backrest`), ``MB_shear``'s restraints (:mod:`seatmodel.seat.restraints`)
and the scene read it here: per posture and backrest height the patch shapes' stiffness and
damping per Pa of the foam's Young's modulus (:func:`patch_values`, :func:`patch_coupling`),
the FE occupant's static pan restraint state (:func:`pan_static`) and the pan's shear
(:func:`pan_shear`). A leaf: it imports no scene, simulator or occupant module, so that the
seat's models never import the rig that measures them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..names import RESTRAINT_POINTS

__all__ = ["PAN_SHEAR_SHARES", "PLATE_DIRECTIONS", "PROVISIONAL_ENTRY", "PROVISIONAL_RATIO",
           "PatchValues", "RATIO_REFERENCE", "STORED", "TABLE_FILE", "contact_frame",
           "load_table", "pan_shear", "pan_static", "patch_matrix", "patch_values",
           "shear_ratios", "table_entry"]


def contact_frame(normal: np.ndarray) -> np.ndarray:
    """Rotation whose columns are (up, -lateral, normal) of a contact plane with sagittal
    ``normal``: local z the normal, local x up the plane (as the backrest's frame)."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    lat = np.array([0.0, 1.0, 0.0])
    up = np.cross(-lat, n)
    return np.column_stack([up, -lat, n])


#: Package data file holding the measured table (see :func:`measure_table`).
TABLE_FILE = "seat_indentation.json"
#: Pan restraint points and the share of the pan's load each carries (the cushion plates'
#: shares: both buttock plates on the pelvis point, one thigh plate on each thigh point).
PAN_SHEAR_SHARES = tuple(zip((point for point, part in RESTRAINT_POINTS if part == "pan"),
                             (0.225, 0.225, 0.55)))
#: The configuration whose face contact gives the foam's shear-to-normal ratio of the pan.
RATIO_REFERENCE = ("erect", "high")
#: The directions of an MB backrest plate's joints: along the normal, up and lateral in the
#: contact plane, and the tilt about up.
PLATE_DIRECTIONS = ("normal", "up", "lateral", "tilt")
#: The patch test's keys stored per shape: stiffness and damping per direction.
STORED = ("normal", "tilt", "up", "lateral", "torsion")


def _key(posture: str, support: str) -> str:
    return f"{posture}/{support}"


def load_table() -> dict:
    """The measured table shipped with the package (JSON dict)."""
    return json.loads(resources.files("seatmodel").joinpath("data", TABLE_FILE).read_text())


def table_entry(posture: str, support: str, table: dict | None = None) -> dict:
    """The table's entry for ``posture`` and ``support``."""
    table = table or load_table()
    try:
        return table["entries"][_key(posture, support)]
    except KeyError:
        raise KeyError(f"no backrest entry for {posture} / {support} in {TABLE_FILE}; "
                       "run python -m seatmodel.seat.indentation") from None


@dataclass(frozen=True)
class PatchValues:
    """One patch shape's MB backrest and ``MB_shear`` restraint values at a foam modulus.

    ``stiffness`` and ``damping`` per :data:`STORED` key (N/m or N.m/rad, N.s/m or
    N.m.s/rad); ``normal``, ``up`` (seat frame); ``shift_m`` and ``body_point_m`` (reference
    body, seat frame); ``load_n``; ``static_n`` the foam's in-plane force on the shape at rest
    (``up``, ``lateral``, N); ``half_length_m`` and ``radius_m`` of the shape.
    """

    name: str
    load_n: float
    normal: np.ndarray
    up: np.ndarray
    body_point_m: np.ndarray
    shift_m: np.ndarray
    stiffness: dict
    damping: dict
    static_n: dict
    half_length_m: float
    radius_m: float


def patch_values(posture: str, support: str, young_modulus_pa: float,
                 table: dict | None = None) -> list[PatchValues]:
    """The patch shapes of a configuration with stiffness and damping scaled to
    ``young_modulus_pa`` (Pa): both are proportional to the modulus (linear foam)."""
    e = table_entry(posture, support, table)
    out = []
    for name, s in e["shapes"].items():
        out.append(PatchValues(
            name=name, load_n=s["load_n"], normal=np.array(s["normal"]), up=np.array(s["up"]),
            body_point_m=np.array(s["body_point_m"]), shift_m=np.array(s["shift_m"]),
            stiffness={k: v * young_modulus_pa for k, v in s["stiffness_per_pa"].items()},
            damping={k: v * young_modulus_pa for k, v in s["damping_per_pa"].items()},
            static_n=dict(s["static_n"]), half_length_m=s["half_length_m"],
            radius_m=s["radius_m"]))
    return out


def patch_matrix(posture: str, support: str, young_modulus_pa: float, table: dict | None = None
                 ) -> tuple[np.ndarray, np.ndarray] | None:
    """Where two or more shapes rest on the foam, the foam's whole stiffness and damping
    matrices over the shapes (in :func:`patch_values`' order) and :data:`PLATE_DIRECTIONS`
    (N/m, N/rad, N.m/rad; N.s/m ...), at the shapes' capsule centres, scaled to
    ``young_modulus_pa``; else None."""
    coupled = table_entry(posture, support, table).get("coupled")
    if coupled is None:
        return None
    if tuple(coupled["directions"]) != PLATE_DIRECTIONS:
        raise ValueError(f"the table's coupled directions {coupled['directions']} are not "
                         f"{PLATE_DIRECTIONS}: regenerate it "
                         "(python -m seatmodel.seat.indentation)")
    return (np.array(coupled["stiffness_per_pa"]) * young_modulus_pa,
            np.array(coupled["damping_per_pa"]) * young_modulus_pa)


def pan_static(posture: str, support: str, table: dict | None = None) -> dict:
    """FE's static pan restraint state of the reference occupant: ``"<point>_<axis>"`` ->
    (force on the occupant along the axis N, restraint length m)."""
    return {k: tuple(v) for k, v in table_entry(posture, support, table)["pan_static"].items()}


def floor_static(posture: str, support: str, table: dict | None = None) -> dict:
    """FE's static floor load on the reference occupant's feet: foot geom -> (F_x, F_y)
    (N, seat frame; :func:`seatmodel.seat.indentation.floor_static`)."""
    return {k: tuple(v) for k, v in table_entry(posture, support, table)["floor_static"].items()}


def shear_ratios(table: dict | None = None) -> dict[str, float]:
    """The foam's shear-to-normal stiffness ratio under a face contact (the patch of
    :data:`RATIO_REFERENCE`): ``x`` up the face, ``y`` lateral."""
    e = table_entry(*RATIO_REFERENCE, table)
    shapes = e["shapes"].values()
    normal = sum(s["stiffness_per_pa"]["normal"] for s in shapes)
    return {"x": sum(s["stiffness_per_pa"]["up"] for s in shapes) / normal,
            "y": sum(s["stiffness_per_pa"]["lateral"] for s in shapes) / normal}


def pan_shear(cushion_pan: tuple[float, float],
              table: dict | None = None) -> dict[str, tuple[float, float]]:
    """Shear stiffness (N/m) and damping (N.s/m) of the pan cushion per pan axis (``x`` fore-
    aft, ``y`` lateral), totals over the pan: the pan's normal stiffness and damping times the
    foam's shear-to-normal ratio (:func:`shear_ratios`). The pan cushion is the same foam; the
    foam's damping is stiffness-proportional, so the ratio applies to both."""
    k, c = cushion_pan
    return {axis: (k * r, c * r) for axis, r in shear_ratios(table).items()}


#: Shear-to-normal ratio of the first FE occupant when no table exists yet (a bonded block
#: is a few times softer in shear than in compression); the fixed point forgets it.
PROVISIONAL_RATIO = 1.0 / 3.0
PROVISIONAL_ENTRY = {"shapes": {"provisional": {"stiffness_per_pa": {
    "normal": 1.0, "up": PROVISIONAL_RATIO, "lateral": PROVISIONAL_RATIO}}}}
