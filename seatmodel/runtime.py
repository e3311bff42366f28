"""The numbers the C core's runtime applies (``fmu_src/seated_human``, through the generated
``config.h``): how long it settles, when a state counts as unstable, and the features its
parameter programs are linear in. Imports only the restraints' names: the simulator, the
parametric builder and the C generator (:mod:`seatmodel.fmu.native_build`) all read them here.
"""

from .seat.restraints import PARAMETER_NAMES as _RESTRAINT_PARAMETERS

SETTLE_S = 12.0
"""Simulated settling time before t = 0 (s), before the two seconds with frozen setpoints
(the C core's ``SM_SETTLE_S``)."""
SENSOR_LIMIT = 1e6
"""A model whose state is non-finite, or whose acceleration-stage sensor values (segment
accelerations in m/s2 and rad/s2, contact forces in N ...) exceed this in magnitude at a
communication point, is reported unstable (the C core's ``state_ok``)."""
DISPLACEMENT_LIMIT_M = 1.0
"""A model whose occupant (its free joint's origin) is farther than this (m) from its place
at t = 0 relative to the seat base has left the seat: reported unstable too (MuJoCo may keep a
diverged state finite by discarding a bad acceleration)."""

RESTRAINT_FEATURES: tuple[str, ...] = tuple(n[len("restraint."):].replace(".", "_")
                                            for n in _RESTRAINT_PARAMETERS)
"""Features of MB_shear's restraints: the effective value of each restraint parameter
(:func:`seatmodel.seat.restraints.resolve`; the shipped value where the parameter is -1)."""
FEATURE_NAMES: tuple[str, ...] = (
    "stature", "mass", "mass_stature2", "friction", "friction_floor", *RESTRAINT_FEATURES,
    "dt",
)
"""Features of the continuous parameters that a parameter program's numbers are linear in
(:mod:`seatmodel.parametric`)."""
