"""The scene's part builders, one test each: what every part adds to the MJCF tree."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from seatmodel import scene
from seatmodel.config import CONTACT_MODELS, ModelConfig
from seatmodel.control import model_tuning, scaled_to_body
from seatmodel.interface import SEGMENTS_ALL, SEGMENTS_ROT
from seatmodel.seat.indentation import PAN_SHEAR_SHARES, pan_shear, patch_values
from seatmodel.seat.restraints import default_values


def _inputs(contact_model: str, **values):
    """(config, tuning, control, layout, fit) of a configuration, as build_scene makes them."""
    config = ModelConfig(contact_model, **values)
    tuning = model_tuning(config.posture, contact_model, config.backrest_support)
    control = scaled_to_body(tuning.control, config.body_mass_kg, config.stature_m)
    layout, fit = scene._seated_occupant(config)
    return config, tuning, control, layout, fit


def _names(parent: ET.Element, tag: str) -> list[str]:
    return [el.get("name") for el in parent.iter(tag)]


def _seat_of(contact_model: str, **values):
    config, tuning, control, layout, fit = _inputs(contact_model, **values)
    world = ET.Element("worldbody")
    return world, scene._seat(world, config, tuning, layout), (config, tuning, layout, fit)


def test_options_follow_the_contact_model_and_the_step():
    for cm, cone in (("MB_friction", "elliptic"), ("MB_shear", "pyramidal"), ("FE", "elliptic")):
        root = ET.Element("mujoco")
        scene._options(root, ModelConfig(cm, timestep_s=0.0005))
        opt = root.find("option")
        assert opt.get("timestep") == "0.0005"
        assert opt.get("cone") == cone
        assert opt.find("flag").get("autoreset") == "disable"
        assert (opt.get("impratio") == "60") == (cm == "MB_friction")
        # FE's foam flex integrated implicitly (discrete refuses noslip); the MB models explicit
        assert opt.get("integrator") == ("discrete" if cm == "FE" else "Euler")
        assert (opt.get("noslip_iterations") == "0") == (cm == "FE")


def test_assets_and_worldbody():
    root = ET.Element("mujoco")
    scene._assets(root)
    assert _names(root.find("asset"), "material") == ["skin", "seat", "contact"]
    default = root.find("default/geom")
    assert (default.get("contype"), default.get("conaffinity")) == ("0", "0")  # pairs only
    world = scene._worldbody(root)
    assert root.find("worldbody") is world
    assert _names(world, "site") == ["world_ref"] and _names(world, "camera") == ["side"]
    assert world.find("site").get("pos") == "0 0 0"


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_seat_adds_the_driven_base_with_pan_backrest_and_floor(contact_model):
    world, seat, (_, _, layout, _) = _seat_of(contact_model)
    assert [b.get("name") for b in world.findall("body")] == ["seat"]
    assert seat.base.find("freejoint").get("name") == "seat_free"
    assert float(seat.base.find("inertial").get("mass")) == scene.BASE_MASS_KG
    assert seat.base.find("site").get("name") == "seat_ref"
    assert [b.get("name") for b in seat.base.findall("body")] == ["pan", "backrest", "floor"]
    # the backrest is a rigid frame, or the foam block for FE
    foam = seat.backrest.find("body[@name='foam_frame']")
    assert (foam is not None) == (contact_model == "FE")
    assert (seat.backrest.find("geom[@name='backrest_frame']") is None) == (contact_model == "FE")
    if foam is not None:
        assert foam.find("flexcomp") is not None
    # the floor's top is 1 mm under the lowest point of the feet
    geom = seat.floor.find("geom")
    top = float(geom.get("pos").split()[2]) + float(geom.get("size").split()[2])
    feet = min(float(c.p0[2]) - c.radius for c in layout.contacts if c.surface == "floor")
    assert top == pytest.approx(feet - 0.001, abs=1e-8)


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_cushions_share_the_tunings_pan_and_put_a_plate_under_each_back_patch_shape(
        contact_model):
    _, seat, (config, tuning, layout, _) = _seat_of(contact_model, posture="slouched",
                                                    backrest_support="low")
    plate_of, backrest = scene._cushions(seat, config, tuning, layout)
    pan_plates = ["pan_buttock_l", "pan_buttock_r", "pan_thigh_l", "pan_thigh_r"]
    joints = list(seat.pan.iter("joint"))
    assert [j.get("name") for j in joints] == [f"{p}_tz" for p in pan_plates]
    assert all(j.get("type") == "slide" and j.get("axis") == "0 0 1" for j in joints)
    k, c = tuning.cushion_pan
    assert sum(float(j.get("stiffness")) for j in joints) == pytest.approx(k, rel=1e-8)
    assert sum(float(j.get("damping")) for j in joints) == pytest.approx(c, rel=1e-8)
    patch = [v.name for v in patch_values("slouched", "low", tuning.foam_young_modulus_pa)]
    assert len(patch) == 2  # sacrum and lumbar back rest on the low backrest's foam
    if contact_model == "FE":  # the foam is the backrest's cushion
        assert backrest is None and list(seat.backrest.iter("joint")) == []
        assert set(plate_of) == {"buttock_l", "buttock_r", "thigh_l", "thigh_r"}
        return
    bodies = seat.backrest.findall("body")
    assert [b.get("name") for b in bodies] == [f"back_{n}" for n in patch]
    assert {plate_of[n] for n in patch} == {b.get("name") for b in bodies}
    for b in bodies:  # two shapes on the foam: slides along the normal, up and lateral; the
        # tilt hinge on the plate's face, a body of its own; the plate's mass shared by the two
        assert [(j.get("type"), j.get("axis")) for j in b.findall("joint")] == [
            ("slide", "0 0 1"), ("slide", "1 0 0"), ("slide", "0 -1 0")]
        face = b.find("body")
        assert face.get("name") == f"{b.get('name')}_face" and face.find("geom") is not None
        assert [(j.get("type"), j.get("axis")) for j in face.findall("joint")] == [
            ("hinge", "1 0 0")]
        assert sum(float(i.get("mass")) for i in b.iter("inertial")) == \
            scene.BACKREST_PLATE_MASS_KG
    # the foam's coupled matrix over the 8 plate joints: its stiffness modes and the modes of
    # its damping's off-diagonal part, each a fixed tendon over every plate joint
    assert all(len(c.joints) == 8 for c in backrest.couplings)
    assert 8 < len(backrest.couplings) <= 16
    if contact_model == "MB_shear":  # its back restraints hold the back to its plate
        root = ET.fromstring(scene.build_scene(config, tuning).xml)
        plates = [b for b in root.iter("body") if b.get("name") in {p.get("name") for p in bodies}]
        assert len(plates) == 2
        for b in plates:
            refs = [site.get("name") for site in b.findall("site")]
            assert sorted(refs) == sorted(f"rst_{b.get('name')}_{a}_ref"
                                          for a in ("y", "z", "torsion")), refs


def test_occupant_adds_one_body_per_segment_with_the_controls_joints():
    config, _, control, layout, _ = _inputs("MB_shear", body_mass_kg=95.0, stature_m=1.85)
    world = ET.Element("worldbody")
    bodies = scene._occupant(world, layout, control)
    assert list(bodies) == list(layout.frames)
    assert [b.get("name") for b in world.findall("body")] == ["pelvis"]
    for name, fr in layout.frames.items():
        if fr.parent is not None:
            assert bodies[name] in list(bodies[fr.parent])  # nested as the chain
    assert _names(world, "freejoint") == ["pelvis_free"]
    joints = {j.get("name"): j for j in world.iter("joint")}
    assert list(joints) == [j for fr in layout.frames.values() for j, _, _ in fr.joints]
    for name, j in joints.items():
        assert float(j.get("stiffness")) == pytest.approx(control.joint(name).stiffness)
    mass = sum(float(b.find("inertial").get("mass")) for b in bodies.values())
    assert mass == pytest.approx(95.0, rel=1e-6)


def test_contact_shapes_and_sites_go_on_their_segments():
    config, _, control, layout, _ = _inputs("FE")
    world = ET.Element("worldbody")
    bodies = scene._occupant(world, layout, control)
    scene._contact_shapes(bodies, layout, "FE")
    scene._occupant_sites(world, bodies, layout)
    for c in layout.contacts:
        geom = bodies[scene._contact_segment(c.name)].find(f"geom[@name='{c.name}']")
        assert geom.get("group") == "3" and geom.get("mass") == "0"
        assert (geom.get("contype") == "2") == (c.surface == "backrest")  # FE: the foam's
    for site, (seg, _) in layout.sites.items():
        assert bodies[seg].find(f"site[@name='{site}']") is not None
    assert world.find("site").get("name") == "head_space_ref"
    assert bodies["head"].find("site[@name='head_ctrl']") is not None


def _pairs(contact_model: str, **values) -> tuple[dict[str, ET.Element], object]:
    _, seat, (config, tuning, layout, _) = _seat_of(contact_model, **values)
    plate_of, _ = scene._cushions(seat, config, tuning, layout)
    root = ET.Element("mujoco")
    scene._contact_pairs(root, layout, plate_of, config)
    return {p.get("name"): p for p in root.find("contact")}, layout


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_contact_pairs_follow_the_contact_model(contact_model):
    pairs, layout = _pairs(contact_model, friction=0.5)
    floor = [p for p in pairs.values() if p.get("geom2") == "floor"]
    assert len(floor) == sum(c.surface == "floor" for c in layout.contacts)
    assert all(p.get("condim") == "3" and p.get("friction").startswith("1 1 ") for p in floor)
    seat = [p for p in pairs.values() if p.get("geom2") != "floor"]
    on_back = [p for p in seat if p.get("geom2").startswith("back_")]
    assert seat and all(p.get("solref") == scene.CONTACT_SOLREF for p in seat)
    if contact_model == "MB_friction":
        assert all(p.get("condim") == "3" and p.get("friction").startswith("0.5 0.5 ")
                   for p in seat)
    else:  # frictionless pan (and backrest); the FE back touches the foam, not plates
        assert all(p.get("condim") == "1" for p in seat)
        assert (on_back == []) == (contact_model == "FE")


def _restraints(contact_model: str, **values):
    config, tuning, control, layout, _ = _inputs(contact_model, **values)
    world = ET.Element("worldbody")
    seat = scene._seat(world, config, tuning, layout)
    bodies = scene._occupant(world, layout, control)
    actuator = ET.Element("actuator")
    info = scene._restraints(actuator, bodies, seat, layout, config, tuning)
    return info, {a.get("name"): a for a in actuator}, world, (config, tuning)


def _spring(actuator: ET.Element) -> tuple[float, float]:
    _, k, c = (float(x) for x in actuator.get("biasprm").split())
    return -k, -c


def test_restraints_mb_shear_pan_points_and_the_back_patch_with_the_parameters():
    info, acts, world, (config, tuning) = _restraints(
        "MB_shear", restraint_pelvis_stiffness_x=21000.0, restraint_back_damping_z=300.0)
    assert sorted(acts) == sorted(f"restraint_{p}_{a}" for p, a in (
        ("thigh_l", "x"), ("thigh_l", "y"), ("thigh_r", "x"), ("thigh_r", "y"),
        ("pelvis", "x"), ("pelvis", "y"), ("back_upperback", "y"), ("back_upperback", "z"),
        ("back_upperback", "torsion")))
    shipped = default_values("erect", "high", tuning)
    assert _spring(acts["restraint_pelvis_x"]) == (
        21000.0, pytest.approx(shipped["restraint.pelvis.damping_x"], rel=1e-8))
    assert _spring(acts["restraint_back_upperback_z"]) == (
        pytest.approx(shipped["restraint.back.stiffness_z"], rel=1e-8), 300.0)
    for point in ("thigh_l", "thigh_r"):
        assert _spring(acts[f"restraint_{point}_y"]) == pytest.approx(
            (shipped["restraint.thigh.stiffness_y"], shipped["restraint.thigh.damping_y"]))
    # translations along an axis, the torsion about the contact normal
    assert acts["restraint_back_upperback_torsion"].get("gear") == "0 0 0 1 0 0"
    assert all(a.get("gear") == "1 0 0 0 0 0" for n, a in acts.items() if "torsion" not in n)
    assert [name for name, *_ in info] == list(acts)
    assert {part for _, part, *_ in info} == {"pan", "backrest"}
    sites = set(_names(world, "site"))
    for a in acts.values():  # a site on the body and its reference on the seat
        assert {a.get("site"), a.get("refsite")} <= sites
    for _, _, _, axis, _ in info:
        assert np.linalg.norm(axis) == pytest.approx(1.0)


def test_restraints_mb_shear_legacy_pair_sets_every_translational_axis():
    _, acts, _, (config, tuning) = _restraints("MB_shear", restraint_stiffness_n_per_m=20000.0,
                                               restraint_damping_n_s_per_m=300.0)
    shipped = default_values("erect", "high", tuning)
    for name, a in acts.items():
        if name.endswith("_torsion"):  # not an in-plane axis: its own parameter
            assert _spring(a) == pytest.approx((shipped["restraint.back.stiffness_torsion"],
                                                shipped["restraint.back.damping_torsion"]))
        else:
            assert _spring(a) == (20000.0, 300.0)


def test_restraints_mb_friction_three_weak_lateral_springs():
    info, acts, _, _ = _restraints("MB_friction", restraint_stiffness_n_per_m=20000.0)
    assert sorted(acts) == ["restraint_pelvis_y", "restraint_thigh_l_y", "restraint_thigh_r_y"]
    assert all(_spring(a) == (scene.WEAK_SPRING_N_PER_M, scene.WEAK_SPRING_N_S_PER_M)
               for a in acts.values())
    assert all(np.array_equal(axis, [0.0, 1.0, 0.0]) for _, _, _, axis, _ in info)


def test_restraints_fe_pan_shear_at_three_points_with_the_seats_values():
    info, acts, _, (config, tuning) = _restraints("FE", posture="slouched",
                                                  restraint_stiffness_n_per_m=20000.0)
    shear = pan_shear(tuning.cushion_pan)
    assert len(acts) == 3 * 2 and {part for _, part, *_ in info} == {"pan"}
    for point, share in PAN_SHEAR_SHARES:
        for axis in ("x", "y"):
            k, c = _spring(acts[f"restraint_{point}_{axis}"])
            assert k == pytest.approx(shear[axis][0] * share, rel=1e-8)
            assert c == pytest.approx(shear[axis][1] * share, rel=1e-8)


def test_drive_actuators_turn_controls_into_accelerations():
    actuator = ET.Element("actuator")
    scene._drive_actuators(actuator)
    assert _names(actuator, "motor") == list(scene.DRIVE_ACTUATORS)
    gears = np.array([[float(x) for x in m.get("gear").split()] for m in actuator])
    assert np.array_equal(gears, np.diag([scene.BASE_MASS_KG] * 3 + [scene.BASE_INERTIA_KG_M2] * 3))


def test_control_actuators_one_pid_per_hinge_and_the_head_in_space():
    _, _, control, layout, _ = _inputs("MB_shear")
    actuator = ET.Element("actuator")
    scene._control_actuators(actuator, layout, control)
    hinges = [j for fr in layout.frames.values() for j, kind, _ in fr.joints if kind == "hinge"]
    assert _names(actuator, "dcmotor") == ([f"pid_{j}" for j in hinges]
                                           + ["head_space_x", "head_space_y", "head_space_z"])
    for j in hinges:
        pid = actuator.find(f"dcmotor[@name='pid_{j}']")
        jc = control.joint(j)
        assert [float(x) for x in pid.get("controller").split()[:3]] == pytest.approx(
            [jc.kp, jc.ki, jc.kd])
        assert pid.get("inductance") == f"0 {control.neural_lag_s:.9g}"


def test_sensors_per_segment_seat_part_and_restraint():
    root = ET.Element("mujoco")
    scene._sensors(root, ["restraint_a", "restraint_b"])
    sensor = root.find("sensor")
    assert _names(sensor, "framelinacc") == [f"{s}-acc" for s in SEGMENTS_ALL]
    assert _names(sensor, "frameangvel") == [f"{s}-angvel" for s in SEGMENTS_ROT]
    assert _names(sensor, "framepos") == [f"{s}-pos" for s in SEGMENTS_ALL] + ["seat-pos"]
    assert [s.get("subtree2") for s in sensor.iter("contact")] == list(scene.SEAT_PARTS)
    assert [s.get("actuator") for s in sensor.iter("actuatorfrc")] == ["restraint_a",
                                                                      "restraint_b"]


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_scene_compiles_with_the_parts_in_order(contact_model):
    info = scene.build_scene(ModelConfig(contact_model))
    model = mujoco.MjModel.from_xml_string(info.xml)
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names[:6] == list(scene.DRIVE_ACTUATORS)
    assert names[6:6 + len(info.restraints)] == [r[0] for r in info.restraints]
    assert names[-1] == "head_space_z"
    assert model.nsensor == len(ET.fromstring(info.xml).find("sensor"))


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_rigid_variant_locks_the_occupant_on_stiff_contacts(contact_model):
    """The tests' rigid-body limit (tests/rigid.py) keeps every body and mass, only the two
    free joints, only the drive, and stiff frictional body-seat contacts without the floor."""
    from rigid import RIGID_FRICTION, rigid_xml

    xml = scene.build_scene(ModelConfig(contact_model)).xml
    shipping = mujoco.MjModel.from_xml_string(xml)
    rigid = mujoco.MjModel.from_xml_string(rigid_xml(xml))
    assert rigid.nbody == shipping.nbody
    assert np.array_equal(rigid.body_mass, shipping.body_mass)
    # the FE foam's flex vertices keep their (unnamed) joints
    assert _named_joints(rigid) == ["seat_free", "pelvis_free"]
    assert rigid.njnt - 2 == shipping.njnt - len(_named_joints(shipping))
    assert [rigid.actuator(i).name for i in range(rigid.nu)] == list(scene.DRIVE_ACTUATORS)
    pairs = [shipping.pair(i).name for i in range(shipping.npair)]
    assert any(p.endswith("-floor") for p in pairs)
    assert [rigid.pair(i).name for i in range(rigid.npair)] == [
        p for p in pairs if not p.endswith("-floor")]
    assert np.all(rigid.pair_dim == 3) and np.all(rigid.pair_friction[:, 0] == RIGID_FRICTION)
    assert np.allclose(rigid.pair_solref, [0.002, 1.0])
    assert np.all(rigid.pair_solimp[:, 0] == 0.99999)
    assert rigid.nsensor == shipping.nsensor - _n_restraints(shipping)  # their forces


def _named_joints(model: mujoco.MjModel) -> list[str]:
    return [model.joint(i).name for i in range(model.njnt) if model.joint(i).name]


def _n_restraints(model: mujoco.MjModel) -> int:
    return sum(model.actuator(i).name.startswith("restraint_") for i in range(model.nu))
