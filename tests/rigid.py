"""The rigid-body limit of a scene, made by the tests from the shipping MJCF.

:func:`rigid_xml` edits the tree of :func:`seatmodel.scene.build_scene`'s MJCF: the occupant's
joints and the cushion springs go (only the free joints of the seat base and the pelvis
stay), so do the restraints and the postural control; the body-seat contacts become stiff
frictional ones (mu 2) and the feet leave the floor's contacts (a rigid body on pan,
backrest and floor at once is wedged).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

#: Rigid contact: impedance near 1 enforces the contact at acceleration level.
RIGID_SOLREF, RIGID_SOLIMP = "0.002 1", "0.99999 0.99999 0.001 0.5 2"
RIGID_FRICTION = 2.0


def rigid_xml(xml: str) -> str:
    """The rigid-body variant of the scene MJCF ``xml`` (see the module docstring)."""
    root = ET.fromstring(xml)
    _remove(root, lambda el: el.tag == "joint")
    _remove(root.find("actuator"), lambda el: el.tag != "motor")  # the drive stays
    _remove(root.find("sensor"), lambda el: el.tag == "actuatorfrc")
    _remove(root.find("worldbody"),
            lambda el: el.tag == "site" and el.get("name", "").startswith("rst_"))
    contact = root.find("contact")
    _remove(contact, lambda el: el.get("geom2") == "floor")
    for pair in contact:
        pair.set("condim", "3")
        pair.set("friction", f"{RIGID_FRICTION:.9g} {RIGID_FRICTION:.9g} 0.005 0.0001 0.0001")
        pair.set("solref", RIGID_SOLREF)
        pair.set("solreffriction", RIGID_SOLREF)
        pair.set("solimp", RIGID_SOLIMP)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode")


def _remove(tree: ET.Element, drop) -> None:
    """Remove every element under ``tree`` for which ``drop(element)`` is true."""
    for parent in list(tree.iter()):
        for child in [c for c in parent if drop(c)]:
            parent.remove(child)
