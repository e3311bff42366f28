"""MB_shear as a reduced model of FE: the misfit and its identification."""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.interface import PARAMETER_BY_NAME
from seatmodel.reduction import (FIT_OUTPUTS, Reference, load_record, misfit, relative_errors)


class _Scaled:
    """A stand-in linear model whose transmissibility is the reference's times ``gain``."""

    def __init__(self, reference: Reference, gain: float) -> None:
        self.reference, self.gain = reference, gain

    def transmissibility(self, f, output, input):
        axis = input[-1]
        f_ref, h, _ = self.reference.by_axis[axis]
        return self.gain * np.interp(f, f_ref, h[output].real) + 0j


def _reference() -> Reference:
    f = np.linspace(0.0, 12.0, 241)
    by_axis = {}
    for axis, outputs in FIT_OUTPUTS.items():
        h = {name: (1.0 + 0.5 * k + f) + 0j for k, name in enumerate(outputs)}
        coh = {name: np.where(f < 6.0, 0.99, 0.5) for name in outputs}
        by_axis[axis] = (f, h, coh)
    return Reference(by_axis)


def test_misfit_and_relative_error_measure_magnitude_ratio():
    ref = _reference()
    assert misfit(ref, _Scaled(ref, 1.0)) == pytest.approx(0.0, abs=1e-24)
    assert misfit(ref, _Scaled(ref, 2.0)) == pytest.approx(np.log(2.0) ** 2)
    # the same in both directions in log terms; relative error is the paper's measure
    assert misfit(ref, _Scaled(ref, 0.5)) == pytest.approx(misfit(ref, _Scaled(ref, 2.0)))
    err = relative_errors(ref, _Scaled(ref, 1.25))
    assert set(err) == {f"{a}:{o}" for a, outs in FIT_OUTPUTS.items() for o in outs}
    assert all(v == pytest.approx(0.25) for v in err.values())


def test_contract_defaults_are_the_identified_restraints():
    record = load_record()
    for name in ("restraint.stiffness", "restraint.damping"):
        assert PARAMETER_BY_NAME[name].start == pytest.approx(record[name], rel=5e-3), name
    after = record["mean_relative_difference_after"]
    before = record["mean_relative_difference_before"]
    assert record["misfit"] > 0.0 and set(after) == set(before)
    # the fit minimises the log misfit (not the mean relative differences, only reported):
    # the identified restraints are no worse than the contract's starting values by it
    assert record["misfit"] <= record["misfit_start"]


@pytest.mark.slow
def test_the_record_is_what_the_identification_measures():
    """The shipped record's errors at the identified restraints, measured again.

    To 1e-5: FE's fore-aft runs behind the record round differently on another x86-64 CPU.
    The record was written on an Intel Xeon; on an AMD EPYC, with the same MuJoCo, numpy and
    scipy, they come out up to 1.0e-6 apart (x:pelvis.alpha_y, 2026-12-17). Any change
    to the identification itself moves them by far more."""
    from seatmodel.linear import linearize
    from seatmodel.reduction import fe_reference

    record = load_record()
    ref = fe_reference()
    model = linearize("MB_shear", {"restraint.stiffness": record["restraint.stiffness"],
                                   "restraint.damping": record["restraint.damping"]})
    again = relative_errors(ref, model)
    for name, value in record["mean_relative_difference_after"].items():
        assert again[name] == pytest.approx(value, rel=1e-5, abs=1e-9), name
    assert misfit(ref, model) == pytest.approx(record["misfit"], rel=1e-5)
    k0, c0 = record["start"]
    start = linearize("MB_shear", {"restraint.stiffness": k0, "restraint.damping": c0})
    assert misfit(ref, start) == pytest.approx(record["misfit_start"], rel=1e-6)
