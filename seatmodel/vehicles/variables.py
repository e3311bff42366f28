"""VehicleRide FMU variable table, its units and enumerations, and the model factory.

The table order sets the FMU value references: append, never reorder or rename.
Defaults come from :class:`~seatmodel.vehicles.full_car.FullCarParams`,
:class:`~seatmodel.vehicles.full_car.SeatMount` and
:class:`~seatmodel.vehicles.road.RoadParams` (one source of truth).

The start value of the input ``seat.F_z`` is the default static occupant load
``-75 g`` N, so the FMU is at rest before the occupant's first output arrives.
"""

from __future__ import annotations

from seatmodel.interface import UNITS, Variable
from seatmodel.vehicles.full_car import (
    INPUT_NAMES, OUTPUT_NAMES, FullCarModel, FullCarParams, SeatMount,
)
from seatmodel.vehicles.road import GD_N0_M3, ROAD_CLASSES, RoadParams

#: Units of the VehicleRide FMU: the contract's units plus kg.m2 and m/s.
VEHICLE_UNITS: dict[str, dict[str, int]] = {
    **UNITS,
    "kg.m2": {"kg": 1, "m": 2},
    "m/s": {"m": 1, "s": -1},
}

#: Enumerations of the VehicleRide FMU (item values 1, 2, ... in order).
VEHICLE_ENUMERATIONS: dict[str, tuple[tuple[str, str], ...]] = {
    "RoadClass": tuple(
        (c, f"ISO 8608 class {c}: Gd(0.1 cycle/m) = {GD_N0_M3[c] * 1e6:g}e-6 m3")
        for c in ROAD_CLASSES),
}

_CAR = FullCarParams()
_SEAT = SeatMount()
_ROAD = RoadParams()

_INPUTS: tuple[Variable, ...] = tuple(
    Variable(n, "input", "N" if ".F_" in n else "N.m",
             f"occupant's {'force' if '.F_' in n else 'moment'} on the seat, seat "
             f"{n[-1]} axis" + ("" if ".F_" in n else " (about the seat mounting point)"),
             start=(_SEAT.static_force_z_n if n == "seat.F_z" else 0.0))
    for n in INPUT_NAMES
)


def _p(name: str, unit: str, text: str, start: float, lo: float, hi: float) -> Variable:
    return Variable(name, "parameter", unit, text, variability="fixed", start=start,
                    min=lo, max=hi)


#: parameter name -> (dataclass, field) for the vehicle and seat parameters.
_FIELD_OF: dict[str, tuple[str, str]] = {
    "vehicle.sprung_mass": ("car", "sprung_mass_kg"),
    "vehicle.I_roll": ("car", "roll_inertia_kg_m2"),
    "vehicle.I_pitch": ("car", "pitch_inertia_kg_m2"),
    "vehicle.unsprung_mass_front": ("car", "unsprung_mass_front_kg"),
    "vehicle.unsprung_mass_rear": ("car", "unsprung_mass_rear_kg"),
    "vehicle.k_susp_front": ("car", "k_susp_front_n_per_m"),
    "vehicle.k_susp_rear": ("car", "k_susp_rear_n_per_m"),
    "vehicle.c_susp_front": ("car", "c_susp_front_n_s_per_m"),
    "vehicle.c_susp_rear": ("car", "c_susp_rear_n_s_per_m"),
    "vehicle.k_tyre_front": ("car", "k_tyre_front_n_per_m"),
    "vehicle.k_tyre_rear": ("car", "k_tyre_rear_n_per_m"),
    "vehicle.c_tyre_front": ("car", "c_tyre_front_n_s_per_m"),
    "vehicle.c_tyre_rear": ("car", "c_tyre_rear_n_s_per_m"),
    "vehicle.a": ("car", "a_m"),
    "vehicle.b": ("car", "b_m"),
    "vehicle.track_front": ("car", "track_front_m"),
    "vehicle.track_rear": ("car", "track_rear_m"),
    "seat.pos_x": ("seat", "x_m"),
    "seat.pos_y": ("seat", "y_m"),
    "seat.pos_z": ("seat", "z_m"),
    "seat.F_static_z": ("seat", "static_force_z_n"),
}

