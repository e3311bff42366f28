"""The parameter program: the MJCF of any continuous parameters from one fitted program.

The program must reproduce the builder (``build_scene``) field by field in the compiled
model, at the defaults exactly and elsewhere to the builder's printed precision, and it must
refuse a builder whose numbers are not linear in the features or whose structure changes.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from seatmodel import parametric
from seatmodel.config import BACKREST_SUPPORTS, CONTACT_MODELS, POSTURES, ModelConfig
from seatmodel.control import model_tuning
from seatmodel.parametric import _default_config, _sample_configs, parametric_model
from seatmodel.scene import build_scene

#: Compiled-model fields compared: masses, inertias, positions, joints, actuators, contacts.
FIELDS = ("body_pos", "body_quat", "body_ipos", "body_mass", "body_inertia", "jnt_stiffness",
          "dof_damping", "dof_armature", "geom_size", "geom_pos", "site_pos", "site_quat",
          "actuator_gainprm", "actuator_biasprm", "actuator_dynprm", "pair_friction",
          "pair_solref", "flex_friction")


def _compiled(xml: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(xml)


@pytest.mark.parametrize("cm,posture,support", list(itertools.product(
    CONTACT_MODELS, POSTURES, BACKREST_SUPPORTS)))
def test_default_parameters_give_the_builders_model_exactly(cm, posture, support):
    config = _default_config(cm, posture, support)
    got = _compiled(parametric_model(cm, posture, support).xml(config))
    want = _compiled(build_scene(config).xml)
    for name in FIELDS:
        assert np.array_equal(getattr(got, name), getattr(want, name)), name
    assert got.opt.timestep == want.opt.timestep


@pytest.mark.parametrize("cm", CONTACT_MODELS)
def test_random_parameters_follow_the_builder_field_by_field(cm):
    """Ten draws across the contract's ranges per contact model (posture and backrest
    varied too): every compiled field within 1e-7 of the builder's own model (the builder
    prints 9 significant digits; geom radii 6, so 1e-5 there)."""
    combos = list(itertools.product(POSTURES, BACKREST_SUPPORTS))
    for k, config in enumerate(_sample_configs(ModelConfig(contact_model=cm), 10, seed=7)):
        posture, support = combos[k % len(combos)]
        config = ModelConfig(**{**config.__dict__, "posture": posture,
                                "backrest_support": support})
        got = _compiled(parametric_model(cm, posture, support).xml(config))
        want = _compiled(build_scene(config).xml)
        for name in FIELDS:
            a, b = getattr(got, name), getattr(want, name)
            # geom radii are printed with 6 digits: ten of their rounding steps is 1e-5
            rtol = 1e-5 if name == "geom_size" else 1e-7
            np.testing.assert_allclose(a, b, rtol=rtol, atol=1e-9, err_msg=f"{name}, {config}")
        assert got.opt.timestep == config.timestep_s
        # the parameters really reach the model: the occupant weighs body.mass
        occupant = [model_id for model_id in range(got.nbody)
                    if got.body(model_id).name in _occupant(got)]
        assert got.body_mass[occupant].sum() == pytest.approx(config.body_mass_kg, rel=1e-7)


def _occupant(model: mujoco.MjModel) -> set[str]:
    """Names of the occupant's bodies (the pelvis subtree)."""
    root = model.body("pelvis").id
    return {model.body(i).name for i in range(model.nbody)
            if i == root or _ancestor(model, i, root)}


def _ancestor(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        body = model.body_parentid[body]
        if body == root:
            return True
    return False


def test_program_text_round_trips():
    pm = parametric_model("FE", "erect", "high")
    text = pm.program().splitlines()
    assert text[1].split()[2:] == list(parametric.FEATURE_NAMES)
    assert int(text[3].split()[1]) == pm.n_slots == pm.skeleton().count(parametric.SLOT)
    rows = np.array([[float(x) for x in ln.split()] for ln in text[4:4 + pm.n_slots]])
    assert text[4 + pm.n_slots] == f"copies {len(pm.copies)}"
    assert np.array_equal(rows[:, 0], pm.values)
    assert np.array_equal(rows[:, 1:], pm.coefficients)


def _patched_builder(monkeypatch, change):
    real = parametric.build_scene

    def fake(config, tuning=None):
        info = real(config, tuning)
        info.xml = change(info.xml, config)
        return info

    monkeypatch.setattr(parametric, "build_scene", fake)


def test_a_number_that_is_not_linear_in_the_features_is_refused(monkeypatch):
    _patched_builder(monkeypatch, lambda xml, c: xml.replace(
        "</mujoco>", f'<custom><numeric name="m2" data="{c.body_mass_kg ** 2:.9g}"/>'
        "</custom></mujoco>"))
    with pytest.raises(ValueError, match="not linear in the features"):
        parametric.fit_parametric_model("MB_shear", "erect", "high",
                                        model_tuning("erect", "MB_shear", "high"))


def test_a_structure_that_changes_with_the_parameters_is_refused(monkeypatch):
    _patched_builder(monkeypatch, lambda xml, c: xml.replace(
        "</mujoco>", "<custom><text name='heavy' data='yes'/></custom></mujoco>")
        if c.body_mass_kg > 100 else xml)
    with pytest.raises(ValueError, match="structure changes"):
        parametric.fit_parametric_model("MB_shear", "erect", "high",
                                        model_tuning("erect", "MB_shear", "high"))
