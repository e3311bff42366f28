"""The table of names (seatmodel.names) and what reads it: the built model has every name of
the table and no other; every enumeration list in the package is the table's."""

from __future__ import annotations

import argparse
import inspect
import itertools

import mujoco
import pytest

from seatmodel import body, cli, config, interface, names, scene, validation
from seatmodel.anthropometry import Anthropometry
from seatmodel.config import ModelConfig
from seatmodel.control import model_tuning

COMBINATIONS = list(itertools.product(names.CONTACT_MODELS, names.POSTURES,
                                      names.BACKREST_SUPPORTS))


def _compiled(contact_model: str, posture: str = "erect", support: str = "high"):
    info = scene.build_scene(ModelConfig(contact_model, posture, support))
    return info, mujoco.MjModel.from_xml_string(info.xml)


def _all(model: mujoco.MjModel, kind: str, count: str) -> list[str]:
    return [getattr(model, kind)(i).name for i in range(getattr(model, count))]


def _expected_sensors(restraint_actuators: list[str]) -> list[str]:
    s = names.sensor
    return ([s(p, names.ACC) for p in names.SEGMENTS_ALL]
            + [s(p, names.ANGVEL) for p in names.SEGMENTS_ROT]
            + [s(p, names.ANGACC) for p in names.SEGMENTS_ROT]
            + [s(p, names.QUAT) for p in names.SEGMENTS_ROT]
            + [s(p, names.POS) for p in names.SEGMENTS_ALL]
            + [s(names.SEAT_BASE, names.QUAT), s(names.SEAT_BASE, names.POS)]
            + [s(part, names.CONTACT) for part in names.SEAT_PARTS]
            + [s(a, names.FORCE) for a in restraint_actuators])


@pytest.mark.parametrize("cm,posture,support", COMBINATIONS)
def test_the_built_model_has_the_tables_names(cm, posture, support):
    _, m = _compiled(cm, posture, support)
    bodies = _all(m, "body", "nbody")
    for seg in names.BODY_SEGMENTS + (names.SEAT_BASE, *names.SEAT_PARTS):
        assert seg in bodies
    assert (names.FOAM_FRAME in bodies) == (cm == "FE")
    assert m.body(names.OCCUPANT_ROOT).parentid[0] == 0  # the occupant hangs from the world
    # joints: the segments' joints on their segment, of the kind their name says
    for seg, joints in names.SEGMENT_JOINTS.items():
        for j in joints:
            kind, axis = names.joint_dof(j)
            assert m.body(m.joint(j).bodyid[0]).name == seg
            want = mujoco.mjtJoint.mjJNT_HINGE if kind == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE
            assert m.joint(j).type[0] == want
            assert list(m.jnt_axis[m.joint(j).id]) == [float(k == axis) for k in range(3)]
    named = {n for n in _all(m, "joint", "njnt") if n}
    occupant = {j for js in names.SEGMENT_JOINTS.values() for j in js}
    # cushion plates: a normal slide and a tilt, where the backrest's plates slide in-plane
    # also an up and a lateral slide
    plates = {n for n in named if n.endswith(("_tz", "_tilt", "_up", "_lat"))
              and n not in occupant}
    assert named == occupant | plates | {names.BASE_JOINT, names.OCCUPANT_JOINT}
    assert m.body(m.joint(names.BASE_JOINT).bodyid[0]).name == names.SEAT_BASE
    assert m.body(m.joint(names.OCCUPANT_JOINT).bodyid[0]).name == names.OCCUPANT_ROOT
    # sites and contact shapes on their segments
    for site, seg in names.SITE_SEGMENT.items():
        assert m.body(m.site(site).bodyid[0]).name == seg
    assert set(names.SITE_SEGMENT) == set(names.SEGMENTS_ALL)
    assert m.body(m.site(names.SEAT_REF).bodyid[0]).name == names.SEAT_BASE
    assert m.site(names.WORLD_REF).bodyid[0] == 0 and m.site(names.HEAD_SPACE_REF).bodyid[0] == 0
    assert m.body(m.site(names.HEAD_CTRL).bodyid[0]).name == "head"
    for shape, (seg, _) in names.CONTACT_SHAPES.items():
        assert m.body(m.geom(shape).bodyid[0]).name == seg
    # actuators: the drive first, the restraints, a PID per hinge, the head in space
    actuators = _all(m, "actuator", "nu")
    restraints = [a for a in actuators if a.startswith(names.RESTRAINT_PREFIX)]
    hinges = [j for js in names.SEGMENT_JOINTS.values() for j in js
              if names.joint_dof(j)[0] == "hinge"]
    assert actuators == (list(names.DRIVE_ACTUATORS) + restraints
                         + [names.pid_actuator(j) for j in hinges]
                         + [names.head_space_actuator(a) for a in names.AXES])
    points = dict(names.RESTRAINT_POINTS)
    for a in restraints:
        point, axis = next((p, a[len(names.restraint_actuator(p, "")):]) for p in points
                           if a.startswith(names.restraint_actuator(p, "")))
        assert a == names.restraint_actuator(point, axis)
        site = names.restraint_site(point, axis)
        assert m.actuator(a).trnid[0] == m.site(site).id
        assert m.actuator(a).trnid[1] == m.site(f"{site}_ref").id
    assert all(a.startswith(names.SETPOINT_PREFIXES) for a in actuators[6 + len(restraints):])
    # sensors: exactly those the table names
    assert _all(m, "sensor", "nsensor") == _expected_sensors(restraints)


