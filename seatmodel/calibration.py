"""Calibrate the model's compliance and stabilisation parameters against human targets.

What is calibrated, and why only that. The shipped numeric targets
(``data/human_response_targets.csv``) are vertical: apparent-mass and seat-to-head
resonance frequency and peak, and the low-frequency limit. They constrain the vertical
compliance chain: cushion (pan and backrest), spine compression, viscera, and for ``FE`` the
foam modulus. Postural reflex gains act mainly in fore-aft and lateral excitation, where the
shipped table has no numbers; they stay at their starting values unless the user supplies
FRF targets for those axes (``--frf-targets``, format of ``data/frf_targets_example.csv``),
in which case the trunk and neck gains and the neural lag are added.

Physiological / physical bounds (documented here, enforced by the optimiser):

=========================  ==================  ===============================================
parameter                  bounds              why
=========================  ==================  ===============================================
pan cushion stiffness      30 - 250 kN/m       dynamic stiffness of car seat cushions under a
                                               seated person
pan cushion damping ratio  0.1 - 0.8           foam and soft tissue are strongly damped
backrest cushion           (from the foam)     indentation test of the foam (one seat)
spine axial stiffness      50 - 500 kN/m       lumbar spine and disc in compression
viscera stiffness          4 - 40 kN/m         abdominal viscera mode 4-10 Hz
foam Young's modulus       40 - 150 kPa        seat foams (20-150 kPa); FE's discrete step has no limit
trunk reflex kp            100 - 1500 N.m/rad  order of standing-balance gains (PMC5664365)
neck reflex kp             5 - 150 N.m/rad
neural lag                 0.02 - 0.12 s       neural delay about 0.1 s
=========================  ==================  ===============================================

Damping ratios are turned into N.s/m with the mass each element carries (a share of the body
mass), so the bounds stay meaningful when the parameters move.

Method: ``scipy.optimize.differential_evolution`` (bounded, global, seeded, deterministic
with ``updating="deferred"``), candidates evaluated in parallel in worker processes (one per
core), a checkpoint after every generation (resumable), a progress bar and an objective log.

Evaluation: linear model or random input, per excitation axis. The measures are frequency
responses per unit seat acceleration. The random method estimates them (H1) from a
``duration_s`` lab run of ``rms`` m/s2. The linear method takes them from
:func:`seatmodel.linearize` of the same settled candidate, at the same frequency bins
(:func:`lab_frequencies`), so both give comparable numbers. Which one an axis uses is
measured, not assumed. At the start of a calibration, :func:`choose_methods` runs the
agreement check of issue 14 (:func:`check_agreement`) at the starting parameters: the linear
model against the H1 estimate of a 60 s, ``rms`` m/s2 run, for every output the measures
read. The linear method is used where it agrees within 5 % in magnitude and 10 degrees in
phase, wherever the coherence exceeds 0.95 in 0.5-12 Hz. At least 80 % of those bins must be
coherent, because a run that loses coherence is not small-signal. Every other axis uses the
random method. The choice and its agreement figures are logged, kept in the checkpoint and
written into ``result.json`` (``"method"``) and the installed file's ``"calibration"``
record. The best parameters are checked again at the end (``"final_check"``): the agreement
check, and the random method's measures and objective. The at-rest check
(:data:`REST_LIMIT`) is the same 5 s zero-input run for both methods, from the candidate's
settled state (one settling per candidate serves every run and the linearisation). See
``docs/calibration.md``.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import multiprocessing
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .control import ModelTuning, apply_parameters, model_tuning
from .errors import SimulationError
from .targets import (VERTICAL_OUTPUTS, FrfPoint, frf_measures,
                      frf_measures_from_curves, load_frf_targets, load_targets,
                      vertical_measures, vertical_measures_from_curves)

logger = logging.getLogger(__name__)

FS_HZ = 1000.0
"""Sampling rate of the lab runs (Hz)."""
METHODS = ("auto", "random")
"""``Problem.method``: ``"auto"`` measures where the linear model may replace the random
runs (:func:`choose_methods`); ``"random"`` uses random runs everywhere (no check)."""
AGREEMENT_DURATION_S = 60.0
"""Length of the random run the linear model is checked against (s, issue 14)."""
AGREEMENT_MAGNITUDE_PCT = 5.0
AGREEMENT_PHASE_DEG = 10.0
AGREEMENT_COHERENCE = 0.95
AGREEMENT_BAND_HZ = (0.5, 12.0)
AGREEMENT_MIN_BIN_SHARE = 0.8
"""Share of the band's bins that must be coherent for the check to count as met."""
SEGMENTS = ("pelvis", "trunk", "head")

