"""The numbers the C core's runtime applies (``fmu_src/seated_human``, through the generated
``config.h``): how long it settles, when a state counts as unstable. A leaf: the simulator
and the C generator (:mod:`seatmodel.fmu.native_build`) both read them here.
"""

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
