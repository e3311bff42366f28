"""Human response targets: load them, and measure the same quantities on a model run.

The shipped targets (``seatmodel/data/human_response_targets.csv``) are copied, with their
sources and status, from the project's reference data. Numeric targets have a lower and
upper bound; the others are qualitative and are reported, not scored. Users can add their
own measured frequency responses in the format of ``data/frf_targets_example.csv``
(output, axis, frequency_hz, gain, phase_deg, lower, upper, source) and calibrate to those.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Mapping

import numpy as np

from .analysis import at_frequency, peak, transmissibility


@dataclass(frozen=True)
class Target:
    """One row of the targets table; ``lower``/``upper`` are None for qualitative rows."""

    name: str
    quantity: str
    condition: str
    lower: float | None
    upper: float | None
    units: str
    status: str
    source: str

    @property
    def numeric(self) -> bool:
        return self.lower is not None and self.upper is not None

    def distance(self, value: float) -> float:
        """How far ``value`` lies outside [lower, upper], in units of the band width (0 inside)."""
        if not math.isfinite(value):
            return 10.0
        width = self.upper - self.lower
        return max(0.0, self.lower - value, value - self.upper) / width


@dataclass(frozen=True)
class FrfPoint:
    """A measured gain at one frequency with its band (user FRF targets)."""

    output: str
    axis: str
    frequency_hz: float
    gain: float
    lower: float
    upper: float
    phase_deg: float | None = None
    source: str = ""


def _num(text: str) -> float | None:
    text = (text or "").strip()
    return float(text) if text else None


def load_targets(path: str | Path | None = None) -> list[Target]:
    """The targets table (the shipped one by default)."""
    if path is None:
        text = resources.files("seatmodel").joinpath("data", "human_response_targets.csv").read_text()
    else:
        text = Path(path).read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    out = []
    for r in rows:
        out.append(Target(r["target"], r["quantity"], r["condition"], _num(r["lower"]),
                          _num(r["upper"]), r["units"], r["status"], r["source"]))
    return out


def load_frf_targets(path: str | Path) -> list[FrfPoint]:
    """User FRF targets in the format of ``data/frf_targets_example.csv``."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln and not ln.startswith("#")]
    out = []
    for r in csv.DictReader(lines):
        if r["axis"] not in ("x", "y", "z"):
            raise ValueError(f"FRF target axis must be x, y or z, got {r['axis']!r}")
        out.append(FrfPoint(r["output"], r["axis"], float(r["frequency_hz"]), float(r["gain"]),
                            float(r["lower"]), float(r["upper"]), _num(r.get("phase_deg", "")),
                            r.get("source", "")))
    return out


VERTICAL_OUTPUTS = ("seat.F_z", "pelvis.a_z", "trunk.a_z", "head.a_z")
"""The outputs the vertical measures read, each per unit ``seat.a_z``."""


def vertical_measures(run: Mapping[str, np.ndarray], fs: float = 1000.0) -> dict[str, float]:
    """The numeric vertical target quantities of a vertical lab run.

    Keys are target names: low-frequency transmissibility (its worst deviation from 1 is
    reported as the value farthest from 1 among pelvis, trunk and head at 0.1-0.5 Hz),
    apparent-mass resonance (Hz) and normalised peak, seat-to-head resonance (Hz) and peak.
    The curves are H1 estimates (:func:`seatmodel.analysis.transmissibility`, default
    segments); :func:`vertical_measures_from_curves` computes the same from any curves.
    """
    x = np.asarray(run["seat.a_z"])
    f = None
    curves = {}
    for name in VERTICAL_OUTPUTS:
        f, curves[name], _ = transmissibility(x, run[name], fs)
    return vertical_measures_from_curves(f, curves)


def vertical_measures_from_curves(f: np.ndarray, curves: Mapping[str, np.ndarray]
                                  ) -> dict[str, float]:
    """:func:`vertical_measures` from frequency responses per unit ``seat.a_z``.

    ``f`` (Hz) the frequency bins; ``curves`` maps each of :data:`VERTICAL_OUTPUTS` to its
    complex response at ``f`` (``seat.F_z`` in N per m/s2, the apparent mass being minus
    that; the accelerations in (m/s2)/(m/s2)), e.g. H1 estimates of a run or a linear
    model's response at the same bins. Bins where a curve is not finite (the linear model at
    f = 0) are never the peak; the resonances are bins of ``f`` (no interpolation), and the
    0.5 Hz apparent mass is taken at the bin nearest 0.5 Hz.
    """
    f = np.asarray(f, dtype=float)
    m = -np.asarray(curves["seat.F_z"])
    m05 = float(abs(at_frequency(f, m, 0.5)))
    fa, ga = peak(f, m, (1.0, 12.0))
    fh, gh = peak(f, curves["head.a_z"], (1.0, 12.0))
    low = (f >= 0.1) & (f <= 0.5)
    worst = 1.0
    for seg in ("pelvis", "trunk", "head"):
        mags = np.abs(np.asarray(curves[f"{seg}.a_z"])[low])
        cand = mags[np.argmax(np.abs(mags - 1.0))]
        if abs(cand - 1.0) > abs(worst - 1.0):
            worst = float(cand)
    return {"vz_low_freq_transmissibility": worst, "vz_apparent_mass_resonance": fa,
            "vz_apparent_mass_peak": ga / m05, "vz_stht_resonance": fh, "vz_stht_peak": gh,
            "apparent_mass_0p5hz_kg": m05}


def frf_measures(runs: Mapping[str, Mapping[str, np.ndarray]], points: list[FrfPoint],
                 fs: float = 1000.0) -> list[tuple[FrfPoint, float]]:
    """Model gain at each user FRF point; ``runs`` maps excitation axis -> lab run."""
    curves: dict[str, tuple[np.ndarray, dict[str, np.ndarray]]] = {}
    for p in points:
        f, by_output = curves.get(p.axis, (None, {}))
        if p.output not in by_output:
            run = runs[p.axis]
            f, by_output[p.output] = transmissibility(run[f"seat.a_{p.axis}"], run[p.output],
                                                      fs)[:2]
            curves[p.axis] = (f, by_output)
    return frf_measures_from_curves(curves, points)


def frf_measures_from_curves(curves: Mapping[str, tuple[np.ndarray, Mapping[str, np.ndarray]]],
                             points: list[FrfPoint]) -> list[tuple[FrfPoint, float]]:
    """:func:`frf_measures` from frequency responses: ``curves`` maps excitation axis ->
    (f in Hz, {output: complex response per unit ``seat.a_<axis>`` at f}); the gain is
    interpolated linearly in f (non-finite bins, e.g. f = 0 of a linear model, left out)."""
    out = []
    for p in points:
        f, by_output = curves[p.axis]
        mag = np.abs(np.asarray(by_output[p.output]))
        ok = np.isfinite(mag)
        out.append((p, float(np.interp(p.frequency_hz, np.asarray(f)[ok], mag[ok]))))
    return out
