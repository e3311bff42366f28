"""``MB_shear`` as a reduced model of ``FE``: its point restraints identified from the foam.

The seed paper concludes that the multibody backrest with shear restraints gives outcomes
comparable to the FE foam backrest. Here that conclusion is a method. The MB backrest is the
foam as virtual tests measure it (:mod:`seatmodel.seat.backrest`), and each restraint starts
from the seat it stands in for (:func:`seatmodel.seat.restraints.physical_values`). This
module identifies one factor per restraint parameter (point, direction, stiffness or damping)
that brings ``MB_shear``'s response closest to ``FE``'s, with the same occupant and seat:

- Reference: ``FE`` driven by the reference experiments' signal (random 0.1-12 Hz,
  0.3 m/s2 rms, 60 s) in x, y and z; H1 estimates (:func:`seatmodel.analysis.transmissibility`)
  of the fitted outputs: what a measurement of the foam seat would give.
- Candidate: ``MB_shear``'s linear model (:func:`seatmodel.linearize`) with the restraint
  parameters set to seat value times factor, at the reference's frequencies.
- Outputs: pelvis, trunk and head translation in the excitation axis and rotation (pitch in x
  and z, roll in y), and in z the seat force (the apparent mass), 0.5-8 Hz, bins where
  ``FE``'s coherence exceeds :data:`MIN_COHERENCE`.
- Misfit: the mean over outputs of the mean squared relative difference of ``|H|``; searched
  over the logarithms of the factors within :data:`FACTOR_BOUNDS` (``scipy.optimize.
  least_squares``, from factors 1). Reported per output: the mean relative difference of
  ``|H|`` over the band, the paper's and the acceptance's measure.

The shared factors are identified on :data:`IDENTIFIED_ON` (the default occupant's
configuration) and shipped for every configuration but those of :data:`OWN_FACTORS_ON`, which
the shared set does not serve (measured, ``docs/one_seat.md``) and which get factors
identified on themselves alone: a table, as the indentation's. Every other configuration is a
prediction (tests and ``docs/one_seat.md``).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from .seat.restraints import PARAMETER_NAMES, RECORD_FILE, configuration_key, physical_values

#: Fitted outputs per excitation axis: (translations, rotations) names.
FIT_OUTPUTS: dict[str, tuple[str, ...]] = {
    "x": ("pelvis.a_x", "trunk.a_x", "head.a_x", "pelvis.alpha_y", "trunk.alpha_y",
          "head.alpha_y"),
    "y": ("pelvis.a_y", "trunk.a_y", "head.a_y", "pelvis.alpha_x", "trunk.alpha_x",
          "head.alpha_x"),
    "z": ("pelvis.a_z", "trunk.a_z", "head.a_z", "pelvis.alpha_y", "trunk.alpha_y",
          "head.alpha_y", "seat.F_z"),
}
FIT_BAND_HZ = (0.5, 8.0)
MIN_COHERENCE = 0.9
#: Factors on the seat values are searched within these bounds.
FACTOR_BOUNDS = (0.1, 10.0)
#: Where the back's plates slide in-plane (two shapes on the foam), the back restraint's damper
#: acts between the back and a 2 kg plate, explicitly in the 1 ms Euler step; the search keeps
#: its damping c on one plate within c dt / m <= this (measured unstable at 3.7: slouched /
#: low, back damping_z at 8 times its seat value).
PLATE_DAMPING_CDT_OVER_M = 1.5
#: Finite-difference step of the fit's Jacobian, in the logarithm of a factor (5 %).
FD_STEP = 0.05
REFERENCE_DURATION_S = 60.0
REFERENCE_RMS = 0.3
#: The configurations (posture, backrest support) the factors are identified on.
IDENTIFIED_ON: tuple[tuple[str, str], ...] = (("erect", "high"),)
#: The configurations identified on their own (each alone), in place of the shared factors.
OWN_FACTORS_ON: tuple[tuple[str, str], ...] = (("erect", "middle"), ("slouched", "low"),
                                                ("slouched", "middle"), ("slouched", "high"))


@dataclass(frozen=True)
class Reference:
    """``FE``'s estimated transmissibility of one configuration: per axis in ``by_axis`` the
    frequencies ``f`` (Hz), output -> complex ``h`` and output -> ``coherence``."""

    posture: str
    backrest_support: str
    by_axis: Mapping[str, tuple[np.ndarray, dict, dict]]


@dataclass
class RestraintFit:
    """Result: the factor of every restraint parameter, the misfit (what the fit minimises)
    at the result and at factors 1, and per configuration and ``"<axis>:<output>"`` the mean
    relative difference of ``|H|`` of ``MB_shear`` against ``FE`` before and after."""

    factors: dict[str, float]
    misfit: float
    misfit_start: float
    identified_on: tuple[tuple[str, str], ...]
    error_before: dict[str, dict[str, float]] = field(default_factory=dict)
    error_after: dict[str, dict[str, float]] = field(default_factory=dict)
    evaluations: int = 0
    wall_s: float = 0.0


def lab_runs(contact_model: str, posture: str = "erect", support: str = "high",
             rms: float = REFERENCE_RMS, duration_s: float = REFERENCE_DURATION_S,
             seed: int = 0) -> dict:
    """Runs of ``contact_model`` on the reference signal in x, y and z (seatmodel.simulate),
    ``duration_s * 1 kHz`` samples as calibration's (``studies.LabRun.record``)."""
    from .simulator import simulate
    from .studies import LAB_FS_HZ, LabRun

    out = {}
    for axis in "xyz":
        t, acc = LabRun(contact_model, axis, duration_s - 1.0 / LAB_FS_HZ, rms, seed).record()
        out[axis] = simulate(t, acc, contact_model, {"posture": posture,
                                                    "backrest_support": support})
    return out


