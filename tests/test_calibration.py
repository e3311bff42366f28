"""Calibration: parameter mapping, bounds, reproducibility, checkpoint/resume (short runs)."""

from __future__ import annotations

import json
from importlib import resources

import pytest

from seatmodel.calibration import (BODY_PARAMETERS, Problem, apply_parameters, calibrate,
                                   parameter_bounds, shipped_body_parameters, VERTICAL_BOUNDS)
from seatmodel.control import model_tuning


def test_apply_parameters_maps_values_physically():
    base = model_tuning("erect", "MB_shear", "high")
    t = apply_parameters(base, {"cushion_pan_k": 1e5, "cushion_pan_zeta": 0.5, "spine_k": 2e5,
                                "spine_zeta": 0.2, "neck_kp": 40.0, "neural_lag_s": 0.08})
    k, c = t.cushion_pan
    assert k == 1e5 and c == pytest.approx(0.5 * 2 * (1e5 * 0.6 * 75.0) ** 0.5)
    assert t.control.groups["spine_compression"].stiffness == 2e5
    assert t.control.groups["lower_neck"].kp == t.control.groups["upper_neck"].kp == 40.0
    assert t.control.neural_lag_s == 0.08
    assert t.cushion_backrest == base.cushion_backrest  # untouched


def test_bounds_per_model():
    names = {b.name for b in parameter_bounds("FE")}
    assert "foam_young_modulus_pa" in names and "cushion_backrest_k" not in names
    assert {b.name for b in parameter_bounds("MB_shear", frf=True)} >= {"lumbar_kp", "neural_lag_s"}
    for b in VERTICAL_BOUNDS:
        assert b.from_unit(b.to_unit(0.5 * (b.low + b.high))) == pytest.approx(0.5 * (b.low + b.high))
        assert b.from_unit(-1.0) == pytest.approx(b.low, rel=1e-12)
        assert b.from_unit(2.0) == pytest.approx(b.high, rel=1e-12)


def test_body_from_another_model_is_held_not_searched():
    fixed = shipped_body_parameters("MB_shear")
    shipped = json.loads(resources.files("seatmodel").joinpath(
        "data", "calibrated", "MB_shear.json").read_text())["parameters"]
    assert dict(fixed) == {n: shipped[n] for n in BODY_PARAMETERS}
    problem = Problem("MB_friction", fixed=fixed)
    searched = {b.name for b in problem.bounds()}
    assert searched.isdisjoint(BODY_PARAMETERS) and "cushion_pan_k" in searched
    values = problem.values({"cushion_pan_k": 5e4})
    assert values["spine_k"] == shipped["spine_k"] and values["cushion_pan_k"] == 5e4
    with pytest.raises(ValueError, match="no shipped calibration of FE_x"):
        shipped_body_parameters("FE_x")


@pytest.mark.slow
def test_short_calibration_is_reproducible_and_resumable(tmp_path):
    problem = Problem("MB_shear", duration_s=6.0)
    a = calibrate(problem, tmp_path / "a", maxiter=1, popsize=2, seed=7, progress=False,
                  resume=False, workers=2)
    b = calibrate(problem, tmp_path / "b", maxiter=1, popsize=2, seed=7, progress=False,
                  resume=False, workers=2)
    assert a["parameters"] == b["parameters"]
    for bound in parameter_bounds("MB_shear"):
        assert bound.low <= a["parameters"][bound.name] <= bound.high
    assert (tmp_path / "a" / "objective_log.csv").read_text().count("\n") == 2
    # resume from the checkpoint: one more generation, history continues, never worse
    c = calibrate(problem, tmp_path / "a", maxiter=2, popsize=2, seed=7, progress=False,
                  workers=2)
    hist = c["history"]
    assert [h["generation"] for h in hist] == [1, 2]
    assert hist[1]["best_objective"] <= hist[0]["best_objective"] + 1e-12
    saved = json.loads((tmp_path / "a" / "result.json").read_text())
    assert saved["tuning"]["cushion_pan"][0] == pytest.approx(c["parameters"]["cushion_pan_k"])
