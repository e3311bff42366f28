"""The MB backrest: the FE foam under the FE occupant's back, as the same virtual test sees it."""

import mujoco
import numpy as np
import pytest

from seatmodel.config import model_config
from seatmodel.control import model_tuning
from seatmodel.interface import OUTPUT_NAMES
from seatmodel.scene import BACKREST_HEIGHT_M, build_scene
from seatmodel.seat.backrest import backrest_plates
from seatmodel.seat.foam import FoamParams
from seatmodel.seat.indentation import (PLATE_DIRECTION_INDEX, contact_patch, fitted_layout,
                                        patch_test)
from seatmodel.simulator import Simulator

#: The MB plates sit on hard contacts in series with their springs: 1-4 % softer, and the
#: contact's own damping adds 2-3 % to the normal damping (measured, erect / high, slouched /
#: low, erect / middle), up to 13 % to the small tilt damping (tens of N.m.s/rad).
SERIES_TOLERANCE = 0.05
TILT_DAMPING_TOLERANCE = 0.15
#: Where two shapes rest on the foam, the plates hold the indenters in-plane by friction, as the
#: foam does; the friction contact in series softens the in-plane terms by 10-14 % (measured,
#: erect / middle and slouched / low).
IN_PLANE_TOLERANCE = 0.15


def _whole_back(test, patch):
    """The patch test's compression stiffness (each shape's normal and tilt) seen by the
    back as one rigid body: normal translation and tilts about the lateral and the up axis
    of the backrest, about the patch's load-weighted contact point (3 x 3; N/m, N/rad,
    N.m/rad). The in-plane directions are MB_shear's restraints, not the plates'."""
    from seatmodel.scene import _backrest_axes

    n, up, _ = _backrest_axes()
    lat = np.array([0.0, 1.0, 0.0])
    centre = sum(p.load_n * p.point_m for p in patch) / sum(p.load_n for p in patch)
    rows = []
    for p in patch:
        arm = p.centre_m - centre
        # rigid motion (dn, about lat, about up) -> this indenter's six directions
        j = np.zeros((6, 3))
        for k, (t, w) in enumerate(((n, np.zeros(3)), (np.zeros(3), lat), (np.zeros(3), up))):
            v = t + np.cross(w, arm)
            j[:, k] = [v @ p.normal, v @ lat, v @ p.up, w @ lat, w @ p.up, w @ p.normal]
        rows.append(j)
    keep = [6 * i + k for i in range(len(patch)) for k in (0, 4)]  # normal, tilt
    jac = np.vstack(rows)[keep]
    return jac.T @ test.stiffness[np.ix_(keep, keep)] @ jac


@pytest.mark.parametrize("posture,support", [("erect", "high"), ("slouched", "low"),
                                             ("erect", "middle")])