def reference_of(posture: str, backrest_support: str, runs: Mapping[str, Mapping]
                 ) -> Reference:
    """H1 transmissibility of the fitted outputs of lab ``runs`` (axis -> run)."""
    from .analysis import transmissibility
    from .studies import LAB_FS_HZ

    by_axis = {}
    for axis, outputs in FIT_OUTPUTS.items():
        run = runs[axis]
        x = run[f"seat.a_{axis}"]
        h, coh = {}, {}
        f = None
        for name in outputs:
            f, h[name], coh[name] = transmissibility(x, run[name], LAB_FS_HZ)
        by_axis[axis] = (f, h, coh)
    return Reference(posture, backrest_support, by_axis)


def fe_reference(posture: str = "erect", backrest_support: str = "high", *,
                 rms: float = REFERENCE_RMS, seed: int = 0) -> Reference:
    """``FE`` run in x, y and z on the reference signal; H1 transmissibility per output."""
    return reference_of(posture, backrest_support,
                        lab_runs("FE", posture, backrest_support, rms, seed=seed))


def _pairs(reference: Reference, response: Callable[[np.ndarray, str, str], np.ndarray]):
    """Per fitted output: ``"<axis>:<output>"``, ``|H|`` of the candidate (``response(f,
    output, input)``) and of ``reference``, on the band's bins of sufficient coherence."""
    for axis, (f, h, coh) in reference.by_axis.items():
        band = (f >= FIT_BAND_HZ[0]) & (f <= FIT_BAND_HZ[1])
        for name, h_ref in h.items():
            use = band & (coh[name] > MIN_COHERENCE)
            yield (f"{axis}:{name}", np.abs(response(f[use], name, f"seat.a_{axis}")),
                   np.abs(h_ref[use]))


def relative_errors(reference: Reference, model) -> dict[str, float]:
    """Mean relative difference of ``|H|`` of ``model`` (anything with a linear model's
    ``transmissibility(f, output, input)``) against ``reference`` per ``"<axis>:<output>"``
    over the band, on bins of sufficient coherence."""
    return {key: float(np.mean(np.abs(m - r) / r))
            for key, m, r in _pairs(reference, model.transmissibility)}


