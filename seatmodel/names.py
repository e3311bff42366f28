"""The one table of names: the MJCF names the model is built and read by, and the
contract's enumeration items.

The builders (:mod:`seatmodel.body`, :mod:`seatmodel.control`, :mod:`seatmodel.scene`)
write these names; the simulator, the FMU's output program and the tests read them; the
contract's variable table (:mod:`seatmodel.interface`), the configuration, the command
line and the validation take their enumeration items from here. This module imports
nothing from the package, so everything may import it.

MJCF naming (Menagerie style, snake_case, sides ``_l``/``_r``):

- occupant bodies: :data:`BODY_SEGMENTS`, in the order the builder nests them;
- joints ``<joint>_<axis>`` (:data:`SEGMENT_JOINTS`): ``_rx``/``_ry``/``_rz`` a hinge
  about the segment's local x/y/z axis, ``_tz`` a slide along its local z axis
  (:func:`joint_dof`);
- measurement sites: the contract's segment names (:data:`SEGMENTS_ALL`, on the segment
  of :data:`SITE_SEGMENT`), plus the seat reference point :data:`SEAT_REF`;
- contact shapes: :data:`CONTACT_SHAPES` (geoms on an occupant segment, touching a seat part);
- sensors ``<object>-<quantity>`` (:func:`sensor`);
- actuators ``drive_<axis>`` (:data:`DRIVE_ACTUATORS`), ``restraint_<point>_<axis>``
  (:func:`restraint_actuator`), ``pid_<joint>`` and ``head_space_<axis>``.
"""

from __future__ import annotations

# --- enumerations of the contract (item values 1, 2, 3 ... in this order) -----------------

CONTACT_MODELS: tuple[str, ...] = ("MB_friction", "MB_shear", "FE")
POSTURES: tuple[str, ...] = ("erect", "slouched")
BACKREST_SUPPORTS: tuple[str, ...] = ("low", "middle", "high")
ENUMERATION_ITEMS: dict[str, tuple[str, ...]] = {
    "ContactModel": CONTACT_MODELS,
    "Posture": POSTURES,
    "BackrestSupport": BACKREST_SUPPORTS,
}
"""Enumeration type of the contract -> its item names."""

# --- occupant -----------------------------------------------------------------------------

SIDES: tuple[str, ...] = ("l", "r")
AXES: tuple[str, ...] = ("x", "y", "z")

BODY_SEGMENTS: tuple[str, ...] = (
    "pelvis", "lumbar", "viscera", "thorax", "neck", "head", "arm_l", "arm_r",
    "thigh_l", "leg_l", "thigh_r", "leg_r",
)
"""The occupant's segment bodies (the pelvis is the free root)."""
OCCUPANT_ROOT = BODY_SEGMENTS[0]
"""The occupant's root body: its subtree is the whole occupant."""

SEGMENT_JOINTS: dict[str, tuple[str, ...]] = {
    "pelvis": (),
    "lumbar": ("l5_ry", "l5_rx", "spine_tz"),
    "viscera": ("viscera_tz",),
    "thorax": ("t12_ry", "t12_rx", "t12_rz"),
    "neck": ("c7_ry", "c7_rx"),
    "head": ("c0_ry", "c0_rx", "c0_rz"),
    "arm_l": ("shoulder_l_ry",),
    "arm_r": ("shoulder_r_ry",),
    "thigh_l": ("hip_l_ry", "hip_l_rx"),
    "leg_l": ("knee_l_ry",),
    "thigh_r": ("hip_r_ry", "hip_r_rx"),
    "leg_r": ("knee_r_ry",),
}
"""Segment -> its joints to the parent segment, in MJCF order."""

JOINT_GROUPS: dict[str, tuple[str, ...]] = {
    "lumbar": ("l5_ry", "l5_rx"),
    "spine_compression": ("spine_tz",),
    "viscera": ("viscera_tz",),
    "thoracic": ("t12_ry", "t12_rx", "t12_rz"),
    "lower_neck": ("c7_ry", "c7_rx"),
    "upper_neck": ("c0_ry", "c0_rx", "c0_rz"),
    "shoulder": ("shoulder_l_ry", "shoulder_r_ry"),
    "hip": ("hip_l_ry", "hip_l_rx", "hip_r_ry", "hip_r_rx"),
    "knee": ("knee_l_ry", "knee_r_ry"),
}
"""Postural-control groups (:mod:`seatmodel.control`): group -> joints sharing parameters."""

OCCUPANT_JOINT = "pelvis_free"
"""Free joint of the occupant's pelvis."""


def joint_dof(joint: str) -> tuple[str, int]:
    """(``"hinge"`` or ``"slide"``, local axis index 0/1/2) of joint name ``joint``
    (``<joint>_r<axis>`` is a hinge, ``<joint>_t<axis>`` a slide)."""
    tail = joint[-3:]
    if len(joint) < 4 or tail[0] != "_" or tail[1] not in "rt" or tail[2] not in "xyz":
        raise ValueError(f"joint name {joint!r} does not end in _r<axis> or _t<axis>")
    return ("hinge" if tail[1] == "r" else "slide"), "xyz".index(tail[2])


