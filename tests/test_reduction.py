"""MB_shear as a reduced model of FE: the measures, the identification's record, and the
default occupant's fidelity, at the identified amplitude and another (the other
configurations: tests/test_reduction_configurations.py)."""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.reduction import (FIT_OUTPUTS, IDENTIFIED_ON, OWN_FACTORS_ON, Reference,
                                 _residuals, candidate, fidelity, reference_of, relative_errors)
from seatmodel.seat.restraints import PARAMETER_NAMES, load_record

from fidelity_runs import assert_fidelity, lab_runs_xyz


class _Scaled:
    """A stand-in linear model whose transmissibility is the reference's times ``gain``."""

    def __init__(self, reference: Reference, gain: float) -> None:
        self.reference, self.gain = reference, gain

    def transmissibility(self, f, output, input):
        f_ref, h, _ = self.reference.by_axis[input[-1]]
        return self.gain * np.interp(f, f_ref, h[output].real) + 0j


def _reference() -> Reference:
    f = np.linspace(0.0, 12.0, 241)
    by_axis = {}
    for axis, outputs in FIT_OUTPUTS.items():
        h = {name: (1.0 + 0.5 * k + f) + 0j for k, name in enumerate(outputs)}
        coh = {name: np.where(f < 6.0, 0.99, 0.5) for name in outputs}
        by_axis[axis] = (f, h, coh)
    return Reference("erect", "high", by_axis)


def test_misfit_and_relative_error_measure_magnitude_ratio():
    ref = _reference()
    assert np.all(_residuals(ref, _Scaled(ref, 1.0)) == 0.0)
    # the residuals' sum of squares is the sum over outputs of each one's mean square
    r = _residuals(ref, _Scaled(ref, 1.25))
    assert float(r @ r) == pytest.approx(sum(map(len, FIT_OUTPUTS.values())) * 0.25 ** 2)
    err = relative_errors(ref, _Scaled(ref, 1.25))
    assert set(err) == {f"{a}:{o}" for a, outs in FIT_OUTPUTS.items() for o in outs}
    assert all(v == pytest.approx(0.25) for v in err.values())


def test_the_fit_steps_far_enough_to_see_past_rounding_noise(monkeypatch):
    """The fit's Jacobian takes real steps: a stand-in linear model whose |H| is the
    reference's times exp(A (log f - log f_true)) (a full-rank A, one row per output) and
    carries a relative noise of 1e-5 (MB_shear's re-settled linear model, measured: a
    change of 1.5e-8 in one log factor moved its relative |H| by up to about 1e-5) is fitted to
    f_true from factors 1. scipy's relative step at log-factor 0 (1.5e-8) sees only the
    noise: with it the fit stopped at factors 1."""
    import zlib

    import seatmodel.reduction as reduction

    ref = _reference()
    names = list(PARAMETER_NAMES)
    outputs = [(axis, o) for axis, outs in FIT_OUTPUTS.items() for o in outs]
    a = np.random.default_rng(1).normal(size=(len(outputs), len(names)))
    true = {n: 1.0 for n in names} | {"restraint.pelvis.stiffness_x": 1.4,
                                       "restraint.back.damping_z": 0.7}

    class StandIn:
        def __init__(self, factors):
            self.z = np.log([factors.get(n, 1.0) / true[n] for n in names])
            self.noise = np.random.default_rng(zlib.crc32(self.z.tobytes()))  # same z, same noise

        def transmissibility(self, f, output, input):
            f_ref, h, _ = ref.by_axis[input[-1]]
            gain = np.exp(a[outputs.index((input[-1], output))] @ self.z)
            noise = 1.0 + 1e-5 * self.noise.standard_normal()  # smooth in f, as a model's
            return gain * noise * np.interp(f, f_ref, h[output].real) + 0j

    monkeypatch.setattr(reduction, "candidate",
                        lambda posture, support, factors: StandIn(factors))
    fit = reduction.fit_restraints([ref], log=lambda _: None)
    for name in names:
        assert fit.factors[name] == pytest.approx(true[name], rel=0.01), name
    assert fit.misfit < 1e-6 < fit.misfit_start


def test_the_record_identified_every_restraint_factor_and_improved_the_misfit():
    record = load_record()
    assert set(record["factors"]) == set(PARAMETER_NAMES)
    assert [tuple(c) for c in record["identified_on"]] == list(IDENTIFIED_ON)
    assert 0.0 < record["misfit"] < record["misfit_start"]
    after = record["mean_relative_difference_after"]["erect/high"]
    before = record["mean_relative_difference_before"]["erect/high"]
    assert set(after) == set(before) == {f"{a}:{o}" for a, outs in FIT_OUTPUTS.items()
                                         for o in outs}


def test_configurations_identified_on_their_own_are_in_the_record_and_improved():
    own = load_record()["configurations"]
    assert set(own) == {f"{p}/{s}" for p, s in OWN_FACTORS_ON}
    assert not set(OWN_FACTORS_ON) & set(IDENTIFIED_ON)
    for key, entry in own.items():
        assert set(entry["factors"]) == set(PARAMETER_NAMES)
        assert [tuple(c) for c in entry["identified_on"]] == [tuple(key.split("/"))]
        assert 0.0 < entry["misfit"] < entry["misfit_start"]
        assert set(entry["mean_relative_difference_after"]) == {key}


@pytest.mark.slow
def test_the_record_is_what_the_identification_measures(lab_runs):
    """The shipped record's errors at the identified factors, measured again (FE's 60 s
    reference runs, MB_shear's linear model). To 2e-6 absolute in a mean relative difference
    (0.0002 percentage points): measured again, x:pelvis.alpha_y came out 2.7e-7 from the
    record (1.06e-5 relative); the reference's rounding also differs between x86-64 CPUs.
    Any change to the identification moves them by far more."""
    record = load_record()
    assert IDENTIFIED_ON == (("erect", "high"),)  # the default occupant: the session's runs
    ref = reference_of("erect", "high", lab_runs_xyz(lab_runs, "FE", "erect", "high", 0.3))
    again = relative_errors(ref, candidate(*IDENTIFIED_ON[0], record["factors"]))
    for name, value in record["mean_relative_difference_after"]["erect/high"].items():
        assert again[name] == pytest.approx(value, rel=1e-5, abs=2e-6), name


@pytest.mark.slow
@pytest.mark.parametrize("rms", [
    0.3,  # identified here (with FE's 0.3 m/s2 runs)
    1.0,  # prediction: another amplitude
])
def test_mb_shear_is_fes_reduced_model_for_the_default_occupant(lab_runs, rms):
    """With the shipped defaults MB_shear gives FE's transmissibility (the limits of
    :func:`fidelity_runs.assert_fidelity`); the other configurations:
    tests/test_reduction_configurations.py."""
    assert_fidelity(fidelity(lab_runs_xyz(lab_runs, "FE", "erect", "high", rms),
                             lab_runs_xyz(lab_runs, "MB_shear", "erect", "high", rms)))