def estimate_errors(reference: Reference, estimate: Reference) -> dict[str, float]:
    """:func:`relative_errors` of another run's H1 estimate (e.g. ``MB_shear`` run in time)
    against ``reference``, at the reference's bins."""
    def response(f, name, input_name):
        fe, h, _ = estimate.by_axis[input_name[-1]]
        return np.interp(f, fe, h[name].real) + 1j * np.interp(f, fe, h[name].imag)

    return {key: float(np.mean(np.abs(m - r) / r)) for key, m, r in _pairs(reference, response)}


def _residuals(reference: Reference, model) -> np.ndarray:
    """Relative |H| differences, each output weighted by one over the root of its bins, so
    that their sum of squares is the sum over outputs of each output's mean square."""
    out = []
    for _, m, r in _pairs(reference, model.transmissibility):
        out.append((m - r) / r / math.sqrt(max(len(r), 1)))
    return np.concatenate(out)


def candidate(posture: str, support: str, factors: Mapping[str, float],
              parameters: Mapping[str, object] | None = None, tuning=None):
    """``MB_shear``'s linear model with every restraint parameter at seat value times
    factor (factors missing: 1)."""
    from .control import model_tuning
    from .linear import linearize

    tuning = tuning or model_tuning(posture, "MB_shear", support)
    seat = physical_values(posture, support, tuning)
    values = {n: seat[n] * float(factors.get(n, 1.0)) for n in PARAMETER_NAMES}
    return linearize("MB_shear", {**dict(parameters or {}), "posture": posture,
                                  "backrest_support": support, **values}, tuning=tuning,
                     settled_cache=False)


def _upper_bounds(references: Sequence[Reference]) -> np.ndarray:
    """Log upper bound of each factor: :data:`FACTOR_BOUNDS`, no value above its parameter's
    max in any of the configurations, and where the back's plates slide in-plane no back
    damping above the explicit step's bound :data:`PLATE_DAMPING_CDT_OVER_M` on any plate."""
    from .config import ModelConfig
    from .control import model_tuning
    from .interface import PARAMETER_BY_NAME
    from .scene import BACKREST_PLATE_MASS_KG
    from .seat.indentation_table import patch_matrix
    from .seat.restraints import back_shares, parameter_name

    hi = np.full(len(PARAMETER_NAMES), math.log(FACTOR_BOUNDS[1]))
    dt = ModelConfig().timestep_s
    for ref in references:
        tuning = model_tuning(ref.posture, "MB_shear", ref.backrest_support)
        seat = physical_values(ref.posture, ref.backrest_support, tuning)
        for j, n in enumerate(PARAMETER_NAMES):
            hi[j] = min(hi[j], math.log(0.999 * PARAMETER_BY_NAME[n].max / seat[n]))
        if patch_matrix(ref.posture, ref.backrest_support, tuning.foam_young_modulus_pa) is None:
            continue
        # the back restraint's damper acts between the back and a plate, explicitly in the
        # Euler step: its share on one plate stays within c dt / m <= PLATE_DAMPING_CDT_OVER_M
        shares = back_shares(ref.posture, ref.backrest_support, tuning)
        for axis in ("y", "z"):
            n = parameter_name("back", "damping", axis)
            share = max(s[axis][1] for s in shares.values())
            c_max = PLATE_DAMPING_CDT_OVER_M * BACKREST_PLATE_MASS_KG / dt / share
            j = PARAMETER_NAMES.index(n)
            hi[j] = min(hi[j], math.log(c_max / seat[n]))
    return hi