_PARAMETERS: tuple[Variable, ...] = (
    Variable("road.class", "parameter", "", "ISO 8608 road class (A very good .. H very poor)",
             kind="Enumeration", variability="fixed", start=ROAD_CLASSES.index(_ROAD.road_class) + 1,
             min=1, max=len(ROAD_CLASSES), declared_type="RoadClass"),
    Variable("road.seed", "parameter", "", "seed of the random road profile (deterministic)",
             kind="Integer", variability="fixed", start=_ROAD.seed, min=0, max=2 ** 31 - 1),
    _p("road.coherence_decay", "1", "left/right track coherence exp(-c n track): the c",
       _ROAD.coherence_decay, 0.0, 100.0),
    _p("vehicle.speed", "m/s", "forward speed", 20.0, 0.0, 70.0),
    _p("seat.pos_x", "m", "seat mounting point relative to the body CG, x (forward)",
       _SEAT.x_m, -4.0, 4.0),
    _p("seat.pos_y", "m", "seat mounting point relative to the body CG, y (left)",
       _SEAT.y_m, -1.5, 1.5),
    _p("seat.pos_z", "m", "seat mounting point relative to the body CG, z (up)",
       _SEAT.z_m, -1.5, 1.5),
    _p("seat.F_static_z", "N", "static occupant load on the seat about which the model is "
       "linearised (-m g for an occupant of mass m; 0 for an empty seat)",
       _SEAT.static_force_z_n, -5000.0, 0.0),
    _p("vehicle.sprung_mass", "kg", "sprung (body) mass, occupant excluded",
       _CAR.sprung_mass_kg, 100.0, 20000.0),
    _p("vehicle.I_roll", "kg.m2", "body roll inertia about the CG x axis",
       _CAR.roll_inertia_kg_m2, 10.0, 50000.0),
    _p("vehicle.I_pitch", "kg.m2", "body pitch inertia about the CG y axis",
       _CAR.pitch_inertia_kg_m2, 10.0, 200000.0),
    _p("vehicle.unsprung_mass_front", "kg", "unsprung mass of each front wheel",
       _CAR.unsprung_mass_front_kg, 1.0, 1000.0),
    _p("vehicle.unsprung_mass_rear", "kg", "unsprung mass of each rear wheel",
       _CAR.unsprung_mass_rear_kg, 1.0, 1000.0),
    _p("vehicle.k_susp_front", "N/m", "suspension stiffness of each front corner (at the wheel)",
       _CAR.k_susp_front_n_per_m, 100.0, 2e6),
    _p("vehicle.k_susp_rear", "N/m", "suspension stiffness of each rear corner (at the wheel)",
       _CAR.k_susp_rear_n_per_m, 100.0, 2e6),
    _p("vehicle.c_susp_front", "N.s/m", "suspension damping of each front corner (at the wheel)",
       _CAR.c_susp_front_n_s_per_m, 0.0, 2e5),
    _p("vehicle.c_susp_rear", "N.s/m", "suspension damping of each rear corner (at the wheel)",
       _CAR.c_susp_rear_n_s_per_m, 0.0, 2e5),
    _p("vehicle.k_tyre_front", "N/m", "radial tyre stiffness, each front wheel",
       _CAR.k_tyre_front_n_per_m, 1000.0, 2e7),
    _p("vehicle.k_tyre_rear", "N/m", "radial tyre stiffness, each rear wheel",
       _CAR.k_tyre_rear_n_per_m, 1000.0, 2e7),
    _p("vehicle.c_tyre_front", "N.s/m", "radial tyre damping, each front wheel",
       _CAR.c_tyre_front_n_s_per_m, 0.0, 1e5),
    _p("vehicle.c_tyre_rear", "N.s/m", "radial tyre damping, each rear wheel",
       _CAR.c_tyre_rear_n_s_per_m, 0.0, 1e5),
    _p("vehicle.a", "m", "distance from the CG forward to the front axle", _CAR.a_m, 0.1, 10.0),
    _p("vehicle.b", "m", "distance from the CG back to the rear axle", _CAR.b_m, 0.1, 10.0),
    _p("vehicle.track_front", "m", "front track width", _CAR.track_front_m, 0.3, 4.0),
    _p("vehicle.track_rear", "m", "rear track width", _CAR.track_rear_m, 0.3, 4.0),
    _p("solver.dt", "s", "internal step: road sampling and exact-discretisation step",
       0.001, 1e-5, 0.01),
)

