"""``MB_shear`` as a reduced model of ``FE``: its point restraints identified from the foam.

The seed paper concludes that the multibody backrest with shear restraints gives outcomes
comparable to the FE foam backrest. Here that conclusion is a method: the restraint stiffness
and damping of ``MB_shear`` (the FMU parameters ``restraint.stiffness`` and
``restraint.damping``) are those that bring its fore-aft and lateral transmissibility closest
to ``FE``'s, with the same occupant and the same seat.

- Reference: ``FE`` driven by the reference experiments' signal (random 0.1-12 Hz,
  0.3 m/s2 rms, 60 s) in x and in y, H1 estimates (:func:`seatmodel.analysis.transmissibility`)
  of the fitted outputs: what a measurement of the foam seat would give, with no
  small-signal assumption (at earlier calibrations ``FE``'s back contacts changed state at
  this amplitude in lateral excitation).
- Candidate: ``MB_shear``'s linear model (:func:`seatmodel.linearize`), which agrees with its
  random-input estimate (``tests/test_linear.py``), evaluated at the same frequencies.
- Outputs: pelvis, trunk and head translation in the excitation axis and rotation about the
  perpendicular horizontal axis (pitch in x, roll in y), 0.5-8 Hz, bins where ``FE``'s
  coherence exceeds :data:`MIN_COHERENCE`.
- Misfit: mean squared log ratio of the magnitudes over bins, averaged over outputs; searched
  over log stiffness and log damping within :data:`STIFFNESS_BOUNDS_N_PER_M` and
  :data:`DAMPING_BOUNDS_N_S_PER_M` (Nelder-Mead from the contract's starting values).
- Report per output: mean relative difference of ``|H|`` over the band, the paper's measure.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

#: Fitted outputs per excitation axis: (translation, rotation) names.
FIT_OUTPUTS: dict[str, tuple[str, ...]] = {
    "x": ("pelvis.a_x", "trunk.a_x", "head.a_x", "pelvis.alpha_y", "trunk.alpha_y",
          "head.alpha_y"),
    "y": ("pelvis.a_y", "trunk.a_y", "head.a_y", "pelvis.alpha_x", "trunk.alpha_x",
          "head.alpha_x"),
}
FIT_BAND_HZ = (0.5, 8.0)
MIN_COHERENCE = 0.9
STIFFNESS_BOUNDS_N_PER_M = (500.0, 2e5)
DAMPING_BOUNDS_N_S_PER_M = (10.0, 1e4)
REFERENCE_DURATION_S = 60.0
REFERENCE_RMS = 0.3


@dataclass(frozen=True)
class Reference:
    """``FE``'s estimated transmissibility: frequencies ``f`` (Hz), ``h`` output -> complex
    array, ``coherence`` output -> array, per axis in ``by_axis``."""

    by_axis: Mapping[str, tuple[np.ndarray, dict, dict]]


@dataclass
class RestraintFit:
    """Result: restraint stiffness (N/m) and damping (N.s/m), the misfit (what the fit
    minimises) at the result and at the start (contract starting values), and per (axis,
    output) the mean relative difference of ``|H|`` of ``MB_shear`` against ``FE`` before
    and after (reported, not minimised)."""

    stiffness_n_per_m: float
    damping_n_s_per_m: float
    misfit: float
    start: tuple[float, float]
    misfit_start: float = float("nan")
    error_before: dict[str, float] = field(default_factory=dict)
    error_after: dict[str, float] = field(default_factory=dict)
    evaluations: int = 0
    wall_s: float = 0.0


def fe_reference(parameters: Mapping[str, object] | None = None, *,
                 duration_s: float = REFERENCE_DURATION_S, rms: float = REFERENCE_RMS,
                 seed: int = 0) -> Reference:
    """Run ``FE`` in x and y on the reference signal; H1 transmissibility per fitted output."""
    from .analysis import transmissibility
    from .simulator import simulate
    from .studies import LAB_FS_HZ, LabRun

    params = {k: v for k, v in dict(parameters or {}).items() if k != "contact_model"}
    by_axis = {}
    for axis, outputs in FIT_OUTPUTS.items():
        t, acc = LabRun("FE", axis, duration_s, rms, seed).record()
        res = simulate(t, acc, "FE", params)
        x = res[f"seat.a_{axis}"]
        h, coh = {}, {}
        f = None
        for name in outputs:
            f, h[name], coh[name] = transmissibility(x, res[name], LAB_FS_HZ)
        by_axis[axis] = (f, h, coh)
    return Reference(by_axis)


def _band(f: np.ndarray) -> np.ndarray:
    return (f >= FIT_BAND_HZ[0]) & (f <= FIT_BAND_HZ[1])


def _magnitudes(reference: Reference, model):
    """Per fitted output: ``"<axis>:<output>"``, ``|H|`` of the linear ``model`` and of
    ``reference`` on the band's bins of sufficient coherence."""
    for axis, (f, h, coh) in reference.by_axis.items():
        band = _band(f)
        for name, h_ref in h.items():
            use = band & (coh[name] > MIN_COHERENCE)
            h_mod = model.transmissibility(f[use], name, f"seat.a_{axis}")
            yield f"{axis}:{name}", np.abs(h_mod), np.abs(h_ref[use])