SEGMENTS_ALL: tuple[str, ...] = ("pelvis", "trunk", "head", "knee_l", "knee_r")
"""Measurement points of the contract (output prefixes ``S.a_x`` ...), also their MJCF
site names."""
SEGMENTS_ROT: tuple[str, ...] = ("pelvis", "trunk", "head")
"""Measurement points that also report rotations."""
SITE_SEGMENT: dict[str, str] = {"pelvis": "pelvis", "trunk": "thorax", "head": "head",
                                "knee_l": "thigh_l", "knee_r": "thigh_r"}
"""Measurement site -> the segment body carrying it."""

CONTACT_SHAPES: dict[str, tuple[str, str]] = {
    "buttock_l": ("pelvis", "pan"),
    "buttock_r": ("pelvis", "pan"),
    "sacrum": ("pelvis", "backrest"),
    "lumbar_back": ("lumbar", "backrest"),
    "midback": ("thorax", "backrest"),
    "upperback": ("thorax", "backrest"),
    "thigh_l": ("thigh_l", "pan"),
    "foot_l": ("leg_l", "floor"),
    "thigh_r": ("thigh_r", "pan"),
    "foot_r": ("leg_r", "floor"),
}
"""Contact shape (geom) -> (occupant segment carrying it, seat part it touches), in the
builder's order."""

HEAD_SPACE_REF = "head_space_ref"
"""World-fixed site aligned with the head at t = 0 (head-in-space control reference)."""
HEAD_CTRL = "head_ctrl"
"""Site at the head's centre of mass that the head-in-space actuators act on."""

# --- seat ---------------------------------------------------------------------------------

SEAT_BASE = "seat"
"""The driven seat base body; also the object of the ``seat-quat``/``seat-pos`` sensors."""
BASE_JOINT = "seat_free"
"""Free joint of the seat base."""
SEAT_REF = "seat_ref"
"""Site at the seat reference point (SRP), the seat frame's origin."""
WORLD_REF = "world_ref"
"""World-fixed site at the origin."""
SEAT_PARTS: tuple[str, ...] = ("pan", "backrest", "floor")
"""Seat part bodies, whose contact forces are the contract's ``contact.<part>.F_*``."""
FOAM_FRAME = "foam_frame"
"""Body of the ``FE`` foam block on the backrest."""

RESTRAINT_POINTS: tuple[tuple[str, str], ...] = (
    ("thigh_l", "pan"), ("thigh_r", "pan"), ("pelvis", "pan"), ("back", "backrest"))
"""Restraint points: (point, seat part it is restrained to)."""

# --- actuators ----------------------------------------------------------------------------

DRIVE_ACTUATORS: tuple[str, ...] = ("drive_x", "drive_y", "drive_z",
                                    "drive_rx", "drive_ry", "drive_rz")
"""The six seat-base drive actuators (x, y, z, rx, ry, rz), the first of every model."""
RESTRAINT_PREFIX = "restraint_"
PID_PREFIX = "pid_"
HEAD_SPACE_PREFIX = "head_space_"
SETPOINT_PREFIXES: tuple[str, ...] = (PID_PREFIX, HEAD_SPACE_PREFIX)
"""Postural-control actuators (their setpoints are frozen at the settled posture)."""
SETTLE_FLOOR_PREFIX = "settle_floor_load_"
"""Custom numeric ``<prefix><geom>`` = (F_x, F_y), N, seat frame: a static floor load that
the core's settling applies at that geom's floor contacts while the occupant sinks in
frictionless there; friction then holds it (``MB_shear``: ``FE``'s floor load)."""


def restraint_actuator(point: str, axis: str) -> str:
    """Actuator of the restraint at ``point`` along ``axis``: ``restraint_<point>_<axis>``."""
    return f"{RESTRAINT_PREFIX}{point}_{axis}"


def restraint_site(point: str, axis: str) -> str:
    """Occupant-side site of a restraint, ``rst_<point>_<axis>``; the seat-side reference
    site is this name + ``_ref``."""
    return f"rst_{point}_{axis}"


def pid_actuator(joint: str) -> str:
    """Postural PID actuator of hinge ``joint``: ``pid_<joint>``."""
    return f"{PID_PREFIX}{joint}"


def head_space_actuator(axis: str) -> str:
    """Head-in-space actuator about world ``axis`` (x, y, z): ``head_space_<axis>``."""
    return f"{HEAD_SPACE_PREFIX}{axis}"


# --- sensors ------------------------------------------------------------------------------

ACC, ANGVEL, ANGACC, QUAT, POS = "acc", "angvel", "angacc", "quat", "pos"
"""Sensor quantities of a site: linear acceleration (m/s2, gravity included), angular
velocity (rad/s), angular acceleration (rad/s2), orientation and position relative to the
seat frame (segments) or the world (the seat)."""
CONTACT = "contact"
"""Net contact force, torque and point of the occupant on a seat part (N, N.m, m)."""
FORCE = "force"
"""Force of an actuator (a restraint's, N)."""


def sensor(obj: str, quantity: str) -> str:
    """MJCF name of the ``quantity`` sensor of ``obj`` (a site, seat part or actuator):
    ``<obj>-<quantity>``."""
    return f"{obj}-{quantity}"