def fit_restraints(references: Sequence[Reference], *, max_evaluations: int = 12,
                   log: Callable[[str], None] = print) -> RestraintFit:
    """Identify one factor per restraint parameter from ``references`` (one per
    configuration), starting from factors 1."""
    from scipy.optimize import least_squares

    lo = np.full(len(PARAMETER_NAMES), math.log(FACTOR_BOUNDS[0]))
    hi = _upper_bounds(references)
    t0 = time.perf_counter()
    count = 0

    def factors_of(z: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(PARAMETER_NAMES, np.exp(np.clip(z, lo, hi)))}

    def residuals(z: np.ndarray) -> np.ndarray:
        nonlocal count
        count += 1
        f = factors_of(z)
        r = np.concatenate([_residuals(ref, candidate(ref.posture, ref.backrest_support, f))
                            for ref in references]) / math.sqrt(len(references))
        log(f"restraint fit {count}: misfit {float(r @ r) / _n_outputs(references):.5f}")
        return r

    def errors(f: Mapping[str, float]) -> dict[str, dict[str, float]]:
        return {configuration_key(ref.posture, ref.backrest_support):
                relative_errors(ref, candidate(ref.posture, ref.backrest_support, f))
                for ref in references}

    last: dict = {}

    def cached(z: np.ndarray) -> np.ndarray:
        if "z" not in last or not np.array_equal(last["z"], z):
            last["z"], last["r"] = z.copy(), residuals(z)
        return last["r"]

    def jacobian(z: np.ndarray) -> np.ndarray:
        # Forward differences of FD_STEP in the log factor (backward at an upper bound).
        # scipy's own relative step is |z| times diff_step, which at factors 1 (z = 0)
        # falls back to 1.5e-8: a Jacobian of the linear model's rounding noise.
        r = cached(z)
        jac = np.empty((len(r), len(z)))
        for j in range(len(z)):
            step = FD_STEP if z[j] + FD_STEP <= hi[j] else -FD_STEP
            zj = z.copy()
            zj[j] += step
            jac[:, j] = (residuals(zj) - r) / step
        return jac

    z0 = np.zeros(len(PARAMETER_NAMES))
    r0 = cached(z0)
    res = least_squares(cached, z0, jac=jacobian, bounds=(lo, hi), x_scale=1.0,
                        max_nfev=max_evaluations, xtol=1e-3, ftol=1e-3)
    best = factors_of(res.x)
    n_out = _n_outputs(references)
    return RestraintFit(best, float(res.fun @ res.fun) / n_out, float(r0 @ r0) / n_out,
                        tuple((r.posture, r.backrest_support) for r in references),
                        errors({}), errors(best), count, time.perf_counter() - t0)


def _n_outputs(references: Sequence[Reference]) -> int:
    return sum(len(h) for ref in references for _, h, _ in ref.by_axis.values())


def fit_record(fit: RestraintFit, own: Sequence[RestraintFit] = ()) -> dict:
    """JSON-ready record (``data/calibrated/mb_shear_restraints.json``) of the shared ``fit``
    and, under ``"configurations"``, of the fits of configurations identified on their own."""
    record = _fit_entry(fit)
    record["configurations"] = {configuration_key(*f.identified_on[0]): _fit_entry(f)
                                for f in own}
    return record


def _fit_entry(fit: RestraintFit) -> dict:
    return {"factors": fit.factors,
            "identified_on": [list(c) for c in fit.identified_on],
            "about": "MB_shear's point restraints identified from FE (seatmodel.reduction): "
                     "a factor per restraint parameter on its seat value (seatmodel.seat."
                     f"restraints.physical_values); {REFERENCE_DURATION_S:g} s, "
                     f"{REFERENCE_RMS:g} m/s2 rms random runs of FE in x, y and z, outputs "
                     f"{', '.join(sorted({o for v in FIT_OUTPUTS.values() for o in v}))}, "
                     f"{FIT_BAND_HZ[0]:g}-{FIT_BAND_HZ[1]:g} Hz, coherence > {MIN_COHERENCE:g}",
            "misfit": fit.misfit, "misfit_start": fit.misfit_start,
            "mean_relative_difference_before": fit.error_before,
            "mean_relative_difference_after": fit.error_after,
            "evaluations": fit.evaluations, "wall_s": fit.wall_s}


