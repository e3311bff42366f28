"""Model configuration: the FMU/API parameters checked and turned into a frozen dataclass.

Parameter names, units, ranges, defaults and enumeration items are those of the contract
(:data:`seatmodel.interface.PARAMETERS`; enumeration items from :mod:`seatmodel.names`),
read from those tables and written nowhere else. A parameter value is checked by the FMU's C
core (its ``config.h`` holds the same table's min/max): :func:`check_parameter` passes it
there, and :func:`model_config` (the Python API's parameter dictionaries) and
:class:`ModelConfig` itself (however it is made) apply it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from .interface import PARAMETER_BY_NAME, enum_name
from .names import BACKREST_SUPPORTS, CONTACT_MODELS, ENUMERATION_ITEMS, POSTURES

__all__ = ["BACKREST_SUPPORTS", "CONTACT_MODELS", "FIELD_OF", "ModelConfig", "POSTURES",
           "check_parameter", "model_config"]
FIELD_OF = {
    "contact_model": "contact_model",
    "posture": "posture",
    "backrest_support": "backrest_support",
    "body.mass": "body_mass_kg",
    "body.stature": "stature_m",
    "contact.friction": "friction",
    "restraint.stiffness": "restraint_stiffness_n_per_m",
    "restraint.damping": "restraint_damping_n_s_per_m",
    "solver.dt": "timestep_s",
}
FIELD_OF.update({name: name.replace(".", "_") for name in PARAMETER_BY_NAME
                 if name.startswith("restraint.") and name.count(".") == 2})
"""FMU parameter name -> :class:`ModelConfig` field (the per-point restraints
``restraint.<point>.<quantity>_<axis>`` -> ``restraint_<point>_<quantity>_<axis>``)."""


def check_parameter(name: str, value: object) -> str | float:
    """Check one FMU-named parameter; return its value as :class:`ModelConfig` holds it (an
    enumeration's item name, a float).

    Enumerations accept the item name (``"MB_shear"``) or its value (``2``). What a value may
    be is the FMU's C core's check (:func:`seatmodel.core.check_parameter`: the same words as
    the FMU's log); here only what C does not see: the parameter's name, a value's Python
    type and an enumeration's item names. Raises ``ValueError`` naming the parameter.
    """
    from .core import check_parameter as core_check  # noqa: PLC0415 - loads the core

    var = PARAMETER_BY_NAME.get(name)
    if var is None:
        raise ValueError(f"unknown parameter {name!r}; known: {', '.join(PARAMETER_BY_NAME)}")
    if var.kind == "Enumeration":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, (str, int)) or isinstance(value, bool):
            raise ValueError(f"parameter {name!r} must be an item name or value, got {value!r}")
        if isinstance(value, str):
            try:
                return enum_name(var.declared_type, value)  # type: ignore[arg-type]
            except ValueError as exc:
                raise ValueError(f"parameter {name!r}: {exc}") from None
        core_check(name, float(value))
        return enum_name(var.declared_type, value)  # type: ignore[arg-type]
    if isinstance(value, bool):
        raise ValueError(f"parameter {name!r} must be a number, got {value!r}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"parameter {name!r} must be a number, got {value!r}") from None
    core_check(name, x)
    return x


def _default(name: str) -> str | float:
    """The contract's start value (valid by the contract: the FMU starts there)."""
    var = PARAMETER_BY_NAME[name]
    if var.kind == "Enumeration":
        return enum_name(var.declared_type, var.start)  # type: ignore[arg-type]
    return float(var.start)  # type: ignore[arg-type]


@dataclass(frozen=True)
class ModelConfig:
    """Everything that selects and sizes one occupant-on-seat model.

    Attributes carry SI units: ``body_mass_kg`` (kg), ``stature_m`` (m), ``friction`` (-),
    ``restraint_stiffness_n_per_m`` (N/m), ``restraint_damping_n_s_per_m`` (N.s/m),
    ``timestep_s`` (s), and MB_shear's per-point restraints ``restraint_<point>_<quantity>_
    <axis>`` (N/m, N.s/m; torsion N.m/rad, N.m.s/rad). The restraint values default to -1:
    the shipped value of the configuration (:mod:`seatmodel.seat.restraints`). Defaults and
    ranges are the contract's (:data:`FIELD_OF` maps the FMU names); a value outside raises
    ``ValueError``.
    """

    contact_model: str = _default("contact_model")  # type: ignore[assignment]
    posture: str = _default("posture")  # type: ignore[assignment]
    backrest_support: str = _default("backrest_support")  # type: ignore[assignment]
    body_mass_kg: float = _default("body.mass")  # type: ignore[assignment]
    stature_m: float = _default("body.stature")  # type: ignore[assignment]
    friction: float = _default("contact.friction")  # type: ignore[assignment]
    restraint_stiffness_n_per_m: float = _default("restraint.stiffness")  # type: ignore[assignment]
    restraint_damping_n_s_per_m: float = _default("restraint.damping")  # type: ignore[assignment]
    timestep_s: float = _default("solver.dt")  # type: ignore[assignment]
    restraint_thigh_stiffness_x: float = _default("restraint.thigh.stiffness_x")  # type: ignore[assignment]
    restraint_thigh_damping_x: float = _default("restraint.thigh.damping_x")  # type: ignore[assignment]
    restraint_thigh_stiffness_y: float = _default("restraint.thigh.stiffness_y")  # type: ignore[assignment]
    restraint_thigh_damping_y: float = _default("restraint.thigh.damping_y")  # type: ignore[assignment]
    restraint_pelvis_stiffness_x: float = _default("restraint.pelvis.stiffness_x")  # type: ignore[assignment]
    restraint_pelvis_damping_x: float = _default("restraint.pelvis.damping_x")  # type: ignore[assignment]
    restraint_pelvis_stiffness_y: float = _default("restraint.pelvis.stiffness_y")  # type: ignore[assignment]
    restraint_pelvis_damping_y: float = _default("restraint.pelvis.damping_y")  # type: ignore[assignment]
    restraint_back_stiffness_y: float = _default("restraint.back.stiffness_y")  # type: ignore[assignment]
    restraint_back_damping_y: float = _default("restraint.back.damping_y")  # type: ignore[assignment]
    restraint_back_stiffness_z: float = _default("restraint.back.stiffness_z")  # type: ignore[assignment]
    restraint_back_damping_z: float = _default("restraint.back.damping_z")  # type: ignore[assignment]
    restraint_back_stiffness_torsion: float = _default("restraint.back.stiffness_torsion")  # type: ignore[assignment]
    restraint_back_damping_torsion: float = _default("restraint.back.damping_torsion")  # type: ignore[assignment]

    def __post_init__(self) -> None:
        for name, attr in FIELD_OF.items():
            value = getattr(self, attr)
            items = ENUMERATION_ITEMS.get(PARAMETER_BY_NAME[name].declared_type or "")
            if items is not None and value not in items:
                raise ValueError(f"unknown {attr} {value!r}; allowed: {', '.join(items)}")
            check_parameter(name, value)


    def restraint_parameters(self) -> dict[str, float]:
        """The restraint parameters (FMU names, :data:`~seatmodel.interface.SHIPPED_VALUE`
        where not set): input of :func:`seatmodel.seat.restraints.resolve`."""
        return {name: float(getattr(self, attr)) for name, attr in FIELD_OF.items()
                if name.startswith("restraint.")}


def model_config(parameters: Mapping[str, object] | None = None,
                 contact_model: str | int | None = None) -> ModelConfig:
    """Check FMU-named ``parameters`` (:func:`check_parameter`) and return the
    :class:`ModelConfig`. ``contact_model``, if given, is the ``contact_model`` parameter
    (``ValueError`` if ``parameters`` has another)."""
    params = dict(parameters or {})
    if contact_model is not None:
        if "contact_model" in params and (check_parameter("contact_model", params["contact_model"])
                                          != check_parameter("contact_model", contact_model)):
            raise ValueError("contact_model given twice with different values")
        params["contact_model"] = contact_model
    kwargs: dict[str, object] = {}
    for name, value in params.items():
        kwargs[FIELD_OF.get(name, name)] = check_parameter(name, value)
    return ModelConfig(**kwargs)  # type: ignore[arg-type]
