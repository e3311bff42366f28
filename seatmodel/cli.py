"""The ``seatmodel`` command: simulate, transmissibility, linearize, compare-contacts, ride,
validate, calibrate, render, sweep, each writing CSV, PNG plots and a ``summary.md`` into
``--out DIR``; build-fmu, which builds the FMUs the others run; and check-fmu, which runs
the shipped reference cases against a SeatedHuman FMU (:mod:`seatmodel.fmu.check`).

Commands that run an FMU take ``--fmu PATH``; without it they use a built one
(:func:`seatmodel.fmu.project.find_fmu` gives the search order) or stop with one line saying
how to build it.

Imports are lazy, so ``seatmodel --help`` starts fast.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


FMU_HELP = ("%s.fmu (default: a built one, searched as 'seatmodel build-fmu --help' "
            "says)")


def _common(p: argparse.ArgumentParser, duration: bool = True) -> None:
    p.add_argument("--out", type=Path, required=True, help="output folder (created)")
    if duration:
        p.add_argument("--duration", type=float, default=60.0,
                       help="simulated seconds per run (default: the reference experiments' 60 s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _fmu(path: Path | None, name: str) -> Path:
    """The FMU to use: ``path`` if given, else a built ``<name>.fmu`` found by
    :func:`seatmodel.fmu.project.find_fmu` (never built here: a missing one is an error
    that says how to build it)."""
    from seatmodel.fmu.project import find_fmu

    if path is not None:
        if not path.is_file():
            raise SystemExit(f"error: no FMU at {path}")
        return path
    try:
        found = find_fmu(name)
    except FileNotFoundError as exc:
        raise SystemExit(f"error: {exc}") from None
    print(f"using {found}", file=sys.stderr)
    return found


def cmd_build_fmu(args) -> int:
    from seatmodel.errors import FmuError
    from seatmodel.fmu.project import build_fmus, default_fmu_dir

    out = args.out if args.out is not None else default_fmu_dir()
    print(f"building SeatedHuman.fmu and VehicleRide.fmu into {out} (about a minute)",
          file=sys.stderr)
    try:
        paths = build_fmus(out, platforms=args.platforms)
    except FmuError as exc:
        first, _, rest = str(exc).partition("\n")
        if rest and args.verbose:
            print(rest, file=sys.stderr)
        raise SystemExit(f"error: {first}" + ("" if not rest or args.verbose
                                              else " (--verbose shows the details)")) from None
    for p in paths:
        print(f"built and validated {p}")
    return 0


def cmd_check_fmu(args) -> int:
    from seatmodel.fmu.check import CheckError, check_fmu, write_junit_error

    try:
        report = check_fmu(args.fmu, tolerance=args.tolerance, platform=args.platform)
    except CheckError as exc:
        if args.junit is not None:
            write_junit_error(args.junit, args.fmu, str(exc))
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report.table())
    if args.junit is not None:
        print(f"wrote {report.write_junit(args.junit)}")
    return 0 if report.passed else 1


def cmd_simulate(args) -> int:
    import numpy as np

    from seatmodel.plotting import _new_figure, _save
    from seatmodel.simulator import simulate
    from seatmodel.studies import LabRun

    t, acc = LabRun(args.contact_model, args.axis, args.duration, args.rms,
                    args.seed).record()
    params = {"posture": args.posture, "backrest_support": args.backrest_support}
    r = simulate(t, acc, args.contact_model, params)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    arr = r.to_structured()
    np.savetxt(out / "result.csv", np.column_stack([arr[nm] for nm in arr.dtype.names]),
               delimiter=",", header=",".join(arr.dtype.names), comments="", fmt="%.9g")
    fig = _new_figure((9, 5))
    axes = fig.subplots(2, 1, sharex=True)
    for seg in ("seat", "trunk", "head"):
        name = f"{seg}.a_{args.axis}"
        axes[0].plot(t, r[name], lw=0.6, label=name)
    axes[0].set_ylabel("m/s2")
    axes[0].legend(loc="upper right")
    axes[1].plot(t, r["seat.F_z"], lw=0.6, color="k")
    axes[1].set_ylabel("seat.F_z (N)")
    axes[1].set_xlabel("time (s)")
    _save(fig, out / "simulate.png")
    rms = {n: float(np.std(r[n])) for n in (f"pelvis.a_{args.axis}", f"trunk.a_{args.axis}",
                                             f"head.a_{args.axis}")}
    lines = [f"# simulate: {args.contact_model}, {args.axis} excitation, {args.duration:g} s, "
             f"{args.rms:g} m/s2 rms", "", "| output | rms (m/s2) |", "|---|---|"]
    lines += [f"| {k} | {v:.4f} |" for k, v in rms.items()]
    lines += ["", "`result.csv`: every contract output at 1 kHz; `simulate.png`."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out}/result.csv, simulate.png, summary.md")
    return 0


def cmd_transmissibility(args) -> int:
    from seatmodel.plotting import plot_transmissibility_grid
    from seatmodel.simulator import simulate
    from seatmodel.studies import AXES, LabRun, transmissibility_set
    import numpy as np

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    params = {"posture": args.posture, "backrest_support": args.backrest_support}
    if args.method == "linear":  # exact small-signal response of the linearised occupant
        from seatmodel.linear import linearize, transmissibility_set as linear_set

        linear = linearize(args.contact_model, params)
        lines = [f"# Transmissibility of {args.contact_model} (linearised, small signal)", ""]
    else:
        lines = [f"# Transmissibility of {args.contact_model} ({args.duration:g} s per axis)",
                 ""]
    for ax in (AXES if args.axis == "all" else (args.axis,)):
        if args.method == "linear":
            curves = linear_set(linear, ax)
        else:
            t, acc = LabRun(args.contact_model, ax, args.duration, args.rms,
                            args.seed).record()
            r = simulate(t, acc, args.contact_model, params)
            curves = transmissibility_set(r, ax)
        plot_transmissibility_grid({args.contact_model: curves},
                                   title=f"{args.contact_model}: {ax} excitation",
                                   path=out / f"transmissibility_{ax}.png")
        with open(out / f"transmissibility_{ax}.csv", "w") as fh:
            names = list(curves)
            f = curves[names[0]][0]
            band = (f >= 0.1) & (f <= 12.0)
            fh.write("frequency_hz," + ",".join(f"|{n}|" for n in names) + "\n")
            for i in np.flatnonzero(band):
                fh.write(f"{f[i]:.4f}," + ",".join(f"{abs(curves[n][1][i]):.6g}" for n in names)
                         + "\n")
        from seatmodel.analysis import peak
        fp, gp = peak(*curves[f"head.a_{ax}"][:2], (0.5, 12.0))
        lines.append(f"- {ax}: seat-to-head peak {gp:.2f} at {fp:.2f} Hz")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")
    return 0


def cmd_linearize(args) -> int:
    from seatmodel.linear import linearize, summary_markdown

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    model = linearize(args.contact_model, {"posture": args.posture,
                                           "backrest_support": args.backrest_support})
    model.save(out / "linear_model.npz")
    model.save(out / "linear_model.mat")
    title = (f"Linearised occupant: {args.contact_model} ({args.posture}, backrest "
             f"{args.backrest_support})")
    (out / "summary.md").write_text(summary_markdown(model, title))
    print(f"wrote {out}/linear_model.npz, linear_model.mat, summary.md")
    return 0


def cmd_compare_contacts(args) -> int:
    from seatmodel.studies import compare_contacts

    fmu = _fmu(args.fmu, "SeatedHuman")
    summary = compare_contacts(fmu, args.out, duration_s=args.duration,
                               workers=args.workers, progress=not args.no_progress)
    print((args.out / "summary.md").read_text())
    return 0 if summary else 1


def cmd_ride(args) -> int:
    from seatmodel.studies import RideCase, ride_study

    vehicle = _fmu(args.vehicle_fmu, "VehicleRide")
    occupant = _fmu(args.fmu, "SeatedHuman")
    case = RideCase(road_class=args.road_class, speed_m_s=args.speed, duration_s=args.duration,
                    seed=args.seed, contact_model=args.contact_model)
    ride_study(vehicle, occupant, args.out, case, workers=args.workers,
               progress=not args.no_progress)
    print((args.out / "summary.md").read_text())
    return 0


def cmd_validate(args) -> int:
    from seatmodel.validation import validate

    fmu = _fmu(args.fmu, "SeatedHuman")
    validate(fmu, args.out, duration_s=args.duration, workers=args.workers,
             progress=not args.no_progress)
    print((args.out / "summary.md").read_text())
    return 0


def cmd_calibrate(args) -> int:
    from seatmodel.calibration import (Problem, calibrate, fitted_on, install_result,
                                       shipped_body_parameters)
    from seatmodel.plotting import _new_figure, _save

    out = args.out
    first, *others = args.contact_models
    problem = Problem(first, args.posture, args.backrest_support, duration_s=args.duration,
                      seed=0, targets_path=str(args.targets) if args.targets else None,
                      frf_path=str(args.frf_targets) if args.frf_targets else None,
                      fixed=shipped_body_parameters() if args.fix_body else (),
                      joint=tuple(others), method=args.method)
    report = calibrate(problem, out, maxiter=args.maxiter, popsize=args.popsize,
                       seed=args.seed, workers=args.workers, resume=not args.no_resume,
                       progress=not args.no_progress)
    fig = _new_figure((6, 3.5))
    ax = fig.subplots()
    gens = [h["generation"] for h in report["history"]]
    ax.semilogy(gens, [h["best_objective"] for h in report["history"]], "o-", label="best")
    ax.semilogy(gens, [h["mean_objective"] for h in report["history"]], ".--", label="mean")
    ax.set_xlabel("generation")
    ax.set_ylabel("objective")
    ax.legend()
    _save(fig, out / "objective.png")
    lines = [f"# Calibration: one occupant on one seat, {fitted_on(args.contact_models)}"
             f" ({args.posture}, backrest {args.backrest_support})", "",
             f"objective {report['objective']:.4g} after {len(report['history'])} "
             f"generations, wall time {report['wall_s']:.0f} s", "",
             "| parameter | value |", "|---|---|"]
    lines += [f"| {k} | {v:.4g} |" for k, v in report["parameters"].items()]
    measures = report["measures"] if others else {first: report["measures"]}
    methods = report["method"] if others else {first: report["method"]}
    lines += ["", "| contact model | method per axis | target quantity | model |",
              "|---|---|---|---|"]
    for cm, meas in measures.items():
        how = ", ".join(f"{a}: {c['method']}" for a, c in methods[cm].items())
        lines += [f"| {cm} | {how} | {k} | {v:.3f} |" for k, v in meas.items()]
    if args.install:
        path = install_result(report)
        lines += ["", f"installed for every contact model: `{path}` (read before the "
                  "package's own calibration; delete it to go back)"]
    lines.append("")
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print((out / "summary.md").read_text())
    return 0


def cmd_render(args) -> int:
    from seatmodel.render import export_mjcf, render_occupant

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# The occupant on the seat", ""]
    for cm in args.contact_models:
        params = {"contact_model": cm, "posture": args.posture,
                  "backrest_support": args.backrest_support}
        png = render_occupant(out / f"occupant_{cm}.png", params)
        xml = export_mjcf(out / f"occupant_{cm}.xml", params)
        lines.append(f"- {cm}: `{png.name}`, MJCF `{xml.name}` "
                     f"(`python -m mujoco.viewer --mjcf={xml}`)")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")
    return 0


def cmd_sweep(args) -> int:
    from seatmodel.sweep import load_spec, run

    try:
        spec = load_spec(args.spec, duration=args.duration)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from None
    occupant = _fmu(args.fmu, "SeatedHuman")
    vehicle = _fmu(args.vehicle_fmu, "VehicleRide") if spec.kind == "ride" else None
    try:
        path = run(spec, args.out, scheduler=args.scheduler, workers=args.workers,
                   fmu=occupant, vehicle_fmu=vehicle, progress=not args.no_progress)
    except KeyboardInterrupt:
        print(f"interrupted: the finished cases are in {args.out / 'results.csv'}; run the "
              "same command again to run only the missing ones", file=sys.stderr)
        return 130
    except (ValueError, RuntimeError) as exc:
        raise SystemExit(f"error: {exc}") from None
    print((args.out / "summary.md").read_text())
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from seatmodel.config import BACKREST_SUPPORTS, CONTACT_MODELS, POSTURES, ModelConfig
    from seatmodel.fmu.project import fmu_search_dirs

    search = " then ".join(str(d) for d in fmu_search_dirs())
    parser = argparse.ArgumentParser(
        prog="seatmodel", description="Seated-human vibration model: lab tests, contact-model "
        "comparison and rides through the FMUs; results (CSV, PNG, summary.md) go to --out.")
    sub = parser.add_subparsers(dest="command", required=True)
    d = ModelConfig()  # the contract's default enumeration items

    def lab_options(p):
        p.add_argument("--contact-model", default=d.contact_model,
                       choices=CONTACT_MODELS)
        p.add_argument("--posture", default=d.posture, choices=POSTURES)
        p.add_argument("--backrest-support", default=d.backrest_support, choices=BACKREST_SUPPORTS)
        p.add_argument("--rms", type=float, default=0.3, help="input rms (m/s2), default 0.3")
        p.add_argument("--seed", type=int, default=0, help="random signal seed")

    p = sub.add_parser("simulate", help="run the model on the lab signal (Python API)")
    lab_options(p)
    p.add_argument("--axis", default="z", choices=["x", "y", "z"])
    _common(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("transmissibility",
                       help="transmissibility of one contact model (Python API)")
    lab_options(p)
    p.add_argument("--axis", default="all", choices=["x", "y", "z", "all"])
    p.add_argument("--method", default="random", choices=["random", "linear"],
                   help="random: H1 estimate of a simulated lab run (default); linear: exact "
                        "small-signal response of the linearised occupant (no --duration)")
    _common(p)
    p.set_defaults(func=cmd_transmissibility)

    p = sub.add_parser("linearize", help="the settled occupant as a discrete-time linear state "
                       "space (linear_model.npz, linear_model.mat)")
    p.add_argument("--contact-model", default=d.contact_model,
                   choices=CONTACT_MODELS)
    p.add_argument("--posture", default=d.posture, choices=POSTURES)
    p.add_argument("--backrest-support", default=d.backrest_support, choices=BACKREST_SUPPORTS)
    _common(p, duration=False)
    p.set_defaults(func=cmd_linearize)

    p = sub.add_parser("compare-contacts",
                       help="the seed paper's study: 3 contact models x 3 axes through the FMU")
    p.add_argument("--fmu", type=Path, default=None, help=FMU_HELP % "SeatedHuman")
    p.add_argument("--workers", type=int, default=None, help="parallel runs (default: cores)")
    _common(p)
    p.set_defaults(func=cmd_compare_contacts)

    p = sub.add_parser("ride", help="vehicle + occupant on an ISO 8608 road: ISO 2631-1 comfort")
    p.add_argument("--fmu", type=Path, default=None, help=FMU_HELP % "SeatedHuman")
    p.add_argument("--vehicle-fmu", type=Path, default=None,
                   help=FMU_HELP % "VehicleRide")
    p.add_argument("--road-class", default="C", choices=list("ABCDEFGH"))
    p.add_argument("--speed", type=float, default=20.0, help="vehicle speed (m/s)")
    p.add_argument("--seed", type=int, default=0, help="road seed")
    p.add_argument("--contact-model", default=d.contact_model,
                   choices=CONTACT_MODELS)
    p.add_argument("--workers", type=int, default=None)
    _common(p)
    p.set_defaults(func=cmd_ride)

    p = sub.add_parser("validate", help="targets and the seed paper's findings, through the FMU")
    p.add_argument("--fmu", type=Path, default=None, help=FMU_HELP % "SeatedHuman")
    p.add_argument("--workers", type=int, default=None)
    _common(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("calibrate", help="fit compliance (and, with FRF targets, postural) "
                       "parameters to the human response targets")
    p.add_argument("--contact-models", nargs="+", default=["FE"],
                   choices=CONTACT_MODELS,
                   help="fitted jointly: one occupant on one seat, the objective their mean "
                        "(default FE, the seat's physical model; MB_shear's restraints are "
                        "identified from it afterwards by python -m seatmodel.reduction)")
    p.add_argument("--posture", default=d.posture, choices=POSTURES)
    p.add_argument("--backrest-support", default=d.backrest_support, choices=BACKREST_SUPPORTS)
    p.add_argument("--maxiter", type=int, default=12, help="generations (default 12)")
    p.add_argument("--popsize", type=int, default=6, help="population per parameter (default 6)")
    p.add_argument("--seed", type=int, default=1, help="optimiser seed (same seed, same result)")
    p.add_argument("--workers", type=int, default=None, help="parallel evaluations (cores)")
    p.add_argument("--targets", type=Path, default=None, help="targets CSV (default: shipped)")
    p.add_argument("--frf-targets", type=Path, default=None,
                   help="measured FRFs to fit too (format: seatmodel/data/frf_targets_example.csv)")
    p.add_argument("--method", default="auto", choices=("auto", "random"),
                   help="auto (default): the linear model for every axis where a measured "
                        "check says it agrees with random runs; random: random runs only")
    p.add_argument("--fix-body", action="store_true",
                   help="hold the body parameters (spine, viscera) at the shipped calibration "
                        "and fit only the seat")
    p.add_argument("--no-resume", action="store_true", help="ignore an existing checkpoint")
    p.add_argument("--install", action="store_true",
                   help="write the result where the model reads it first: "
                        "$SEATMODEL_CALIBRATED_DIR, else $XDG_DATA_HOME/seatmodel/calibrated "
                        "(~/.local/share/seatmodel/calibrated)")
    _common(p)
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("render", help="PNG picture and MJCF file of the occupant on the seat")
    p.add_argument("--contact-models", nargs="+", default=list(CONTACT_MODELS),
                   choices=CONTACT_MODELS)
    p.add_argument("--posture", default=d.posture, choices=POSTURES)
    p.add_argument("--backrest-support", default=d.backrest_support, choices=BACKREST_SUPPORTS)
    _common(p, duration=False)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("sweep", help="a parameter study (full factorial of a TOML spec) on "
                       "Dask: one row per case in results.csv, resumable")
    p.add_argument("spec", type=Path, help="study spec: TOML with [grid] and [case] tables")
    p.add_argument("--scheduler", default=None,
                   help="address of a running Dask scheduler, tcp://HOST:PORT "
                        "(default: a local cluster)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: cores); with --scheduler, wait "
                        "for this many workers")
    p.add_argument("--fmu", type=Path, default=None, help=FMU_HELP % "SeatedHuman")
    p.add_argument("--vehicle-fmu", type=Path, default=None,
                   help="for ride studies: " + FMU_HELP % "VehicleRide")
    p.add_argument("--duration", type=float, default=None,
                   help="simulated seconds per case (default: the spec's [case] duration, "
                        "else 60 s)")
    _common(p, duration=False)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("build-fmu", help="build SeatedHuman.fmu and VehicleRide.fmu (both native) "
                       "from the installed package (about a minute)",
                       description="Build and validate SeatedHuman.fmu and VehicleRide.fmu. "
                       "Commands that run an FMU look for them, without --fmu, in: "
                       f"{search}. Needs gcc and binutils; with mingw-w64, SeatedHuman.fmu "
                       "also gets its win64 binaries.")
    p.add_argument("--out", type=Path, default=None,
                   help=f"output folder (default: {fmu_search_dirs()[0]}, where the commands "
                        "look first)")
    p.add_argument("--platforms", nargs="+", default=None, choices=["linux64", "win64"],
                   help="SeatedHuman binaries required (default: linux64, and win64 when "
                        "mingw-w64 is installed)")
    p.add_argument("--verbose", action="store_true",
                   help="on failure, print the compiler's or validator's full output")
    p.set_defaults(func=cmd_build_fmu)

    from seatmodel.fmu.check import DEFAULT_TOLERANCE, PLATFORMS  # light: numpy only

    p = sub.add_parser("check-fmu", help="run the shipped reference cases against a "
                       "SeatedHuman FMU (FMI 2.0 or 3.0); exit 1 if an output leaves its "
                       "tolerance",
                       description="Simulate FMU (fmpy on this machine's platform, or its win64 "
                       "binaries under wine) on every "
                       "shipped reference case (one per contact model) and compare every "
                       "reference output. Measure: worst |deviation| / rms of the reference "
                       "output (rms floored at 1e-6 SI units). Prints a table; exit code 0 "
                       "all within tolerance, 1 some output outside it, 2 the FMU cannot be "
                       "checked (not a SeatedHuman FMU, no binary here, a variable missing, "
                       "the run failed).")
    p.add_argument("fmu", type=Path, metavar="FMU", help="the SeatedHuman FMU to check")
    p.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE, metavar="T",
                   help=f"largest worst |deviation| / rms that passes (default "
                        f"{DEFAULT_TOLERANCE:g}: rounding of another compiler or platform "
                        "passes, any change of the model's data fails)")
    p.add_argument("--junit", type=Path, default=None, metavar="FILE",
                   help="also write JUnit XML: one testcase per case and output")
    p.add_argument("--platform", default=PLATFORMS[0], choices=PLATFORMS,
                   help=f"binaries to run: {PLATFORMS[0]} (this machine, in fmpy; default)"
                        + (", or win64 under wine (FMI 2.0 or 3.0; needs wine and mingw-w64, "
                           "which builds the project's C host)" if len(PLATFORMS) > 1 else ""))
    p.set_defaults(func=cmd_check_fmu)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)
