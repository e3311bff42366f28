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
backrest cushion stiffness 8 - 80 kN/m         softer than the pan
spine axial stiffness      50 - 500 kN/m       lumbar spine and disc in compression
viscera stiffness          4 - 40 kN/m         abdominal viscera mode 4-10 Hz
foam Young's modulus       40 - 250 kPa        seat foams (20-150 kPa) to viscoelastic foam
trunk reflex kp            100 - 1500 N.m/rad  order of standing-balance gains (PMC5664365)
neck reflex kp             5 - 150 N.m/rad
neural lag                 0.02 - 0.12 s       neural delay about 0.1 s
=========================  ==================  ===============================================

Damping ratios are turned into N.s/m with the mass each element carries (a share of the body
mass), so the bounds stay meaningful when the parameters move.

Method: ``scipy.optimize.differential_evolution`` (bounded, global, seeded, deterministic
with ``updating="deferred"``), candidates evaluated in parallel in worker processes (one per
core), a checkpoint after every generation (resumable), a progress bar and an objective log.
"""

from __future__ import annotations

import csv
import json
import math
import multiprocessing
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .control import ModelTuning, apply_parameters, model_tuning
from .targets import FrfPoint, Target, frf_measures, load_targets, vertical_measures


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
    Bound("cushion_backrest_k", 8e3, 80e3, log=True),
    Bound("cushion_backrest_zeta", 0.1, 0.8),
    Bound("spine_k", 50e3, 500e3, log=True),
    Bound("spine_zeta", 0.05, 0.6),
    Bound("viscera_k", 4e3, 40e3, log=True),
    Bound("viscera_zeta", 0.1, 0.6),
)
FOAM_BOUND = Bound("foam_young_modulus_pa", 40e3, 250e3, log=True)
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
    """The searched parameters of a contact model (``fixed`` ones left out)."""
    bounds = list(VERTICAL_BOUNDS)
    if contact_model == "FE":
        bounds = [b for b in bounds if not b.name.startswith("cushion_backrest")] + [FOAM_BOUND]
    if frf:
        bounds += list(POSTURAL_BOUNDS)
    return tuple(b for b in bounds if b.name not in fixed)


def shipped_body_parameters(contact_model: str) -> tuple[tuple[str, float], ...]:
    """The body parameters (:data:`BODY_PARAMETERS`) of a contact model's shipped
    calibration, for ``Problem.fixed``: calibrate the seat of one contact model with the
    human found with another (the seed paper fitted its EHM with ``MB_shear`` and kept it
    for the other contact models)."""
    from importlib import resources  # noqa: PLC0415

    path = resources.files("seatmodel").joinpath("data", "calibrated", f"{contact_model}.json")
    try:
        values = json.loads(path.read_text())["parameters"]
    except (FileNotFoundError, OSError, KeyError) as exc:
        raise ValueError(f"no shipped calibration of {contact_model} to take the body "
                         f"parameters from ({path})") from exc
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

    def bounds(self) -> tuple[Bound, ...]:
        return parameter_bounds(self.contact_model, self.frf_path is not None,
                                tuple(name for name, _ in self.fixed))

    def values(self, searched: Mapping[str, float]) -> dict[str, float]:
        """All calibrated parameters: the fixed ones and ``searched``."""
        return {**dict(self.fixed), **searched}


def _lab(problem: Problem, tuning: ModelTuning, axis: str):
    from .excitation import lab_input, random_noise
    from .simulator import simulate

    fs = 1000.0
    n = int(round(problem.duration_s * fs))
    t = np.arange(n) / fs
    acc = lab_input(random_noise(problem.duration_s, fs, rms=0.3, seed=problem.seed), axis)
    return simulate(t, acc, problem.contact_model,
                    {"posture": problem.posture, "backrest_support": problem.backrest_support},
                    tuning=tuning)


REST_LIMIT = 0.01
"""Largest acceleration (m/s2) allowed with zero input: a candidate that does not stay at rest
(a limit cycle, an instability) is rejected whatever its frequency response."""


def at_rest_acceleration(problem: Problem, tuning: ModelTuning, duration_s: float = 5.0) -> float:
    """Largest |a| of the five measurement points in ``duration_s`` of zero input (m/s2)."""
    from .interface import AXES, SEGMENTS_ALL
    from .simulator import simulate

    t = np.arange(int(round(duration_s * 1000)) + 1) / 1000.0
    try:
        r = simulate(t, np.zeros((t.size, 6)), problem.contact_model,
                     {"posture": problem.posture, "backrest_support": problem.backrest_support},
                     tuning=tuning)
    except Exception:  # noqa: BLE001 - unstable
        return math.inf
    return float(max(np.max(np.abs(r[f"{s}.a_{a}"])) for s in SEGMENTS_ALL for a in AXES))


def evaluate(problem: Problem, values: Mapping[str, float]) -> dict:
    """Run the model with ``values``; return measures, per-target distances and objective."""
    base = model_tuning(problem.posture, problem.contact_model, problem.backrest_support)
    tuning = apply_parameters(base, problem.values(values))
    targets = [t for t in load_targets(problem.targets_path) if t.numeric]
    try:
        run = _lab(problem, tuning, "z")
        measures = vertical_measures(run)
    except Exception as exc:  # an unstable candidate scores badly, it does not stop the search
        return {"objective": 1e3, "error": repr(exc), "measures": {}, "distances": {}}
    distances = {t.name: t.distance(measures[t.name]) for t in targets if t.name in measures}
    rest = at_rest_acceleration(problem, tuning)
    distances["at_rest"] = 0.0 if rest < REST_LIMIT else 10.0 + min(rest, 1e3)
    # inside every band, prefer the middle a little (a robust, unique optimum)
    centre = sum(((measures[t.name] - 0.5 * (t.lower + t.upper)) / (t.upper - t.lower)) ** 2
                 for t in targets if t.name in measures)
    objective = sum(d * d for d in distances.values()) + 0.02 * centre
    measures = dict(measures, at_rest_max_acc=rest)
    if problem.frf_path:
        from .targets import load_frf_targets

        points = load_frf_targets(problem.frf_path)
        runs = {"z": run}
        for ax in sorted({p.axis for p in points} - {"z"}):
            runs[ax] = _lab(problem, tuning, ax)
        for p, gain in frf_measures(runs, points):
            d = max(0.0, p.lower - gain, gain - p.upper) / max(p.upper - p.lower, 1e-9)
            distances[f"frf:{p.output}/{p.axis}@{p.frequency_hz:g}"] = d
            objective += d * d / max(1, len(points))
    return {"objective": float(objective), "measures": measures, "distances": distances}


def _objective(unit_x: np.ndarray, problem: Problem) -> float:
    values = {b.name: b.from_unit(u) for b, u in zip(problem.bounds(), unit_x)}
    return evaluate(problem, values)["objective"]


def calibrate(problem: Problem, out_dir: str | Path, *, maxiter: int = 12, popsize: int = 6,
              seed: int = 1, workers: int | None = None, resume: bool = True,
              progress: bool = True) -> dict:
    """Run the calibration; write the checkpoint, objective log and result into ``out_dir``.

    Returns a dict with the best parameters, the tuning (as a dict), the measures, the
    objective history and the wall time. The same ``seed`` gives the same parameters.
    """
    from scipy.optimize._differentialevolution import DifferentialEvolutionSolver

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bounds = problem.bounds()
    checkpoint = out / "checkpoint.json"
    init: str | np.ndarray = "latinhypercube"
    history: list[dict] = []
    done = 0
    if resume and checkpoint.is_file():
        state = json.loads(checkpoint.read_text())
        if state["problem"] == _problem_dict(problem) and state["seed"] == seed:
            init = np.array(state["population"])
            history = state["history"]
            done = len(history)
    ctx = multiprocessing.get_context("spawn")
    n_workers = workers or multiprocessing.cpu_count()
    t0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=maxiter, initial=done, desc=f"calibrate {problem.contact_model}",
                   unit="gen")
    with ctx.Pool(n_workers) as pool:
        solver = DifferentialEvolutionSolver(
            _objective, [(0.0, 1.0)] * len(bounds), args=(problem,), maxiter=max(1, maxiter - done),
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
                    "history": history}, indent=1))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(best=f"{history[-1]['best_objective']:.4g}")
            best = int(np.argmin(solver.population_energies))
            best_unit = solver._scale_parameters(solver.population[best])
    if bar is not None:
        bar.close()
    values = {b.name: b.from_unit(u) for b, u in zip(bounds, best_unit)}
    result = evaluate(problem, values)
    values = problem.values(values)
    base = model_tuning(problem.posture, problem.contact_model, problem.backrest_support)
    tuning = apply_parameters(base, values)
    wall = time.perf_counter() - t0
    with open(out / "objective_log.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["generation", "best_objective", "mean_objective",
                                           "wall_s"])
        w.writeheader()
        w.writerows(history)
    report = {"problem": _problem_dict(problem), "seed": seed, "maxiter": maxiter,
              "popsize": popsize, "parameters": values, "objective": result["objective"],
              "measures": result["measures"], "distances": result["distances"],
              "history": history, "wall_s": wall,
              "tuning": replace(tuning, source=f"calibrated (seatmodel calibrate, seed {seed}, "
                                f"{maxiter} generations)").to_dict()}
    (out / "result.json").write_text(json.dumps(report, indent=1))
    return report


def install_result(report: Mapping, package_data_dir: str | Path | None = None) -> Path:
    """Write a calibration result as the shipped compliance parameters of its contact model
    (``<model>.json``: applied to every posture and backrest height, see
    :func:`seatmodel.control.model_tuning`)."""
    p = report["problem"]
    folder = Path(package_data_dir) if package_data_dir else \
        Path(__file__).resolve().parent / "data" / "calibrated"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{p['contact_model']}.json"
    data = {"parameters": report["parameters"],
            "source": f"calibrated with seatmodel calibrate (seed {report['seed']}, "
                      f"{report['maxiter']} generations) at {p['posture']} / backrest "
                      f"{p['backrest_support']}, {p['duration_s']:g} s vertical runs"
                      + (f"; held, not fitted: {', '.join(n for n, _ in p['fixed'])}"
                         if p.get("fixed") else ""),
            "calibration": {k: report[k] for k in ("objective", "measures", "seed", "maxiter",
                                                   "popsize", "wall_s", "problem")}}
    path.write_text(json.dumps(data, indent=1, default=float))
    return path


def _problem_dict(problem: Problem) -> dict:
    from dataclasses import asdict
    d = asdict(problem)
    d["fixed"] = [list(item) for item in problem.fixed]  # as JSON gives it back
    return d