def relative_errors(reference: Reference, model) -> dict[str, float]:
    """Mean relative difference of ``|H|`` of the linear ``model`` against ``reference`` per
    ``"<axis>:<output>"`` over the band, on bins of sufficient coherence."""
    return {key: float(np.mean(np.abs(m - r) / r))
            for key, m, r in _magnitudes(reference, model)}


def misfit(reference: Reference, model) -> float:
    """Mean over outputs of the mean squared log ratio of ``|H|`` (model / reference)."""
    return float(np.mean([np.mean(np.log(m / r) ** 2)
                          for _, m, r in _magnitudes(reference, model)]))


def fit_restraints(reference: Reference, parameters: Mapping[str, object] | None = None, *,
                   start: tuple[float, float] | None = None, max_evaluations: int = 60,
                   log: Callable[[str], None] = print) -> RestraintFit:
    """Identify ``MB_shear``'s restraint stiffness and damping from ``reference``."""
    from scipy.optimize import minimize

    from .interface import PARAMETER_BY_NAME
    from .linear import linearize

    if start is None:
        start = (float(PARAMETER_BY_NAME["restraint.stiffness"].start),
                 float(PARAMETER_BY_NAME["restraint.damping"].start))
    lo = np.log([STIFFNESS_BOUNDS_N_PER_M[0], DAMPING_BOUNDS_N_S_PER_M[0]])
    hi = np.log([STIFFNESS_BOUNDS_N_PER_M[1], DAMPING_BOUNDS_N_S_PER_M[1]])
    base = {k: v for k, v in dict(parameters or {}).items() if k != "contact_model"}
    t0 = time.perf_counter()
    count = 0

    def model_at(z: np.ndarray):
        k, c = np.exp(np.clip(z, lo, hi))
        return linearize("MB_shear", {**base, "restraint.stiffness": float(k),
                                      "restraint.damping": float(c)})

    def objective(z: np.ndarray) -> float:
        nonlocal count
        count += 1
        value = misfit(reference, model_at(z))
        # outside the bounds: the clipped model's misfit plus a penalty that leads back in
        value += float(np.sum(np.maximum(z - hi, 0.0) ** 2 + np.maximum(lo - z, 0.0) ** 2))
        log(f"restraint fit {count}: k {math.exp(z[0]):.4g} N/m, c {math.exp(z[1]):.4g} "
            f"N.s/m, misfit {value:.5f}")
        return value

    z0 = np.log(start)
    model0 = model_at(z0)
    before = relative_errors(reference, model0)
    misfit0 = misfit(reference, model0)
    res = minimize(objective, z0, method="Nelder-Mead",
                   options={"maxfev": max_evaluations, "xatol": 0.02, "fatol": 1e-5,
                            "initial_simplex": [z0, z0 + [0.7, 0.0], z0 + [0.0, 0.7]]})
    z = np.clip(res.x, lo, hi)
    k, c = (float(v) for v in np.exp(z))
    after = relative_errors(reference, model_at(z))
    return RestraintFit(k, c, float(res.fun), start, misfit0, before, after, count,
                        time.perf_counter() - t0)


#: Package data file recording the identification behind the contract's restraint defaults.
RECORD_FILE = "mb_shear_restraints.json"


def fit_record(fit: RestraintFit) -> dict:
    """JSON-ready record of ``fit`` (``data/calibrated/mb_shear_restraints.json``)."""
    return {"restraint.stiffness": fit.stiffness_n_per_m,
            "restraint.damping": fit.damping_n_s_per_m,
            "about": "MB_shear's point restraints identified from FE (seatmodel.reduction): "
                     f"{REFERENCE_DURATION_S:g} s, {REFERENCE_RMS:g} m/s2 rms random runs of FE "
                     f"in x and y, outputs {', '.join(FIT_OUTPUTS['x'] + FIT_OUTPUTS['y'])}, "
                     f"{FIT_BAND_HZ[0]:g}-{FIT_BAND_HZ[1]:g} Hz, coherence > {MIN_COHERENCE:g}",
            "misfit": fit.misfit, "start": list(fit.start), "misfit_start": fit.misfit_start,
            "mean_relative_difference_before": fit.error_before,
            "mean_relative_difference_after": fit.error_after,
            "evaluations": fit.evaluations, "wall_s": fit.wall_s}


def load_record() -> dict:
    """The shipped record of the identification."""
    import json
    from importlib import resources

    return json.loads(resources.files("seatmodel").joinpath("data", "calibrated",
                                                            RECORD_FILE).read_text())


if __name__ == "__main__":  # python -m seatmodel.reduction: identify and write the record
    import json
    from importlib import resources

    fit = fit_restraints(fe_reference())
    path = resources.files("seatmodel").joinpath("data", "calibrated", RECORD_FILE)
    path.write_text(json.dumps(fit_record(fit), indent=1) + "\n")
    print(f"restraint.stiffness {fit.stiffness_n_per_m:.6g} N/m, restraint.damping "
          f"{fit.damping_n_s_per_m:.6g} N.s/m; put them into seatmodel/interface.py")