# ------------------------------------------------------------------ fidelity, as predicted
#: The acceptance of MB_shear as FE's reduced model (issue 25): mean relative |H| difference
#: over 0.5-8 Hz where FE's coherence exceeds 0.9, translations in the excitation axis, and
#: pitch in fore-aft and roll in lateral excitation; vertical seat-to-head and apparent-mass
#: peaks (relative) and their frequencies (Hz).
TRANSLATION_LIMIT, ROTATION_LIMIT = 0.15, 0.25
PEAK_LIMIT, PEAK_FREQUENCY_LIMIT_HZ = 0.10, 0.5
FIDELITY_ROTATIONS = {"x": "alpha_y", "y": "alpha_x"}


def fidelity(fe_runs: Mapping[str, Mapping], model_runs: Mapping[str, Mapping]) -> dict:
    """``MB_shear`` (``model_runs``) against ``FE`` (``fe_runs``), lab runs by excitation axis
    x, y, z (contract names, 1 kHz): ``"errors"`` ``"<axis>:<output>"`` -> mean relative
    difference of ``|H|``, ``"limits"`` the same keys -> their limits, ``"vertical"`` the
    seat-to-head and apparent-mass peaks and resonances of both, ``"passes"`` per measure."""
    from .targets import vertical_measures

    def estimate(runs):  # the fitted outputs but the vertical excitation's pitch
        ref = reference_of("", "", runs)
        keep = {axis: {n for n in FIT_OUTPUTS[axis] if ".a_" in n or axis in FIDELITY_ROTATIONS}
                for axis in ref.by_axis}
        return Reference("", "", {axis: (f, {n: v for n, v in h.items() if n in keep[axis]},
                                         {n: v for n, v in c.items() if n in keep[axis]})
                                  for axis, (f, h, c) in ref.by_axis.items()})

    errors = estimate_errors(estimate(fe_runs), estimate(model_runs))
    limits = {k: ROTATION_LIMIT if ".alpha_" in k else TRANSLATION_LIMIT for k in errors}
    vfe, vmb = vertical_measures(fe_runs["z"]), vertical_measures(model_runs["z"])
    vertical = {}
    for q, fq in (("vz_stht_peak", "vz_stht_resonance"),
                  ("vz_apparent_mass_peak", "vz_apparent_mass_resonance")):
        vertical[q] = (vfe[q], vmb[q], vmb[q] / vfe[q] - 1.0)
        vertical[fq] = (vfe[fq], vmb[fq], vmb[fq] - vfe[fq])
    passes = {k: v <= limits[k] for k, v in errors.items()}
    passes.update({q: abs(v[2]) <= (PEAK_LIMIT if q.endswith("peak") else PEAK_FREQUENCY_LIMIT_HZ)
                   for q, v in vertical.items()})
    return {"errors": errors, "limits": limits, "vertical": vertical, "passes": passes}


def fidelity_markdown(rows: Sequence[tuple[str, dict]]) -> str:
    """A table of :func:`fidelity` results (one column per case)."""
    keys = list(rows[0][1]["errors"])
    head = "| measure (limit) | " + " | ".join(name for name, _ in rows) + " |"
    lines = [head, "|---" * (len(rows) + 1) + "|"]

    def cell(ok: bool, text: str) -> str:
        return text if ok else f"**{text}**"

    for k in keys:
        lim = rows[0][1]["limits"][k]
        lines.append(f"| {k} (≤ {100 * lim:.0f} %) | " + " | ".join(
            cell(r["passes"][k], f"{100 * r['errors'][k]:.1f} %") for _, r in rows) + " |")
    for q, text in (("vz_stht_peak", "seat-to-head peak, FE / MB (≤ 10 %)"),
                    ("vz_stht_resonance", "seat-to-head resonance Hz (≤ 0.5 Hz)"),
                    ("vz_apparent_mass_peak", "apparent-mass peak (≤ 10 %)"),
                    ("vz_apparent_mass_resonance", "apparent-mass resonance Hz (≤ 0.5 Hz)")):
        lines.append(f"| {text} | " + " | ".join(
            cell(r["passes"][q], f"{r['vertical'][q][0]:.2f} / {r['vertical'][q][1]:.2f}")
            for _, r in rows) + " |")
    return "\n".join(lines) + "\n"


