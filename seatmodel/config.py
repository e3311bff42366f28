"""Model configuration: the FMU/API parameters checked and turned into a frozen dataclass.

Parameter names, units, ranges and defaults are those of the contract
(:data:`seatmodel.interface.PARAMETERS`). :func:`model_config` is the one place where a user's
parameter dictionary is validated, for the Python API and the FMU alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

from .interface import PARAMETER_BY_NAME, enum_name

CONTACT_MODELS = ("MB_friction", "MB_shear", "FE")
POSTURES = ("erect", "slouched")
BACKREST_SUPPORTS = ("low", "middle", "high")


@dataclass(frozen=True)
class ModelConfig:
    """Everything that selects and sizes one occupant-on-seat model.

    Attributes carry SI units: ``body_mass_kg`` (kg), ``stature_m`` (m), ``friction`` (-),
    ``restraint_stiffness_n_per_m`` (N/m), ``restraint_damping_n_s_per_m`` (N.s/m),
    ``timestep_s`` (s). ``rigid`` is a test-only switch: joints locked and contacts made
    stiff, for the rigid-body limit.
    """

    contact_model: str = "MB_shear"
    posture: str = "erect"
    backrest_support: str = "high"
    body_mass_kg: float = 75.0
    stature_m: float = 1.75
    friction: float = 1.2
    restraint_stiffness_n_per_m: float = 8000.0
    restraint_damping_n_s_per_m: float = 300.0
    timestep_s: float = 0.001
    rigid: bool = field(default=False)

    def __post_init__(self) -> None:
        for attr, allowed in (("contact_model", CONTACT_MODELS), ("posture", POSTURES),
                              ("backrest_support", BACKREST_SUPPORTS)):
            if getattr(self, attr) not in allowed:
                raise ValueError(f"unknown {attr} {getattr(self, attr)!r}; allowed: "
                                 f"{', '.join(allowed)}")


_FIELD_OF = {
    "body.mass": "body_mass_kg",
    "body.stature": "stature_m",
    "contact.friction": "friction",
    "restraint.stiffness": "restraint_stiffness_n_per_m",
    "restraint.damping": "restraint_damping_n_s_per_m",
    "solver.dt": "timestep_s",
}
_ENUM_OF = {"contact_model": "ContactModel", "posture": "Posture",
            "backrest_support": "BackrestSupport"}


def model_config(parameters: Mapping[str, object] | None = None,
                 contact_model: str | int | None = None, *, rigid: bool = False) -> ModelConfig:
    """Check FMU-named ``parameters`` and return the :class:`ModelConfig`.

    Enumerations accept the item name (``"MB_shear"``) or its value (``2``). Raises
    ``ValueError`` naming the parameter for an unknown name, a non-finite value, or a value
    outside the parameter's min/max.
    """
    params = dict(parameters or {})
    if contact_model is not None:
        if "contact_model" in params and params["contact_model"] != contact_model:
            raise ValueError("contact_model given twice with different values")
        params["contact_model"] = contact_model
    kwargs: dict[str, object] = {"rigid": rigid}
    for name, value in params.items():
        var = PARAMETER_BY_NAME.get(name)
        if var is None:
            raise ValueError(f"unknown parameter {name!r}; known: "
                             f"{', '.join(PARAMETER_BY_NAME)}")
        if name in _ENUM_OF:
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if not isinstance(value, (str, int)) or isinstance(value, bool):
                raise ValueError(f"parameter {name!r} must be an item name or value, "
                                 f"got {value!r}")
            try:
                kwargs[name] = enum_name(_ENUM_OF[name], value)
            except ValueError as exc:
                raise ValueError(f"parameter {name!r}: {exc}") from None
            continue
        try:
            x = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ValueError(f"parameter {name!r} must be a number, got {value!r}") from None
        if not math.isfinite(x):
            raise ValueError(f"parameter {name!r} must be finite, got {x}")
        if not (var.min <= x <= var.max):  # type: ignore[operator]
            raise ValueError(f"parameter {name!r} = {x} {var.unit} is outside its range "
                             f"[{var.min}, {var.max}]")
        kwargs[_FIELD_OF[name]] = x
    return ModelConfig(**kwargs)  # type: ignore[arg-type]