CANDIDATE_ERRORS = (SimulationError, np.linalg.LinAlgError)
"""The errors a candidate is scored for rather than stopping the search: the model went
unstable (settling, a run, the at-rest check) or its linearisation is singular. Any other
exception is a bug and propagates."""


@dataclass(frozen=True)
class Bound:
    """A calibrated parameter: name, bounds, and whether it is searched in log space."""

    name: str
    low: float
    high: float
    log: bool = False

    def to_unit(self, value: float) -> float:
        if self.log:
            return (math.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (value - self.low) / (self.high - self.low)

    def from_unit(self, u: float) -> float:
        u = min(1.0, max(0.0, u))
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


VERTICAL_BOUNDS = (
    Bound("cushion_pan_k", 30e3, 250e3, log=True),
    Bound("cushion_pan_zeta", 0.1, 0.8),
    Bound("spine_k", 50e3, 500e3, log=True),
    Bound("spine_zeta", 0.05, 0.6),
    Bound("viscera_k", 4e3, 40e3, log=True),
    Bound("viscera_zeta", 0.1, 0.6),
)
FOAM_BOUND = Bound("foam_young_modulus_pa", 40e3, 150e3, log=True)
"""Up to 150 kPa, the top of seat foam's compression modulus (``FoamParams``). It was 100 kPa
while FE ran on the explicit Euler step, whose flex diverges once ``damping_s * E * dt``
exceeds about 0.5 Pa.s2 (100 kPa at the contract's largest step, 2 ms); FE now integrates the
foam implicitly (MuJoCo's discrete integrator, ``seatmodel.scene``) and has no such limit. A
first joint calibration under Euler up to 250 kPa went to 168 kPa, where FE's linear model
(1 ms) no longer agreed with its random runs."""
POSTURAL_BOUNDS = (
    Bound("lumbar_kp", 100.0, 1500.0, log=True),
    Bound("thoracic_kp", 100.0, 1500.0, log=True),
    Bound("neck_kp", 5.0, 150.0, log=True),
    Bound("neural_lag_s", 0.02, 0.12),
)

BODY_PARAMETERS = ("spine_k", "spine_zeta", "viscera_k", "viscera_zeta")
"""The occupant's own compliance (not the seat's): one human, whatever the contact model."""


def parameter_bounds(contact_model: str, frf: bool = False,
                     fixed: Sequence[str] = ()) -> tuple[Bound, ...]:
    """The searched parameters (``fixed`` ones left out). One seat for every contact model:
    the backrest is the foam (its modulus searched), and the MB backrest follows from it
    (:mod:`seatmodel.seat.backrest`), so it is not searched."""
    bounds = list(VERTICAL_BOUNDS)
    bounds.append(FOAM_BOUND)
    if frf:
        bounds += list(POSTURAL_BOUNDS)
    return tuple(b for b in bounds if b.name not in fixed)


def shipped_body_parameters() -> tuple[tuple[str, float], ...]:
    """The body parameters (:data:`BODY_PARAMETERS`) of the shipped calibration, for
    ``Problem.fixed``: calibrate the seat alone with the shipped human (one occupant for all
    contact models)."""
    from .control import calibrated_file  # noqa: PLC0415

    path = calibrated_file()
    try:
        values = json.loads(path.read_text())["parameters"]
    except (FileNotFoundError, OSError, KeyError) as exc:
        raise ValueError(f"no shipped calibration to take the body parameters from "
                         f"({path})") from exc
    return tuple((name, float(values[name])) for name in BODY_PARAMETERS)


@dataclass(frozen=True)
class Problem:
    """One calibration: configuration, targets and the evaluation run."""

    contact_model: str = "MB_shear"
    posture: str = "erect"
    backrest_support: str = "high"
    duration_s: float = 30.0
    seed: int = 0
    targets_path: str | None = None
    frf_path: str | None = None
    fixed: tuple[tuple[str, float], ...] = ()
    """Parameters held at these values, not searched (e.g. :func:`shipped_body_parameters`)."""
    method: str = "auto"
    """How candidates are evaluated: one of :data:`METHODS`."""
    rms: float = 0.3
    """Excitation of the lab runs and of the agreement check (m/s2 rms)."""
    joint: tuple[str, ...] = ()
    """More contact models fitted with the same parameters (one occupant on one seat): the
    objective is the mean of every member's (:meth:`members`)."""

    def __post_init__(self) -> None:
        from .config import CONTACT_MODELS  # noqa: PLC0415

        for cm in (self.contact_model, *self.joint):
            if cm not in CONTACT_MODELS:
                raise ValueError(f"unknown contact model {cm!r}; allowed: "
                                 f"{', '.join(CONTACT_MODELS)}")
        if len(set((self.contact_model, *self.joint))) != 1 + len(self.joint):
            raise ValueError("a contact model appears twice in the joint calibration")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if not (math.isfinite(self.rms) and self.rms > 0):
            raise ValueError(f"rms must be a positive number of m/s2, got {self.rms!r}")

    def members(self) -> list["Problem"]:
        """The single-model problems of a joint calibration (just this one otherwise)."""
        return [replace(self, contact_model=cm, joint=())
                for cm in (self.contact_model, *self.joint)]

    @property
    def label(self) -> str:
        return "+".join((self.contact_model, *self.joint))

    def parameters(self) -> dict[str, str]:
        """The FMU parameters of the configuration."""
        return {"contact_model": self.contact_model, "posture": self.posture,
                "backrest_support": self.backrest_support}

    def frf_points(self) -> list[FrfPoint]:
        return load_frf_targets(self.frf_path) if self.frf_path else []

    def axes(self) -> tuple[str, ...]:
        """The excitation axes the measures need: z, and those of the FRF targets."""
        return ("z", *sorted({p.axis for p in self.frf_points()} - {"z"}))

    def measured_outputs(self, axis: str) -> tuple[str, ...]:
        """The outputs the measures read in ``axis`` (each per unit ``seat.a_<axis>``)."""
        names = list(VERTICAL_OUTPUTS) if axis == "z" else [f"{s}.a_{axis}" for s in SEGMENTS]
        names += [p.output for p in self.frf_points() if p.axis == axis]
        return tuple(dict.fromkeys(names))

    def tuning(self, values: Mapping[str, float] | None = None) -> ModelTuning:
        """The model tuning with ``values`` (and the fixed parameters) put in; without
        ``values``, the starting parameters (shipped tuning, fixed ones put in)."""
        base = model_tuning(self.posture, self.contact_model, self.backrest_support)
        return apply_parameters(base, self.values(values or {}))

    def bounds(self) -> tuple[Bound, ...]:
        return parameter_bounds(self.contact_model, self.frf_path is not None,
                                tuple(name for name, _ in self.fixed))

    def values(self, searched: Mapping[str, float]) -> dict[str, float]:
        """All calibrated parameters: the fixed ones and ``searched``."""
        return {**dict(self.fixed), **searched}


def _simulator(problem: Problem, tuning: ModelTuning):
    """A settled candidate (no settled-state cache: a candidate is met once)."""
    from .simulator import Simulator

    return Simulator(problem.parameters(), tuning=tuning, settled_cache=False)


def _lab(problem: Problem, tuning: ModelTuning, axis: str, sim=None,
         duration_s: float | None = None):
    """A random lab run in ``axis`` (``duration_s``, default the problem's) from the settled
    state of ``sim`` (a new Simulator if None)."""
    from .simulator import run_from_rest
    from .studies import LabRun

    duration = problem.duration_s if duration_s is None else duration_s
    # duration * FS_HZ samples, 0 .. duration - 1/FS_HZ: the record of one sample less
    t, acc = LabRun(problem.contact_model, axis, duration - 1.0 / FS_HZ, problem.rms,
                    problem.seed).record()
    return run_from_rest(sim if sim is not None else _simulator(problem, tuning), t, acc)


REST_LIMIT = 0.01
"""Largest acceleration (m/s2) allowed with zero input: a candidate that does not stay at rest
(a limit cycle, an instability) is rejected whatever its frequency response."""


def at_rest_acceleration(problem: Problem, tuning: ModelTuning, duration_s: float = 5.0,
                         sim=None) -> float:
    """Largest |a| of the five measurement points in ``duration_s`` of zero input (m/s2),
    from the settled state of ``sim`` (a new Simulator if None); inf if it goes unstable."""
    from .interface import AXES, SEGMENTS_ALL
    from .simulator import run_from_rest

    t = np.arange(int(round(duration_s * 1000)) + 1) / 1000.0
    try:
        r = run_from_rest(sim if sim is not None else _simulator(problem, tuning), t,
                          np.zeros((t.size, 6)))
    except SimulationError:  # unstable
        return math.inf
    return float(max(np.max(np.abs(r[f"{s}.a_{a}"])) for s in SEGMENTS_ALL for a in AXES))


def lab_frequencies(duration_s: float, fs: float = FS_HZ) -> np.ndarray:
    """The frequency bins (Hz) of the H1 estimate of a ``duration_s`` lab run
    (:func:`seatmodel.analysis.transmissibility` with its default segments), 0 included."""
    from scipy import fft

    from .analysis import _segment

    return fft.rfftfreq(_segment(int(round(duration_s * fs)), fs, None), 1.0 / fs)


def linear_curves(model, f: np.ndarray, axis: str, outputs: Sequence[str],
                  f_max: float = 12.0) -> dict[str, np.ndarray]:
    """Responses of ``outputs`` per unit ``seat.a_<axis>`` of a linear model at the bins
    ``f`` up to the first bin at or beyond ``f_max`` (NaN elsewhere, and at f = 0, where
    the seat base's rigid-body modes have their pole)."""
    f = np.asarray(f, dtype=float)
    top = f[np.searchsorted(f, f_max)] if f_max < f[-1] else f[-1]
    use = (f > 0) & (f <= top)
    h = np.full((f.size, len(outputs)), np.nan + 0j)
    sub = model.select(list(outputs), [f"seat.a_{axis}"])
    h[use] = sub.frequency_response(f[use])[:, :, 0]
    return {name: h[:, i] for i, name in enumerate(outputs)}


def growth_rate(model) -> float:
    """Fastest growth rate (1/s) of the linear model's modes, ln|z| / dt (the seat base's
    rigid-body modes at z = 1 give about 0)."""
    return float(np.log(np.abs(np.linalg.eigvals(model.A)).max()) / model.dt)


@dataclass(frozen=True)
class MethodChoice:
    """How one excitation axis is evaluated, and the check that decided it."""

    axis: str
    method: str
    """``"linear"`` or ``"random"``."""
    reason: str
    agreement: tuple = ()
    """:class:`seatmodel.linear.Agreement` of each measured output (empty: not checked)."""

    def to_dict(self) -> dict:
        return {"axis": self.axis, "method": self.method, "reason": self.reason,
                "agreement": [asdict(a) for a in self.agreement]}

    @classmethod
    def from_dict(cls, d: Mapping) -> "MethodChoice":
        from .linear import Agreement

        return cls(d["axis"], d["method"], d["reason"],
                   tuple(Agreement(**a) for a in d.get("agreement", ())))


def check_agreement(problem: Problem, tuning: ModelTuning, axis: str,
                    duration_s: float = AGREEMENT_DURATION_S) -> MethodChoice:
    """The agreement check of issue 14 for one axis at ``tuning``: the linear model of the
    settled candidate against the H1 estimate of a ``duration_s``, ``problem.rms`` lab run
    in ``axis``, for every output of :meth:`Problem.measured_outputs`. Met (method
    ``"linear"``) when every output has at least :data:`AGREEMENT_MIN_BIN_SHARE` of the
    band's bins above :data:`AGREEMENT_COHERENCE` and, in those bins, agrees within
    :data:`AGREEMENT_MAGNITUDE_PCT` and :data:`AGREEMENT_PHASE_DEG`; otherwise
    ``"random"``, with the failing outputs in the reason."""
    from .linear import h1_agreement, linearize_simulator

    outputs = problem.measured_outputs(axis)
    condition = (f"{duration_s:g} s, {problem.rms:g} m/s2 rms random run in {axis}, "
                 f"coherence > {AGREEMENT_COHERENCE:g}, {AGREEMENT_BAND_HZ[0]:g}-"
                 f"{AGREEMENT_BAND_HZ[1]:g} Hz")
    try:
        sim = _simulator(problem, tuning)
        run = _lab(problem, tuning, axis, sim=sim, duration_s=duration_s)
        model = linearize_simulator(sim)
    except CANDIDATE_ERRORS as exc:  # the random method will report it per candidate
        return MethodChoice(axis, "random", f"check failed to run: {exc!r}")
    records = tuple(h1_agreement(model, run, outputs, f"seat.a_{axis}",
                                 band=AGREEMENT_BAND_HZ, coherence_min=AGREEMENT_COHERENCE))
    bad = []
    for a in records:
        if not a.n_bins >= AGREEMENT_MIN_BIN_SHARE * a.n_band:
            bad.append(f"{a.output}: {a.n_bins}/{a.n_band} bins coherent")
        elif not (a.magnitude_error_pct <= AGREEMENT_MAGNITUDE_PCT
                  and a.phase_error_deg <= AGREEMENT_PHASE_DEG):
            bad.append(f"{a.output}: {a.magnitude_error_pct:.2f} %, "
                       f"{a.phase_error_deg:.2f} deg")
    worst_mag = max(a.magnitude_error_pct for a in records)
    worst_ph = max(a.phase_error_deg for a in records)
    if bad:
        return MethodChoice(axis, "random", f"linear model outside {AGREEMENT_MAGNITUDE_PCT:g} "
                            f"% / {AGREEMENT_PHASE_DEG:g} deg of the {condition}: "
                            + "; ".join(bad), records)
    return MethodChoice(axis, "linear", f"linear model within {worst_mag:.2f} % and "
                        f"{worst_ph:.2f} deg of the {condition} ({', '.join(outputs)})",
                        records)


def choose_methods(problem: Problem, values: Mapping[str, float] | None = None,
                   duration_s: float = AGREEMENT_DURATION_S) -> dict[str, MethodChoice]:
    """The method of every axis of ``problem`` (:meth:`Problem.axes`), by
    :func:`check_agreement` at the parameters ``values`` (default: the starting ones, the
    shipped tuning with the fixed parameters put in); all ``"random"`` without a check when
    ``problem.method == "random"``."""
    if problem.method == "random":
        return {ax: MethodChoice(ax, "random", "random method requested")
                for ax in problem.axes()}
    tuning = problem.tuning(values)
    return {ax: check_agreement(problem, tuning, ax, duration_s) for ax in problem.axes()}


def _method_names(methods, axes: Sequence[str]) -> dict[str, str]:
    methods = methods or {}
    out = {}
    for ax in axes:
        m = methods.get(ax, "random")
        out[ax] = m.method if isinstance(m, MethodChoice) else str(m)
        if out[ax] not in ("linear", "random"):
            raise ValueError(f"method of axis {ax} must be linear or random, got {m!r}")
    return out


def evaluate(problem: Problem, values: Mapping[str, float],
             methods: Mapping[str, object] | None = None) -> dict:
    """Run the model with ``values``; return measures, per-target distances and objective.

    ``methods`` maps each axis of :meth:`Problem.axes` to ``"linear"`` or ``"random"`` (or
    a :class:`MethodChoice`); missing axes, and ``methods=None``, use random runs. A
    candidate whose linear model has a mode growing faster than 1 / ``duration_s`` is
    evaluated by random runs instead (the linear responses of an unstable model mean
    nothing). ``"methods"`` in the result says which method each axis used.
    """
    tuning = problem.tuning(values)
    targets = [t for t in load_targets(problem.targets_path) if t.numeric]
    points = problem.frf_points()
    used = _method_names(methods, problem.axes())
    try:
        sim = _simulator(problem, tuning)
        model = None
        if "linear" in used.values():
            from .linear import linearize_simulator

            model = linearize_simulator(sim)
            rate = growth_rate(model)
            if rate > 1.0 / problem.duration_s:
                used = {ax: "random" for ax in used}
                logger.info("candidate with a mode growing at %.3g /s: random runs", rate)
        f = lab_frequencies(problem.duration_s)
        f_max = max([12.0] + [p.frequency_hz for p in points])
        curves, runs = {}, {}
        for ax, method in used.items():
            if method == "linear":
                curves[ax] = (f, linear_curves(model, f, ax, problem.measured_outputs(ax),
                                               f_max))
            else:
                runs[ax] = _lab(problem, tuning, ax, sim=sim)
        measures = (vertical_measures_from_curves(*curves["z"]) if "z" in curves
                    else vertical_measures(runs["z"]))
        gains = []
        if points:
            gains = frf_measures_from_curves(curves, [p for p in points if p.axis in curves])
            gains += frf_measures(runs, [p for p in points if p.axis in runs])
    except CANDIDATE_ERRORS as exc:  # an unstable candidate scores badly, the search goes on
        return {"objective": 1e3, "error": repr(exc), "measures": {}, "distances": {},
                "methods": used}
    distances = {t.name: t.distance(measures[t.name]) for t in targets if t.name in measures}
    rest = at_rest_acceleration(problem, tuning, sim=sim)
    distances["at_rest"] = 0.0 if rest < REST_LIMIT else 10.0 + min(rest, 1e3)
    # inside every band, prefer the middle a little (a robust, unique optimum)
    centre = sum(((measures[t.name] - 0.5 * (t.lower + t.upper)) / (t.upper - t.lower)) ** 2
                 for t in targets if t.name in measures)
    objective = sum(d * d for d in distances.values()) + 0.02 * centre
    measures = dict(measures, at_rest_max_acc=rest)
    for p, gain in sorted(gains, key=lambda pg: points.index(pg[0])):
        d = max(0.0, p.lower - gain, gain - p.upper) / max(p.upper - p.lower, 1e-9)
        distances[f"frf:{p.output}/{p.axis}@{p.frequency_hz:g}"] = d
        objective += d * d / max(1, len(points))
    return {"objective": float(objective), "measures": measures, "distances": distances,
            "methods": used}


def evaluate_members(problem: Problem, values: Mapping[str, float],
                     methods: Mapping[str, Mapping[str, object]] | None = None) -> dict:
    """:func:`evaluate` of every member of ``problem`` (``methods``: contact model -> axis ->
    method); ``"objective"`` is their mean, ``"members"`` each member's result."""
    methods = methods or {}
    results = {m.contact_model: evaluate(m, values, methods.get(m.contact_model))
               for m in problem.members()}
    return {"objective": float(np.mean([r["objective"] for r in results.values()])),
            "members": results}


def _objective(unit_x: np.ndarray, problem: Problem,
               methods: Mapping[str, Mapping[str, str]] | None = None) -> float:
    values = {b.name: b.from_unit(u) for b, u in zip(problem.bounds(), unit_x)}
    return evaluate_members(problem, values, methods)["objective"]


def _log(message: str, progress: bool, level: int = logging.INFO) -> None:
    """A calibration log line: to the module's logger, and to stderr with the progress bar."""
    logger.log(level, message)
    if progress:
        print(message, file=sys.stderr, flush=True)


def final_check(problem: Problem, values: Mapping[str, float],
                methods: Mapping[str, MethodChoice]) -> dict:
    """The linear axes checked again at the calibrated ``values``: the agreement check
    (:func:`check_agreement`) and the random method's measures and objective."""
    linear = [ax for ax, c in methods.items() if c.method == "linear"]
    tuning = problem.tuning(values)
    again = {ax: check_agreement(problem, tuning, ax) for ax in linear}
    random = evaluate(problem, values, None)
    return {"agrees": all(c.method == "linear" for c in again.values()),
            "agreement": {ax: c.to_dict() for ax, c in again.items()},
            "objective_random": random["objective"], "measures_random": random["measures"],
            "distances_random": random["distances"]}


def calibrate(problem: Problem, out_dir: str | Path, *, maxiter: int = 12, popsize: int = 6,
              seed: int = 1, workers: int | None = None, resume: bool = True,
              progress: bool = True) -> dict:
    """Run the calibration; write the checkpoint, objective log and result into ``out_dir``.

    Returns a dict with the best parameters, the tuning (as a dict), the measures, the
    objective history and the wall time. The same ``seed`` gives the same parameters.
    ``"method"`` holds the method of each axis with its check (:func:`choose_methods`, at
    the starting parameters; kept in the checkpoint), ``"final_check"`` the check of the
    result when an axis used the linear model (:func:`final_check`).
    """
    from scipy.optimize._differentialevolution import DifferentialEvolutionSolver

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bounds = problem.bounds()
    checkpoint = out / "checkpoint.json"
    init: str | np.ndarray = "latinhypercube"
    history: list[dict] = []
    done = 0
    choices: dict[str, MethodChoice] | None = None
    t0 = time.perf_counter()
    if resume and checkpoint.is_file():
        state = json.loads(checkpoint.read_text())
        if state["problem"] == _problem_dict(problem) and state["seed"] == seed:
            init = np.array(state["population"])
            history = state["history"]
            done = len(history)
            if "method" in state:
                choices = {cm: {ax: MethodChoice.from_dict(c) for ax, c in by_axis.items()}
                           for cm, by_axis in state["method"].items()}
    if choices is None:
        choices = {m.contact_model: choose_methods(m) for m in problem.members()}
    check_s = time.perf_counter() - t0
    for cm, by_axis in choices.items():
        for c in by_axis.values():
            _log(f"calibrate {cm} ({problem.posture}, backrest {problem.backrest_support}), "
                 f"axis {c.axis}: {c.method} method; {c.reason}", progress)
    methods = {cm: {ax: c.method for ax, c in by_axis.items()}
               for cm, by_axis in choices.items()}
    method_record = {cm: {ax: c.to_dict() for ax, c in by_axis.items()}
                     for cm, by_axis in choices.items()}
    ctx = multiprocessing.get_context("spawn")
    n_workers = workers or multiprocessing.cpu_count()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=maxiter, initial=done, desc=f"calibrate {problem.label}",
                   unit="gen")
    with ctx.Pool(n_workers) as pool:
        solver = DifferentialEvolutionSolver(
            _objective, [(0.0, 1.0)] * len(bounds), args=(problem, methods),
            maxiter=max(1, maxiter - done),
            popsize=popsize, tol=0.0, rng=seed + done, polish=False, init=init,
            updating="deferred", workers=pool.map)
        with solver:
            for _ in range(max(0, maxiter - done)):
                next(solver)
                best = int(np.argmin(solver.population_energies))
                history.append({"generation": len(history) + 1,
                                "best_objective": float(solver.population_energies[best]),
                                "mean_objective": float(np.mean(solver.population_energies)),
                                "wall_s": time.perf_counter() - t0})
                checkpoint.write_text(json.dumps({
                    "problem": _problem_dict(problem), "seed": seed,
                    "population": solver._scale_parameters(solver.population).tolist(),
                    "history": history, "method": method_record}, indent=1))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(best=f"{history[-1]['best_objective']:.4g}")
            best = int(np.argmin(solver.population_energies))
            best_unit = solver._scale_parameters(solver.population[best])
    if bar is not None:
        bar.close()
    values = {b.name: b.from_unit(u) for b, u in zip(bounds, best_unit)}
    joint = evaluate_members(problem, values, methods)
    checks = {}
    for member in problem.members():
        cm = member.contact_model
        result = joint["members"][cm]
        if "linear" not in methods[cm].values():
            continue
        t_check = time.perf_counter()
        check = final_check(member, values, choices[cm])
        check["wall_s"] = time.perf_counter() - t_check
        checks[cm] = check
        met = [n for n, d in result["distances"].items() if d == 0.0]
        lost = [n for n in met if check["distances_random"].get(n, 0.0) > 0.0]
        _log(f"calibrate {cm}: at the result the linear model "
             f"{'agrees' if check['agrees'] else 'NO LONGER agrees'} with the random "
             f"estimate; random-method objective {check['objective_random']:.4g} (linear "
             f"{result['objective']:.4g})"
             + (f"; targets met by the linear measures but not the random ones: "
                f"{', '.join(lost)}" if lost else ""), progress,
             logging.INFO if check["agrees"] and not lost else logging.WARNING)
    first = joint["members"][problem.contact_model]
    single = not problem.joint
    values = problem.values(values)
    tuning = problem.tuning(values)
    wall = time.perf_counter() - t0
    with open(out / "objective_log.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["generation", "best_objective", "mean_objective",
                                           "wall_s"])
        w.writeheader()
        w.writerows(history)
    report = {"problem": _problem_dict(problem), "seed": seed, "maxiter": maxiter,
              "popsize": popsize, "parameters": values, "objective": joint["objective"],
              "measures": first["measures"] if single else
              {cm: r["measures"] for cm, r in joint["members"].items()},
              "distances": first["distances"] if single else
              {cm: r["distances"] for cm, r in joint["members"].items()},
              "history": history, "wall_s": wall, "check_s": check_s,
              "method": method_record[problem.contact_model] if single else method_record,
              "final_check": checks.get(problem.contact_model) if single else checks,
              "tuning": replace(tuning, source=f"calibrated (seatmodel calibrate, seed {seed}, "
                                f"{maxiter} generations)").to_dict()}
    (out / "result.json").write_text(json.dumps(report, indent=1))
    return report