#: The cases of the fidelity table: (label, posture, backrest support, rms m/s2).
FIDELITY_CASES = tuple((f"{p} / {s}", p, s, REFERENCE_RMS)
                       for p in ("erect", "slouched") for s in ("low", "middle", "high")) + (
    ("erect / high, 1.0 m/s²", "erect", "high", 1.0),)


def _in_parallel(function: Callable, items: Sequence) -> list:
    """``[function(item) for item in items]`` for independent items: one process each, as
    many at a time as there are cores, results in the order of ``items``."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return list(pool.map(function, items))


def _fidelity_case(case: tuple[str, str, float]) -> dict:
    """:func:`fidelity` of one (posture, support, rms) case."""
    posture, support, rms = case
    return fidelity(lab_runs("FE", posture, support, rms),
                    lab_runs("MB_shear", posture, support, rms))


def fidelity_report(cases=FIDELITY_CASES, log: Callable[[str], None] = print) -> str:
    """The fidelity table (markdown) of ``cases``, with which configurations the factors
    were identified on."""
    for label, *_ in cases:
        log(f"fidelity: {label}")
    results = _in_parallel(_fidelity_case, [case[1:] for case in cases])
    rows = [(case[0], result) for case, result in zip(cases, results)]
    ident = " and ".join(f"{p} / {s}" for p, s in IDENTIFIED_ON)
    own = " and ".join(f"{p} / {s}" for p, s in OWN_FACTORS_ON)
    return (f"MB_shear against FE, {REFERENCE_DURATION_S:g} s random runs (seed 0) through "
            f"seatmodel.simulate; the shared restraint factors identified on {ident}, "
            f"factors of their own on {own or 'no configuration'}, at {REFERENCE_RMS:g} m/s² "
            "(every other column is a prediction); bold: outside the limit.\n\n"
            + fidelity_markdown(rows))


def _fit_on(configurations: Sequence[tuple[str, str]]) -> RestraintFit:
    """:func:`fit_restraints` on ``FE``'s references of ``configurations``, its log lines
    prefixed with them."""
    label = " + ".join(f"{p}/{s}" for p, s in configurations)
    return fit_restraints([fe_reference(p, s) for p, s in configurations],
                          log=lambda line: print(f"{label}: {line}", flush=True))


def main(argv: Sequence[str] | None = None) -> None:
    """python -m seatmodel.reduction [--fidelity FILE]: identify the factors and write the
    record; with --fidelity, measure the fidelity table instead and write it to FILE."""
    import argparse
    import json
    from importlib import resources
    from pathlib import Path

    ap = argparse.ArgumentParser(prog="python -m seatmodel.reduction")
    ap.add_argument("--fidelity", metavar="FILE", help="write the fidelity table (markdown)")
    args = ap.parse_args(argv)
    if args.fidelity:
        text = fidelity_report()
        Path(args.fidelity).write_text(text)
        print(text)
        return
    shared, *own = _in_parallel(_fit_on, [IDENTIFIED_ON,
                                          *((configuration,) for configuration in OWN_FACTORS_ON)])
    path = resources.files("seatmodel").joinpath("data", "calibrated", RECORD_FILE)
    path.write_text(json.dumps(fit_record(shared, own), indent=1) + "\n")
    for fit in (shared, *own):
        for key, errs in fit.error_after.items():
            print(key, " ".join(f"{k}={100 * v:.1f}%" for k, v in errs.items()))
        print(f"misfit {fit.misfit_start:.4f} -> {fit.misfit:.4f} ({fit.evaluations} "
              f"evaluations, {fit.wall_s:.0f} s)")
    print(f"factors written to {path}")


if __name__ == "__main__":
    main()
