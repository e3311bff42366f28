"""``MB_shear``'s point restraints: what they are, their values, and how parameters set them.

The paper's ``MB_shear`` replaces contact friction by 2D spring-damper point restraints in
the contact planes at the thighs, the pelvis and the back. Here each restraint starts from
the seat it stands in for (:func:`physical_values`, no fitting):

- thighs and pelvis: the pan cushion's shear, the pan's normal stiffness and damping times
  the foam's shear-to-normal ratio (:func:`seatmodel.seat.indentation_table.pan_shear`), shared as
  the pan's load is (0.225 per thigh, 0.55 the pelvis) — exactly ``FE``'s pan;
- back: the foam's in-plane dynamic stiffness and damping under the FE occupant's contact
  patch (the patch test), up the contact plane (``z``), laterally (``y``) and in torsion about
  the contact normal; where two shapes rest on the foam the back restraint acts on both, in
  the shares of the foam's stiffness.

``python -m seatmodel.reduction`` then identifies one factor per point, direction and
quantity from ``FE``'s responses (:data:`RECORD_FILE`): one set shared by every configuration,
and a set of its own for each configuration the shared one does not serve; the shipped default
of a restraint is its seat value times its factor (:func:`default_values`). The FMU parameters
``restraint.<point>.stiffness_<axis>`` and ``restraint.<point>.damping_<axis>`` override it;
their start value :data:`SHIPPED` (-1) means "the shipped value of this posture and backrest
height". ``restraint.stiffness`` / ``restraint.damping`` (the contract's first pair), when
not -1, set every translational restraint axis at every point to that one value.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Mapping

from .indentation_table import PAN_SHEAR_SHARES, pan_shear, patch_values

#: Start value of every restraint parameter: the shipped value for the configuration.
SHIPPED = -1.0
#: Restraint points of the contract and their directions (``torsion``: about the contact
#: normal, N.m/rad); pan points act along the pan's x and y, the back along its contact
#: plane's lateral (y) and up (z) directions.
DIRECTIONS: dict[str, tuple[str, ...]] = {"thigh": ("x", "y"), "pelvis": ("x", "y"),
                                          "back": ("y", "z", "torsion")}
#: The patch test's key of each back direction.
BACK_KEY = {"y": "lateral", "z": "up", "torsion": "torsion"}
#: Legacy pair (contract v1): one value for every translational axis at every point.
LEGACY = {"stiffness": "restraint.stiffness", "damping": "restraint.damping"}
#: Package data file recording the identification (``seatmodel.reduction``).
RECORD_FILE = "mb_shear_restraints.json"


def parameter_name(point: str, quantity: str, axis: str) -> str:
    """``restraint.<point>.<quantity>_<axis>``, quantity ``stiffness`` or ``damping``."""
    return f"restraint.{point}.{quantity}_{axis}"


#: Every per-point restraint parameter: (name, point, direction, quantity), contract order.
PARAMETERS: tuple[tuple[str, str, str, str], ...] = tuple(
    (parameter_name(point, q, axis), point, axis, q)
    for point, axes in DIRECTIONS.items() for axis in axes for q in ("stiffness", "damping"))
PARAMETER_NAMES: tuple[str, ...] = tuple(p[0] for p in PARAMETERS)


def physical_values(posture: str, support: str, tuning,
                    table: dict | None = None) -> dict[str, float]:
    """The seat's value of every restraint parameter (module doc), SI units."""
    out: dict[str, float] = {}
    shear = pan_shear(tuning.cushion_pan, table)
    share = dict(PAN_SHEAR_SHARES)
    for point in ("thigh", "pelvis"):
        s = share["pelvis" if point == "pelvis" else "thigh_l"]
        for axis in DIRECTIONS[point]:
            out[parameter_name(point, "stiffness", axis)] = shear[axis][0] * s
            out[parameter_name(point, "damping", axis)] = shear[axis][1] * s
    patch = patch_values(posture, support, tuning.foam_young_modulus_pa, table)
    for axis in DIRECTIONS["back"]:
        key = BACK_KEY[axis]
        out[parameter_name("back", "stiffness", axis)] = sum(p.stiffness[key] for p in patch)
        out[parameter_name("back", "damping", axis)] = sum(p.damping[key] for p in patch)
    return out


def back_shares(posture: str, support: str, tuning, table: dict | None = None
                ) -> dict[str, dict[str, tuple[float, float]]]:
    """Per back patch shape and direction its share of the back restraint's stiffness and
    damping (the foam's own distribution; shares sum to 1 per direction)."""
    patch = patch_values(posture, support, tuning.foam_young_modulus_pa, table)
    out: dict[str, dict[str, tuple[float, float]]] = {p.name: {} for p in patch}
    for axis in DIRECTIONS["back"]:
        key = BACK_KEY[axis]
        k = sum(p.stiffness[key] for p in patch)
        c = sum(p.damping[key] for p in patch)
        for p in patch:
            out[p.name][axis] = (p.stiffness[key] / k, p.damping[key] / c)
    return out


def load_record() -> dict:
    """The shipped record of the identification (``seatmodel.reduction``)."""
    path = resources.files("seatmodel").joinpath("data", "calibrated", RECORD_FILE)
    return json.loads(path.read_text())


def configuration_key(posture: str, support: str) -> str:
    """``"<posture>/<support>"``: how the record names a configuration."""
    return f"{posture}/{support}"


def factors(record: Mapping | None = None, posture: str | None = None,
            support: str | None = None) -> dict[str, float]:
    """The identified factor of every restraint parameter (1 where the record has none):
    the configuration's own where the record has them (``"configurations"``), else the
    shared set (``"factors"``)."""
    record = load_record() if record is None else record
    own = None
    if posture is not None and support is not None:
        own = record.get("configurations", {}).get(configuration_key(posture, support))
    found = (own if own is not None else record).get("factors", {})
    return {name: float(found.get(name, 1.0)) for name in PARAMETER_NAMES}


def default_values(posture: str, support: str, tuning, table: dict | None = None,
                   record: Mapping | None = None) -> dict[str, float]:
    """The shipped value of every restraint parameter: seat value times identified factor
    (:func:`factors` of this configuration), to the 9 significant digits the MJCF prints (so
    that a parameter set to its shipped value and the shipped model are the same model, in
    both runtimes)."""
    f = factors(record, posture, support)
    return {n: float(f"{v * f[n]:.9g}")
            for n, v in physical_values(posture, support, tuning, table).items()}


def resolve(values: Mapping[str, float], defaults: Mapping[str, float]) -> dict[str, float]:
    """Effective restraint values from parameter ``values`` (FMU names; :data:`SHIPPED` or
    missing: the default): a legacy value (``restraint.stiffness`` / ``restraint.damping``)
    that is not :data:`SHIPPED` applies to every translational direction at every point."""
    out = {}
    for name, _point, axis, quantity in PARAMETERS:
        legacy = float(values.get(LEGACY[quantity], SHIPPED))
        own = float(values.get(name, SHIPPED))
        if legacy != SHIPPED and axis != "torsion":
            out[name] = legacy
        elif own != SHIPPED:
            out[name] = own
        else:
            out[name] = float(defaults[name])
    return out
