"""Postural-control parameters: scaling to the occupant's body."""

from __future__ import annotations

import mujoco
import pytest

from seatmodel.config import ModelConfig
from seatmodel.control import (JOINT_GROUPS, REFERENCE_BODY, SLIDE_GROUPS, model_tuning,
                               scaled_to_body)
from seatmodel.scene import build_scene


def test_reference_body_is_unchanged():
    control = model_tuning("erect", "MB_shear", "high").control
    assert scaled_to_body(control, *REFERENCE_BODY) == control


def test_joint_parameters_scale_for_dynamic_similarity():
    """Hinges with m L^2 (as segment inertias), slides with m (as segment masses)."""
    control = model_tuning("slouched", "FE", "low").control
    mass, stature = 100.0, 1.90
    s_slide = mass / REFERENCE_BODY[0]
    s_hinge = s_slide * (stature / REFERENCE_BODY[1]) ** 2
    scaled = scaled_to_body(control, mass, stature)
    for group, jc in control.groups.items():
        s = s_slide if group in SLIDE_GROUPS else s_hinge
        new = scaled.groups[group]
        for name in ("stiffness", "damping", "kp", "ki", "kd"):
            assert getattr(new, name) == pytest.approx(getattr(jc, name) * s), (group, name)
    assert scaled.head_kp == pytest.approx(control.head_kp * s_hinge)
    assert scaled.head_kd == pytest.approx(control.head_kd * s_hinge)
    assert scaled.neural_lag_s == control.neural_lag_s


def test_generated_model_carries_the_scaled_joints():
    """The MJCF of a heavier, taller occupant has the scaled stiffness; the seat does not."""
    ref = mujoco.MjModel.from_xml_string(build_scene(ModelConfig("MB_shear")).xml)
    big = mujoco.MjModel.from_xml_string(build_scene(
        ModelConfig("MB_shear", body_mass_kg=120.0, stature_m=2.0)).xml)
    s_slide = 120.0 / REFERENCE_BODY[0]
    s_hinge = s_slide * (2.0 / REFERENCE_BODY[1]) ** 2
    for group, joints in JOINT_GROUPS.items():
        expected = s_slide if group in SLIDE_GROUPS else s_hinge
        for j in joints:
            ratio = big.joint(j).stiffness[0] / ref.joint(j).stiffness[0]
            assert ratio == pytest.approx(expected, rel=1e-6), j
    # cushion plates are the seat's: unchanged
    assert big.joint("pan_buttock_l_tz").stiffness[0] == ref.joint("pan_buttock_l_tz").stiffness[0]
