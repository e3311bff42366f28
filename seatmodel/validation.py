"""Validation against human response targets and the seed paper's findings.

The measures here are shared by ``seatmodel validate`` (runs through the FMU) and the test
suite (runs through :func:`seatmodel.simulate`, which gives the same numbers).

The seed paper's qualitative findings, with the measures we state for them:

1. ``MB_friction`` allows too little trunk motion: in fore-aft (x) and lateral (y)
   excitation, the trunk's and the head's rotation (pitch for x, roll for y) per seat
   acceleration, mean |H| over 0.3-3 Hz in rad/(m/s2), is lower with ``MB_friction`` than
   with ``MB_shear`` and with ``FE``.
2. In vertical excitation the ``FE`` backrest gives a higher seat-to-head transmissibility
   peak (0.5-12 Hz) than ``MB_shear``.
3. ``MB_shear`` and ``MB_friction`` are comparable in vertical excitation: seat-to-head peak
   gains within 15 % and peak frequencies within 0.75 Hz.
4. ``MB_shear`` is close to ``FE`` in fore-aft and lateral excitation: the head's
   translational transmissibility in the excitation axis differs by less than 25 % on
   average over 0.5-8 Hz (the pelvis-trunk-head mean is reported too).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from .analysis import apparent_mass, peak, transmissibility
from .names import CONTACT_MODELS
from .targets import load_targets, vertical_measures

FS_HZ = 1000.0
NORMALISE_AT_HZ = 0.5
"""Apparent mass is shown normalised by its value at this frequency (Hz), as the targets."""
ROTATION_OF = {"x": "y", "y": "x"}


def rotation_gain(run: Mapping[str, np.ndarray], axis: str, seg: str) -> float:
    """Mean |H| of seg.r_<rot> per seat.a_<axis> over 0.3-3 Hz (rad per m/s2)."""
    f, h, _ = transmissibility(run[f"seat.a_{axis}"], run[f"{seg}.r_{ROTATION_OF[axis]}"], FS_HZ)
    band = (f >= 0.3) & (f <= 3.0)
    return float(np.nanmean(np.abs(h[band])))


def stht_peak(run: Mapping[str, np.ndarray]) -> tuple[float, float]:
    f, h, _ = transmissibility(run["seat.a_z"], run["head.a_z"], FS_HZ)
    return peak(f, h, (0.5, 12.0))


def translation_difference(a: Mapping, b: Mapping, axis: str,
                           segments: Sequence[str] = ("pelvis", "trunk", "head")) -> float:
    """Mean relative difference of |H| of ``a`` against ``b`` (``segments``, excitation
    axis), 0.5-8 Hz."""
    diffs = []
    for seg in segments:
        f, ha, _ = transmissibility(a[f"seat.a_{axis}"], a[f"{seg}.a_{axis}"], FS_HZ)
        _, hb, _ = transmissibility(b[f"seat.a_{axis}"], b[f"{seg}.a_{axis}"], FS_HZ)
        band = (f >= 0.5) & (f <= 8.0)
        diffs.append(np.abs(np.abs(ha[band]) - np.abs(hb[band])) / np.abs(hb[band]))
    return float(np.mean(np.concatenate(diffs)))


def findings(runs: Callable[[str, str], Mapping]) -> list[dict]:
    """The four findings: each a dict with claim, measure text, values and ``holds``.

    ``runs(contact_model, axis)`` returns the 0.3 m/s2 lab run of that model and axis.
    """
    out = []
    vals, holds = {}, True
    for ax in ("x", "y"):
        for seg in ("trunk", "head"):
            g = {cm: rotation_gain(runs(cm, ax), ax, seg) for cm in CONTACT_MODELS}
            vals[f"{seg}.r_{ROTATION_OF[ax]} / a_{ax}"] = g
            holds &= g["MB_friction"] < g["MB_shear"] and g["MB_friction"] < g["FE"]
    out.append({"claim": 1, "text": "MB_friction gives lower trunk/head rotations than MB_shear "
                "and FE (fore-aft, lateral)", "values": vals, "holds": bool(holds)})
    p = {cm: stht_peak(runs(cm, "z")) for cm in CONTACT_MODELS}
    out.append({"claim": 2, "text": "FE gives a higher vertical seat-to-head peak than MB_shear",
                "values": {cm: {"f_hz": v[0], "gain": v[1]} for cm, v in p.items()},
                "holds": bool(p["FE"][1] > p["MB_shear"][1])})
    ratio = p["MB_shear"][1] / p["MB_friction"][1]
    df = abs(p["MB_shear"][0] - p["MB_friction"][0])
    out.append({"claim": 3, "text": "MB_shear and MB_friction comparable in vertical excitation "
                "(peak gains within 15 %, frequencies within 0.75 Hz)",
                "values": {"gain_ratio": ratio, "frequency_difference_hz": df},
                "holds": bool(abs(ratio - 1) < 0.15 and df < 0.75)})
    head = {ax: translation_difference(runs("MB_shear", ax), runs("FE", ax), ax, ("head",))
            for ax in ("x", "y")}
    mean3 = {ax: translation_difference(runs("MB_shear", ax), runs("FE", ax), ax)
             for ax in ("x", "y")}
    out.append({"claim": 4, "text": "MB_shear close to FE in fore-aft and lateral (head, mean "
                "|H| difference < 25 %, 0.5-8 Hz)",
                "values": {"head": head, "pelvis_trunk_head": mean3},
                "holds": bool(max(head.values()) < 0.25)})
    return out


def target_table(measures: Mapping[str, float], targets_path=None) -> list[dict]:
    rows = []
    for t in load_targets(targets_path):
        if not t.numeric or t.name not in measures:
            continue
        v = float(measures[t.name])
        rows.append({"target": t.name, "model": v, "lower": t.lower, "upper": t.upper,
                     "units": t.units, "pass": t.lower <= v <= t.upper, "status": t.status})
    return rows


def validate(fmu_path, out_dir, *, duration_s: float = 60.0,
             models: Sequence[str] = CONTACT_MODELS, workers=None,
             progress: bool = True) -> dict:
    """Run every target's condition through the FMU; write the report into ``out_dir``.

    Files: ``validation.csv`` (target / model / range / pass per contact model),
    ``findings.json``, ``apparent_mass.png``, ``seat_to_head.png``, ``summary.md``.
    """
    from .lumped import BASELINES, STATUS, simulate_lumped
    from .studies import LabRun, run_lab_fmu, run_parallel

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cases = [(cm, ax, rms) for cm in models for ax, rms in (("z", 0.3), ("z", 2.0), ("x", 0.3),
                                                            ("y", 0.3))]
    jobs = [(str(fmu_path), LabRun(cm, ax, duration_s, rms=rms)) for cm, ax, rms in cases]
    results = run_parallel(run_lab_fmu, jobs, workers, progress, desc="validate")
    runs = {case: res for case, res in zip(cases, results)}
    rows, curves = [], {}
    for cm in models:
        meas = vertical_measures(runs[(cm, "z", 0.3)])
        meas_hi = vertical_measures(runs[(cm, "z", 2.0)])
        for r in target_table(meas):
            rows.append({"contact_model": cm, **r})
        rows.append({"contact_model": cm, "target": "vz_softening",
                     "model": meas_hi["vz_apparent_mass_resonance"]
                     - meas["vz_apparent_mass_resonance"], "lower": None, "upper": 0.0,
                     "units": "Hz (resonance at 2.0 minus at 0.3 m/s2)",
                     "pass": meas_hi["vz_apparent_mass_resonance"]
                     < meas["vz_apparent_mass_resonance"], "status": "CONFIRMED (abstract)"})
        curves[cm] = runs[(cm, "z", 0.3)]
    fnd = findings(lambda cm, ax: runs[(cm, ax, 0.3)]) if set(models) >= set(
        CONTACT_MODELS) else []
    base = {}
    x = runs[(models[0], "z", 0.3)]["seat.a_z"]
    for m in BASELINES:
        r = simulate_lumped(m, np.asarray(x), FS_HZ)
        f, am, _ = apparent_mass(r["seat.F_z"], r["seat.a_z"], FS_HZ, normalise_at=NORMALISE_AT_HZ)
        f2, h, _ = transmissibility(r["seat.a_z"], r["head.a_z"], FS_HZ)
        base[m.name] = {"am": (f, am), "stht": (f2, h)}
    _plots(curves, base, out)
    if {"x", "y"} <= {ax for _, ax, _ in cases}:
        horizontal_plot({cm: {ax: runs[(cm, ax, 0.3)] for ax in ("x", "y")} for cm in models},
                        out / "horizontal.png")
    with open(out / "validation.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["contact_model", "target", "model", "lower", "upper",
                                           "units", "pass", "status"])
        w.writeheader()
        w.writerows(rows)
    (out / "findings.json").write_text(json.dumps(fnd, indent=1, default=float))
    lines = [f"# Validation ({duration_s:g} s per run, through SeatedHuman.fmu)", "",
             "| contact model | target | model | range | pass |", "|---|---|---|---|---|"]
    for r in rows:
        rng = f"{r['lower']:g} - {r['upper']:g}" if r["lower"] is not None else "falls"
        lines.append(f"| {r['contact_model']} | {r['target']} | {r['model']:.3f} | {rng} | "
                     f"{'yes' if r['pass'] else 'NO'} |")
    lines += ["", "## Seed paper findings", ""]
    for fnd_row in fnd:
        lines.append(f"- Finding {fnd_row['claim']} ({fnd_row['text']}): "
                     f"{'holds' if fnd_row['holds'] else 'does NOT hold'}; "
                     f"values: {json.dumps(fnd_row['values'], default=lambda v: round(float(v), 4))}")
    lines += ["", f"## Lumped baselines ({STATUS})", ""]
    for name, b in base.items():
        fa, ga = peak(*b["am"], (1.0, 12.0))  # normalised at NORMALISE_AT_HZ
        fh_, gh = peak(*b["stht"], (1.0, 12.0))
        lines.append(f"- {name}: apparent-mass peak {ga:.2f} at {fa:.2f} Hz; seat-to-head "
                     f"{gh:.2f} at {fh_:.2f} Hz (vertical only: no fore-aft, lateral or rotation)")
    lines += ["", "Figures: `apparent_mass.png`, `seat_to_head.png`, `horizontal.png`."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return {"rows": rows, "findings": fnd}


def _plots(curves: Mapping[str, Mapping], base: Mapping, out: Path) -> None:
    from .plotting import _new_figure, _save

    for kind, fname, ylabel, band in (("am", "apparent_mass.png",
                                       "apparent mass / value at 0.5 Hz (-)", (1.2, 2.0)),
                                      ("stht", "seat_to_head.png",
                                       "seat-to-head transmissibility (-)", (1.1, 2.0))):
        fig = _new_figure((8, 4.5))
        ax = fig.subplots()
        ax.axvspan(4.0, 6.5, color="0.9", label="target resonance 4-6.5 Hz")
        ax.axhspan(*band, color="0.8", alpha=0.4, label=f"target peak {band[0]}-{band[1]}")
        for cm, r in curves.items():
            if kind == "am":
                f, h, _ = apparent_mass(r["seat.F_z"], r["seat.a_z"], FS_HZ, normalise_at=NORMALISE_AT_HZ)
            else:
                f, h, _ = transmissibility(r["seat.a_z"], r["head.a_z"], FS_HZ)
            sel = (f >= 0.3) & (f <= 12)
            ax.plot(f[sel], np.abs(h[sel]), lw=1.5, label=cm)
        for name, b in base.items():
            f, h = b[kind]  # the apparent mass normalised at NORMALISE_AT_HZ
            sel = (f >= 0.3) & (f <= 12)
            ax.plot(f[sel], np.abs(h[sel]), "--", lw=1.0, label=f"{name} (baseline)")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.3, 12)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        _save(fig, out / fname)


def horizontal_plot(runs: Mapping[str, Mapping[str, Mapping]], path: Path) -> None:
    """Fore-aft and lateral transmissibility of the contact models: head and trunk
    translation in the excitation axis, and their rotation (pitch in x, roll in y).

    ``runs[contact_model][axis]`` is the 0.3 m/s2 lab run of that model in that axis.
    """
    from .plotting import _new_figure, _save

    fig = _new_figure((11, 6))
    axes = fig.subplots(2, 4, sharex=True)
    for row, ax_name in enumerate(("x", "y")):
        rot = ROTATION_OF[ax_name]
        panels = ((f"head.a_{ax_name}", "head translation (-)"),
                  (f"trunk.a_{ax_name}", "trunk translation (-)"),
                  (f"head.r_{rot}", "head rotation (rad/(m/s2))"),
                  (f"trunk.r_{rot}", "trunk rotation (rad/(m/s2))"))
        for col, (name, label) in enumerate(panels):
            a = axes[row, col]
            for cm, by_axis in runs.items():
                r = by_axis[ax_name]
                f, h, _ = transmissibility(r[f"seat.a_{ax_name}"], r[name], FS_HZ)
                sel = (f >= 0.3) & (f <= 12.0)
                a.plot(f[sel], np.abs(h[sel]), lw=1.3, label=cm)
            a.set_title(f"{name} / seat.a_{ax_name}", fontsize=8)
            a.set_ylabel(label, fontsize=7)
            a.grid(True, alpha=0.3)
            if row == 1:
                a.set_xlabel("frequency (Hz)")
    axes[0, 0].legend(fontsize=7)
    _save(fig, path)