def fitted_on(contact_models) -> str:
    """"on FE" for one contact model, "jointly over MB_shear, FE" for several."""
    names = ", ".join(contact_models)
    return f"jointly over {names}" if len(contact_models) > 1 else f"on {names}"


def install_result(report: Mapping, folder: str | Path | None = None) -> Path:
    """Write a calibration result as the calibrated occupant and seat that
    :func:`seatmodel.control.model_tuning` reads, for every contact model
    (:data:`seatmodel.control.CALIBRATED_FILE`), into ``folder``, by default the user's
    :func:`seatmodel.paths.user_calibrated_dir` (never into the installed package);
    returns the file written."""
    from .control import CALIBRATED_FILE  # noqa: PLC0415
    from .paths import user_calibrated_dir  # noqa: PLC0415

    p = report["problem"]
    folder = Path(folder) if folder is not None else user_calibrated_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / CALIBRATED_FILE
    members = [p["contact_model"], *p.get("joint", ())]
    method = report.get("method", {})
    if not p.get("joint"):
        method = {p["contact_model"]: method}
    how = "; ".join(f"{cm} " + ", ".join(f"{ax}: {c['method']}" for ax, c in by.items())
                    for cm, by in method.items()) or "z: random"
    data = {"parameters": report["parameters"],
            "source": f"calibrated with seatmodel calibrate (seed {report['seed']}, "
                      f"{report['maxiter']} generations) {fitted_on(members)} "
                      f"at {p['posture']} / backrest {p['backrest_support']}, measures at the "
                      f"bins of {p['duration_s']:g} s vertical runs, method {how}"
                      + (f"; held, not fitted: {', '.join(n for n, _ in p['fixed'])}"
                         if p.get("fixed") else ""),
            "calibration": {k: report.get(k) for k in ("objective", "measures", "seed",
                                                       "maxiter", "popsize", "wall_s",
                                                       "problem", "method", "final_check")}}
    path.write_text(json.dumps(data, indent=1, default=float))
    return path


def _problem_dict(problem: Problem) -> dict:
    d = asdict(problem)
    d["fixed"] = [list(item) for item in problem.fixed]  # as JSON gives it back
    d["joint"] = list(problem.joint)
    return d