def test_the_occupant_layout_is_the_tables():
    layout = body.occupant_layout(Anthropometry(75.0, 1.75), body.POSTURES["erect"])
    assert tuple(layout.frames) == names.BODY_SEGMENTS
    for seg, fr in layout.frames.items():
        assert tuple(j for j, _, _ in fr.joints) == names.SEGMENT_JOINTS[seg]
        assert all(kind == names.joint_dof(j)[0] for j, kind, _ in fr.joints)
    assert {c.name: (scene._contact_segment(c.name), c.surface) for c in layout.contacts} \
        == names.CONTACT_SHAPES
    assert [c.name for c in layout.contacts] == list(names.CONTACT_SHAPES)
    assert {site: seg for site, (seg, _) in layout.sites.items()} == names.SITE_SEGMENT


def test_each_joint_is_in_one_control_group():
    grouped = [j for js in names.JOINT_GROUPS.values() for j in js]
    assert sorted(grouped) == sorted(j for js in names.SEGMENT_JOINTS.values() for j in js)
    assert len(grouped) == len(set(grouped))
    tuning = model_tuning("erect", "MB_shear", "high")
    assert set(tuning.control.groups) == set(names.JOINT_GROUPS)


def test_joint_dof_reads_the_name_and_rejects_others():
    assert names.joint_dof("l5_ry") == ("hinge", 1)
    assert names.joint_dof("spine_tz") == ("slide", 2)
    for bad in ("l5", "l5_qy", "l5_rw", "l5ry"):
        with pytest.raises(ValueError, match="does not end in"):
            names.joint_dof(bad)


def test_enumerations_everywhere_are_the_tables():
    assert {t: tuple(i for i, _ in items) for t, items in interface.ENUMERATIONS.items()} \
        == names.ENUMERATION_ITEMS
    assert (config.CONTACT_MODELS, config.POSTURES, config.BACKREST_SUPPORTS) == (
        names.CONTACT_MODELS, names.POSTURES, names.BACKREST_SUPPORTS)
    for name, items in (("contact_model", names.CONTACT_MODELS), ("posture", names.POSTURES),
                        ("backrest_support", names.BACKREST_SUPPORTS)):
        assert names.ENUMERATION_ITEMS[interface.PARAMETER_BY_NAME[name].declared_type] == items
    assert tuple(body.POSTURES) == names.POSTURES
    assert tuple(scene.BACKREST_HEIGHT_M) == names.BACKREST_SUPPORTS
    default = inspect.signature(validation.validate).parameters["models"].default
    assert tuple(default) == names.CONTACT_MODELS
    assert (interface.SEGMENTS_ALL, interface.SEGMENTS_ROT, interface.SEAT_PARTS) == (
        names.SEGMENTS_ALL, names.SEGMENTS_ROT, names.SEAT_PARTS)


def _cli_options() -> list[tuple[str, argparse.Action]]:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [(command, action) for command, p in sub.choices.items() for action in p._actions]


def test_every_enumeration_the_cli_accepts_is_the_tables():
    # (one-seat replaced calibrate's --body-from by the flag --fix-body: no enumeration)
    items = {"--contact-model": names.CONTACT_MODELS, "--contact-models": names.CONTACT_MODELS,
             "--posture": names.POSTURES, "--backrest-support": names.BACKREST_SUPPORTS}
    default = ModelConfig()
    defaults = {"--contact-model": default.contact_model, "--posture": default.posture,
                "--backrest-support": default.backrest_support}
    seen = set()
    for command, action in _cli_options():
        option = next((o for o in action.option_strings if o in items), None)
        if option is None:
            continue
        seen.add(option)
        assert tuple(action.choices) == items[option], (command, option)
        if option in defaults:
            assert action.default == defaults[option], (command, option)
        elif option == "--contact-models":
            # calibrate fits on FE by default; MB_shear is identified from it
            expected = ("FE",) if command == "calibrate" else names.CONTACT_MODELS
            assert sorted(action.default) == sorted(expected), command
    assert seen == set(items)
    # the contract's defaults: MB_shear, erect, high
    assert (default.contact_model, default.posture, default.backrest_support) == tuple(
        interface.enum_name(interface.PARAMETER_BY_NAME[n].declared_type,
                            interface.PARAMETER_BY_NAME[n].start)
        for n in ("contact_model", "posture", "backrest_support"))