_OUTPUT_TEXT: dict[str, tuple[str, str]] = {
    "seat.a_x": ("m/s2", "seat mounting point acceleration, x (forward), gravity excluded"),
    "seat.a_y": ("m/s2", "seat mounting point acceleration, y (left), gravity excluded"),
    "seat.a_z": ("m/s2", "seat mounting point acceleration, z (up), gravity excluded"),
    "seat.alpha_x": ("rad/s2", "seat (body) angular acceleration about x (roll)"),
    "seat.alpha_y": ("rad/s2", "seat (body) angular acceleration about y (pitch)"),
    "seat.alpha_z": ("rad/s2", "seat (body) angular acceleration about z (yaw; 0 in this model)"),
    "body.z": ("m", "body heave at the CG from static equilibrium, up positive"),
    "body.phi": ("rad", "body roll angle (positive: left side up)"),
    "body.theta": ("rad", "body pitch angle (positive: nose down)"),
    "body.a_z": ("m/s2", "body vertical acceleration at the CG"),
    "seat.d_z": ("m", "vertical displacement of the seat mounting point from equilibrium"),
}
for _c, _t in (("fl", "front-left"), ("fr", "front-right"), ("rl", "rear-left"),
               ("rr", "rear-right")):
    _OUTPUT_TEXT[f"wheel.z_{_c}"] = ("m", f"{_t} wheel heave from static equilibrium")
    _OUTPUT_TEXT[f"road.z_{_c}"] = ("m", f"road height under the {_t} wheel")
    _OUTPUT_TEXT[f"tyre.F_{_c}"] = ("N", f"{_t} tyre load, static + dynamic, compression "
                                    "positive (negative would mean lift-off, not modelled)")

_OUTPUTS: tuple[Variable, ...] = tuple(
    Variable(n, "output", _OUTPUT_TEXT[n][0], _OUTPUT_TEXT[n][1]) for n in OUTPUT_NAMES)

#: The VehicleRide variable table (order = value references).
VEHICLE_VARIABLES: tuple[Variable, ...] = _INPUTS + _PARAMETERS + _OUTPUTS

VEHICLE_PARAMETER_BY_NAME: dict[str, Variable] = {v.name: v for v in _PARAMETERS}


def make_model(parameters: dict[str, float | int] | None = None,
               resources_dir: str = "") -> FullCarModel:
    """Build a :class:`FullCarModel` from FMU parameter values keyed by FMU name.

    Missing parameters take the table defaults; ``resources_dir`` is unused.

    Raises
    ------
    ValueError
        For an unknown parameter name or an out-of-range value.
    """
    params = dict(parameters or {})
    unknown = sorted(set(params) - set(VEHICLE_PARAMETER_BY_NAME))
    if unknown:
        raise ValueError(f"unknown VehicleRide parameter(s) {', '.join(unknown)}; allowed: "
                         f"{', '.join(VEHICLE_PARAMETER_BY_NAME)}")
    values: dict[str, float | int] = {}
    for name, var in VEHICLE_PARAMETER_BY_NAME.items():
        x = params.get(name, var.start)
        if (var.min is not None and x < var.min) or (var.max is not None and x > var.max):
            raise ValueError(f"parameter {name} = {x!r} {var.unit} outside "
                             f"[{var.min}, {var.max}]")
        values[name] = x
    car_kw = {f: float(values[n]) for n, (k, f) in _FIELD_OF.items() if k == "car"}
    seat_kw = {f: float(values[n]) for n, (k, f) in _FIELD_OF.items() if k == "seat"}
    car = FullCarParams(**car_kw)
    road = RoadParams(road_class=ROAD_CLASSES[int(values["road.class"]) - 1],
                      seed=int(values["road.seed"]),
                      track_m=0.5 * (car.track_front_m + car.track_rear_m),
                      coherence_decay=float(values["road.coherence_decay"]))
    return FullCarModel(car=car, seat=SeatMount(**seat_kw), road=road,
                        speed_m_s=float(values["vehicle.speed"]),
                        dt_s=float(values["solver.dt"]))