def test_mb_backrest_has_the_foams_support_under_the_occupants_patch(posture, support):
    tuning = model_tuning(posture, "FE", support)
    e = tuning.foam_young_modulus_pa
    patch = contact_patch(posture, support)
    foam = patch_test(patch, FoamParams(height_m=BACKREST_HEIGHT_M[support], young_modulus_pa=e))
    mb = patch_test(patch, plates=backrest_plates(posture, support, e,
                                                  fitted_layout(posture, support)))
    tol_k = SERIES_TOLERANCE if len(patch) == 1 else IN_PLANE_TOLERANCE
    for name in foam.names:  # per shape: compression and tilt about the vertical
        for key in ("normal", "tilt"):
            assert mb.value(name, key) == pytest.approx(foam.value(name, key),
                                                        rel=tol_k), (name, key)
            tol = TILT_DAMPING_TOLERANCE if key == "tilt" else SERIES_TOLERANCE
            assert mb.value(name, key, "damping") == pytest.approx(
                foam.value(name, key, "damping"), rel=tol), (name, key)
        # the same load on the same shape
        i = foam.names.index(name)
        assert mb.reaction[i, 0] == pytest.approx(foam.reaction[i, 0], rel=5e-3)
    if len(patch) > 1:
        # the foam couples the shapes: the plates slide in-plane too, and over the plates'
        # directions (normal, up, lateral, tilt of each shape) the MB backrest has the foam's
        # whole matrix: every term above a tenth of its diagonals' geometric mean within
        # IN_PLANE_TOLERANCE (the plates' friction contacts in series soften it)
        idx = [6 * i + k for i in range(len(patch)) for k in PLATE_DIRECTION_INDEX]
        k_foam, k_mb = (t.stiffness[np.ix_(idx, idx)] for t in (foam, mb))
        scale = np.sqrt(np.outer(np.diag(k_foam), np.diag(k_foam)))
        big = np.abs(k_foam) > 0.1 * scale
        assert np.count_nonzero(big & ~np.eye(len(idx), dtype=bool)) >= 10  # cross terms
        assert np.all(np.abs(k_mb - k_foam)[big] < IN_PLANE_TOLERANCE * np.abs(k_foam)[big])
        assert np.all(np.abs(k_mb - k_foam)[~big] < 0.05 * scale[~big])
    # the back as a whole: normal stiffness and tilt about the lateral and the vertical axis
    k_foam, k_mb = _whole_back(foam, patch), _whole_back(mb, patch)
    for k in range(3):
        assert k_mb[k, k] == pytest.approx(k_foam[k, k], rel=tol_k), k
    if len(patch) == 1:  # a fixed, frictionless plate: the in-plane support is MB_shear's
        for key in ("up", "lateral", "torsion"):  # restraints', not the plate's
            assert abs(mb.value(patch[0].name, key)) < 0.01 * foam.value(patch[0].name, key)


def _settled(contact_model, posture, support):
    sim = Simulator({"contact_model": contact_model, "posture": posture,
                     "backrest_support": support})
    mujoco.mj_forward(sim.model, sim.data)
    return sim


@pytest.mark.parametrize("posture,support", [("erect", "high"), ("slouched", "low")])
def test_mb_shear_occupant_sits_where_and_as_the_fe_occupant_sits(posture, support):
    fe, mb = _settled("FE", posture, support), _settled("MB_shear", posture, support)

    def pose(sim, geom):
        m, d = sim.model, sim.data
        seat = m.body("seat").id
        rot = d.xmat[seat].reshape(3, 3)
        return (d.geom_xpos[m.geom(geom).id] - d.xpos[seat]) @ rot

    for c in contact_patch(posture, support, fe):
        assert np.linalg.norm(pose(mb, c.name) - pose(fe, c.name)) < 1.5e-3, c.name
    # nearly the same load paths at rest: pan and backrest within 5 % of the body weight (the
    # feet's friction on the floor is statically indeterminate: it keeps what settling left)
    out_fe = dict(zip(OUTPUT_NAMES, fe.outputs()))
    out_mb = dict(zip(OUTPUT_NAMES, mb.outputs()))
    weight = -out_fe["seat.F_z"]
    for part in ("pan", "backrest"):
        for a in "xz":
            name = f"contact.{part}.F_{a}"
            assert out_mb[name] == pytest.approx(out_fe[name], abs=0.05 * weight), name
    assert out_mb["seat.F_z"] == pytest.approx(out_fe["seat.F_z"], rel=1e-6)
    assert out_mb["seat.M_y"] == pytest.approx(out_fe["seat.M_y"], rel=0.05)


def test_plates_follow_the_occupant_and_the_seat_stays():
    xml = {m: build_scene(model_config({"contact_model": "MB_shear", "body.mass": m,
                                        "body.stature": s})).xml
           for m, s in ((75.0, 1.75), (110.0, 1.95))}
    models = {k: mujoco.MjModel.from_xml_string(v) for k, v in xml.items()}
    a, b = models[75.0], models[110.0]
    plate = "back_upperback"
    # the plate's stiffness and size are the seat's, its place follows the occupant's back
    for m in (a, b):
        assert m.geom(plate).size == pytest.approx(a.geom(plate).size)
        assert m.jnt_stiffness[m.joint(f"{plate}_tz").id] == a.jnt_stiffness[
            a.joint(f"{plate}_tz").id]
    assert np.linalg.norm(b.body(plate).pos - a.body(plate).pos) > 0.02
