"""ISO 2631-1 frequency weightings and whole-body vibration evaluation.

Frequency weightings ``Wk, Wd, Wc, We, Wj, Wf`` (ISO 2631-1:1997 Annex A, the same
definitions as ISO 8041) and ``Wb`` (ISO 2631-4 / BS 6841) as analogue responses
(:func:`response`) and as digital filters (:func:`weighting_sos`, :func:`weight`), plus the
evaluation quantities of ISO 2631-1: weighted r.m.s. (:func:`weighted_rms`), running r.m.s.
and MTVV (:func:`running_rms`, :func:`mtvv`), fourth-power vibration dose value
(:func:`vdv`), crest factor (:func:`crest_factor`), vibration total value
(:func:`vibration_total_value`), motion sickness dose value (:func:`msdv`), the comfort
reactions of Annex C (:func:`comfort_reaction`) and a ready-made table of all of these for a
simulation result or a measurement (:func:`comfort_table`).

Linear accelerations are in m/s2, angular accelerations in rad/s2 (weighted with ``We``
and turned into m/s2 by the multiplying factors in m/rad), time in s, frequencies in Hz.
Axes are ISO 2631-1 basicentric: x fore-aft, y lateral, z vertical.

Only numpy and scipy are imported; the filter parameters are a frozen copy of
``shared/reference/iso2631_filter_parameters.csv`` (the package never reads that file).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy import signal

from .analysis import _check_fs

__all__ = [
    "WeightingParams",
    "WEIGHTINGS",
    "MULTIPLYING_FACTORS",
    "COMFORT_REACTIONS",
    "CREST_FACTOR_LIMIT",
    "MTVV_RATIO_LIMIT",
    "VDV_RATIO_LIMIT",
    "response",
    "weighting_sos",
    "weight",
    "weighted_rms",
    "running_rms",
    "mtvv",
    "vdv",
    "crest_factor",
    "crest_factor_check",
    "vibration_total_value",
    "msdv",
    "comfort_reaction",
    "ComfortRow",
    "ComfortTable",
    "comfort_table",
]

_INF = math.inf
_Q_BAND = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingParams:
    """Parameters of one ISO 2631-1 / ISO 8041 frequency weighting.

    Frequencies in Hz (``inf`` = factor absent), quality factors and gain dimensionless.
    ``f1_hz``/``f2_hz``: band-limiting high-/low-pass corners (2nd-order Butterworth,
    ``q_band`` = 1/sqrt(2)); ``f3_hz``, ``f4_hz``, ``q4``: acceleration-velocity
    transition; ``f5_hz``, ``q5``, ``f6_hz``, ``q6``: upward step; ``k``: gain.
    """

    name: str
    use: str
    f1_hz: float
    f2_hz: float
    f3_hz: float
    f4_hz: float
    q4: float
    f5_hz: float
    q5: float
    f6_hz: float
    q6: float
    k: float
    status: str
    source: str
    q_band: float = _Q_BAND

    def __post_init__(self) -> None:
        for fld in ("f1_hz", "f2_hz", "f3_hz", "f4_hz", "f5_hz", "f6_hz"):
            value = getattr(self, fld)
            if not value > 0:
                raise ValueError(f"WeightingParams {self.name}: {fld} must be > 0, got {value}")
        if not (self.f1_hz < self.f2_hz):
            raise ValueError(f"WeightingParams {self.name}: need f1_hz < f2_hz")
        if math.isinf(self.f5_hz) != math.isinf(self.f6_hz):
            raise ValueError(f"WeightingParams {self.name}: f5_hz and f6_hz must both be "
                             "finite or both inf")


_SRC_2631 = ("ISO 2631-1:1997 Annex A Table A.1 / ISO 8041; copied from "
             "shared/reference/iso2631_filter_parameters.csv (sources there: "
             "jmrplens/phonometry human_vibration.py; janiex/SimulinkMatlab ISO2631.m)")

#: The frozen table of weightings: name -> parameters. Status as in the reference CSV.
WEIGHTINGS: Mapping[str, WeightingParams] = MappingProxyType({
    "Wk": WeightingParams("Wk", "z seat surface (comfort/health); feet x, y, z (comfort)",
                          0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0,
                          "CONFIRMED (two independent code reproductions agree)", _SRC_2631),
    "Wd": WeightingParams("Wd", "x, y seat surface; backrest y, z (comfort)",
                          0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                          "CONFIRMED", _SRC_2631),
    "Wc": WeightingParams("Wc", "backrest x (comfort)",
                          0.4, 100.0, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                          "CONFIRMED", _SRC_2631),
    "We": WeightingParams("We", "rotational rx, ry, rz seat (comfort)",
                          0.4, 100.0, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                          "CONFIRMED", _SRC_2631),
    "Wj": WeightingParams("Wj", "vertical head, recumbent",
                          0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0,
                          "CONFIRMED", _SRC_2631),
    # Wf: f3 = inf, so the a-v transition degenerates to a 2nd-order low-pass at f4 = 0.25 Hz.
    "Wf": WeightingParams("Wf", "motion sickness z",
                          0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0,
                          "CONFIRMED", _SRC_2631),
    "Wb": WeightingParams("Wb", "z rail ride comfort (ISO 2631-4, BS 6841)",
                          0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024,
                          "CONFIRMED (phonometry; BS 6841 band-limit file gives the same corners)",
                          "ISO 2631-4 / BS 6841:1987; copied from shared/reference/"
                          "iso2631_filter_parameters.csv (jmrplens/phonometry; "
                          "cseats/Footfall_app_data bs6841bandlimit.m)"),
})

#: Multiplying factors ISO 2631-1:1997 (values as given in the project issue; clause numbers
#: of the 1997 edition: 7.2.3 health, 8.2.2 comfort of seated persons).
#: (purpose, position) -> ((axis, weighting, k), ...). Units of k: 1 for linear axes,
#: m/rad for seat rotation (rad/s2 in, m/s2 out).
_FactorRow = tuple[tuple[str, str, float], ...]
MULTIPLYING_FACTORS: Mapping[tuple[str, str], _FactorRow] = MappingProxyType({
    ("comfort", "seat"): (("x", "Wd", 1.0), ("y", "Wd", 1.0), ("z", "Wk", 1.0)),
    ("comfort", "seat_rotation"): (("rx", "We", 0.63), ("ry", "We", 0.4), ("rz", "We", 0.2)),
    ("comfort", "backrest"): (("x", "Wc", 0.8), ("y", "Wd", 0.5), ("z", "Wd", 0.4)),
    ("comfort", "feet"): (("x", "Wk", 0.25), ("y", "Wk", 0.25), ("z", "Wk", 0.25)),
    ("health", "seat"): (("x", "Wd", 1.4), ("y", "Wd", 1.4), ("z", "Wk", 1.0)),
})

#: ISO 2631-1:1997 Annex C.2.3, likely comfort reactions to a weighted (total) value
#: (m/s2): (label, lower, upper). The ranges overlap on purpose.
COMFORT_REACTIONS: tuple[tuple[str, float, float], ...] = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, _INF),
)

#: ISO 2631-1:1997 6.2.1: above this crest factor the basic (r.m.s.) method may
#: underestimate the effect of the vibration; report MTVV or VDV as well (6.3).
CREST_FACTOR_LIMIT = 9.0

#: ISO 2631-1:1997 6.3.3 (eqs. 5, 6): ratios above which the additional methods (MTVV,
#: VDV) should be used as well: MTVV / a_w and VDV / (a_w T^(1/4)).
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75


# --------------------------------------------------------------------------- checks



def _check_signal(x: Any, name: str = "x", min_len: int = 1) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        raise ValueError(f"{name} must be an array of samples, got a scalar")
    if arr.shape[-1] < min_len:
        raise ValueError(f"{name} is too short: {arr.shape[-1]} samples, need at least {min_len}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def _params(name: str) -> WeightingParams:
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown weighting {name!r}; allowed: {', '.join(WEIGHTINGS)}") from None


# --------------------------------------------------------------------------- weightings


def _factor_list(p: WeightingParams) -> list[tuple[str, tuple[float, ...]]]:
    """The analogue factors of a weighting: (kind, corner frequencies in Hz)."""
    out: list[tuple[str, tuple[float, ...]]] = [("highpass", (p.f1_hz,)), ("lowpass", (p.f2_hz,))]
    if math.isfinite(p.f4_hz):
        out.append(("transition", (p.f3_hz, p.f4_hz)))
    if math.isfinite(p.f5_hz):
        out.append(("step", (p.f5_hz, p.f6_hz)))
    return out


def _section_tf(kind: str, w: tuple[float, ...],
                p: WeightingParams) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) in descending powers of s of one factor with corner angular frequencies w (rad/s)."""
    q = p.q_band
    if kind == "highpass":
        (w1,) = w
        return np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / q, w1 * w1])
    if kind == "lowpass":
        (w2,) = w
        return np.array([w2 * w2]), np.array([1.0, w2 / q, w2 * w2])
    if kind == "transition":
        w3, w4 = w
        a = np.array([1.0, w4 / p.q4, w4 * w4])
        if math.isinf(w3):  # (1) / (1 + s/(Q4 w4) + s^2/w4^2)
            return np.array([w4 * w4]), a
        # (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
        return np.array([w4 * w4 / w3, w4 * w4]), a
    if kind == "step":
        # (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2
        w5, w6 = w
        return np.array([1.0, w5 / p.q5, w5 * w5]), np.array([1.0, w6 / p.q6, w6 * w6])
    raise AssertionError(kind)  # pragma: no cover


def response(name: str, f: Any) -> np.ndarray:
    """Analogue frequency response of an ISO 2631-1 weighting.

    The product of the factors of ISO 2631-1:1997 Annex A (ISO 8041), with s = j 2 pi f:
    band limiting ``H_h = 1 / (1 + sqrt2 w1/s + (w1/s)^2)`` and
    ``H_l = 1 / (1 + sqrt2 s/w2 + (s/w2)^2)``; a-v transition
    ``H_t = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)``; upward step
    ``H_s = (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) * (w5/w6)^2``;
    ``H = K H_h H_l H_t H_s``. A factor whose corners are ``inf`` is 1 (``Wf``: f3 = inf,
    so ``H_t`` is a 2nd-order low-pass at f4).

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wj"``, ``"Wf"`` or ``"Wb"``.
    f : array_like
        Frequencies in Hz.

    Returns
    -------
    ndarray of complex
        Weighting factor (dimensionless: weighted m/s2 per m/s2; for ``We`` weighted
        rad/s2 per rad/s2), same shape as ``f``.

    Raises
    ------
    ValueError
        Unknown name, or ``f`` not finite.

    References
    ----------
    ISO 2631-1:1997 Annex A; ISO 8041:2005 (weighting definitions).

    Examples
    --------
    >>> round(float(abs(response("Wk", 1.0))), 3)
    0.482
    """
    p = _params(name)
    f_arr = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f_arr)):
        raise ValueError("f contains NaN or inf")
    s = 2j * np.pi * f_arr
    h = np.full(f_arr.shape, p.k, dtype=complex)
    for kind, corners in _factor_list(p):
        b, a = _section_tf(kind, tuple(2 * np.pi * c for c in corners), p)
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h


def _warp(fc: float, fs: float) -> float:
    """Corner fc (Hz) pre-warped so the bilinear section is exact at fp = min(fc, fs/4)."""
    if math.isinf(fc):
        return fc
    fp = min(fc, fs / 4.0)
    x = math.pi * fp / fs
    return fc * math.tan(x) / x


def weighting_sos(name: str, fs: float) -> np.ndarray:
    """Digital ISO 2631-1 weighting filter at sampling rate ``fs``, as second-order sections.

    Each analogue factor (band-limiting high-pass, low-pass, a-v transition, upward step)
    becomes one biquad by the bilinear transform (``scipy.signal.bilinear_zpk``, then
    ``zpk2sos``) after pre-warping every corner frequency ``fc`` of that factor: ``fc`` is
    replaced by ``fc * tan(pi fp/fs) / (pi fp/fs)`` with ``fp = min(fc, fs/4)``, so the
    digital factor equals the analogue one exactly at its corner (or at fs/4 when the corner
    lies above fs/4, e.g. the 100 Hz band limit at fs = 200 Hz, where it cannot be
    pre-warped at its own corner). The gain ``K`` goes into the first section.

    The bilinear transform squeezes the whole frequency axis into 0..fs/2, so the roll-offs
    (1/f above f4, 1/f^3 above f2) come out too steep: measured |digital|/|analogue| - 1 at
    fs = 1000 Hz is within 0.4 % up to 40 Hz but 3.2 % at 100 Hz and about -48 % at fs/4
    (Wk, Wd, Wc, We, Wb); at fs = 100 Hz about -20 % at 25 Hz. :func:`weight` therefore
    runs these sections at ``oversample * fs`` (default 8), which is accurate to fs/4.

    Parameters
    ----------
    name : str
        Weighting name (see :data:`WEIGHTINGS`).
    fs : float
        Sampling rate in Hz at which the filter runs.

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for ``scipy.signal.sosfilt``.

    Raises
    ------
    ValueError
        Unknown name, or fs not positive.
    """
    p = _params(name)
    fs = _check_fs(fs)
    sos_rows = []
    for kind, corners in _factor_list(p):
        warped = tuple(2 * np.pi * _warp(c, fs) for c in corners)
        b, a = _section_tf(kind, warped, p)
        z, pk, k = signal.tf2zpk(b, a)
        zd, pd, kd = signal.bilinear_zpk(z, pk, k, fs)
        sos_rows.append(signal.zpk2sos(zd, pd, kd))
    sos = np.vstack(sos_rows)
    sos[0, :3] *= p.k
    return sos


def weight(x: Any, fs: float, name: str, axis: int = -1, oversample: int = 8) -> np.ndarray:
    """Frequency-weight a time signal with an ISO 2631-1 weighting.

    The signal is up-sampled by the integer ``oversample`` (``scipy.signal.resample_poly``,
    a linear-phase FIR with its delay compensated), filtered with
    ``sosfilt(weighting_sos(name, oversample * fs), ...)`` (bilinear transform with
    pre-warped corners, see :func:`weighting_sos`) starting from rest, and taken back to
    ``fs`` by keeping every ``oversample``-th sample (exact, since the up-sampled signal has
    no content above the original fs/2). ``oversample=1`` is the plain causal bilinear
    filter at ``fs``.

    Measured accuracy of the whole chain with the default ``oversample=8`` (frequency
    response from an impulse, compared with :func:`response`, 0.2 Hz .. fs/4): Wk, Wd, Wc,
    We, Wj, Wb within 0.3 % in magnitude and 1.1 degree in phase at fs = 100 and 200 Hz,
    within 0.75 % and 0.2 degree at fs = 1000 Hz; Wf within 1.2 % where it is above
    1e-3. A unit sine at each third-octave frequency 0.5..40 Hz at fs = 1000 Hz reproduces
    |response| within 0.13 % (0.4 % with ``oversample=1``); see ``tests/test_iso2631.py``.

    The up-sampling FIR looks about 10 samples ahead, so the output is not strictly causal
    (irrelevant for r.m.s., MTVV and VDV). Discard the first seconds (several times
    1/f1: about 5 s for f1 = 0.4 Hz, 30 s for ``Wf``) if the record does not start from rest.

    Parameters
    ----------
    x : array_like
        Acceleration samples (m/s2, or rad/s2 for ``We``).
    fs : float
        Sampling rate in Hz.
    name : str
        Weighting name: ``Wk, Wd, Wc, We, Wj, Wf`` (or ``Wb``).
    axis : int
        Time axis of ``x``.
    oversample : int
        Integer factor for the internal sampling rate (>= 1).

    Returns
    -------
    ndarray
        Weighted signal, same shape and units as ``x``.

    Raises
    ------
    ValueError
        Unknown name, fs not positive, oversample not a positive integer, empty ``x`` or
        NaN/inf in ``x``.

    Examples
    --------
    >>> t = np.arange(20000) / 1000.0
    >>> aw = weight(np.sin(2 * np.pi * 5.0 * t), 1000.0, "Wk")
    >>> round(float(np.sqrt(2) * aw[10000:].std()), 2)
    1.04
    """
    _params(name)
    fs = _check_fs(fs)
    if (isinstance(oversample, bool) or not isinstance(oversample, (int, np.integer))
            or oversample < 1):
        raise ValueError(f"oversample must be a positive integer, got {oversample!r}")
    arr = _check_signal(x, "x")
    lfac = int(oversample)
    if lfac == 1:
        return signal.sosfilt(weighting_sos(name, fs), arr, axis=axis)
    up = signal.resample_poly(arr, lfac, 1, axis=axis)
    yu = signal.sosfilt(weighting_sos(name, lfac * fs), up, axis=axis)
    idx = [slice(None)] * yu.ndim
    idx[axis] = slice(0, None, lfac)
    return np.ascontiguousarray(yu[tuple(idx)])


# --------------------------------------------------------------------------- evaluation


def weighted_rms(aw: Any) -> float:
    """Weighted r.m.s. acceleration ``a_w = sqrt(mean(aw^2))`` (ISO 2631-1 6.1, eq. 1).

    Parameters
    ----------
    aw : array_like, 1-D
        Frequency-weighted acceleration (m/s2).

    Returns
    -------
    float
        a_w in m/s2 (the mean is not removed: weighting already removes DC).
    """
    a = _check_signal(aw, "aw")
    return float(np.sqrt(np.mean(a * a)))


def running_rms(aw: Any, fs: float, tau: float = 1.0, method: str = "linear") -> np.ndarray:
    """Running r.m.s. of a weighted signal (ISO 2631-1 6.3.1).

    ``method="linear"`` (eq. 2): ``a_w(t0) = [1/tau * integral_{t0-tau}^{t0} aw^2 dt]^(1/2)``;
    samples before the start count as zero, so the first ``tau`` seconds ramp up.
    ``method="exponential"`` (eq. 3, ISO 8041): ``[1/tau * integral_{-inf}^{t0} aw^2
    exp((t - t0)/tau) dt]^(1/2)``, discretised as a first-order recursive filter.

    Parameters
    ----------
    aw : array_like, 1-D
        Weighted acceleration (m/s2).
    fs : float
        Sampling rate in Hz.
    tau : float
        Integration time in s (the standard recommends 1 s).
    method : str
        ``"linear"`` or ``"exponential"``.

    Returns
    -------
    ndarray
        Running r.m.s. a_w(t0) in m/s2 at every sample.

    Raises
    ------
    ValueError
        fs or tau not positive, tau shorter than one sample, NaN, unknown method.
    """
    fs = _check_fs(fs)
    a = _check_signal(aw, "aw")
    if a.ndim != 1:
        raise ValueError(f"aw must be 1-D, got shape {a.shape}")
    if not (math.isfinite(tau) and tau > 0):
        raise ValueError(f"tau must be a positive time (s), got {tau}")
    n_win = int(round(tau * fs))
    if n_win < 1:
        raise ValueError(f"tau = {tau} s is shorter than one sample at fs = {fs} Hz")
    sq = a * a
    if method == "linear":
        c = np.concatenate(([0.0], np.cumsum(sq)))
        idx = np.arange(1, a.size + 1)
        win = c[idx] - c[np.maximum(idx - n_win, 0)]
        return np.sqrt(np.maximum(win, 0.0) / n_win)
    if method == "exponential":
        alpha = math.exp(-1.0 / (tau * fs))
        msq = signal.lfilter([(1.0 - alpha)], [1.0, -alpha], sq)
        return np.sqrt(np.maximum(msq, 0.0))
    raise ValueError(f"unknown method {method!r}; allowed: 'linear', 'exponential'")


def mtvv(aw: Any, fs: float, tau: float = 1.0, method: str = "linear") -> float:
    """Maximum transient vibration value: max of :func:`running_rms` (ISO 2631-1 6.3.1, eq. 4).

    Returns
    -------
    float
        MTVV in m/s2.
    """
    return float(np.max(running_rms(aw, fs, tau=tau, method=method)))


def vdv(aw: Any, fs: float) -> float:
    """Fourth-power vibration dose value ``VDV = [integral aw^4 dt]^(1/4)`` (ISO 2631-1 6.3.2).

    The integral is the sum of samples times 1/fs. For ``A sin(2 pi f t)`` over a whole
    number of periods, VDV = (3/8)^(1/4) A T^(1/4).

    Returns
    -------
    float
        VDV in m/s^1.75.
    """
    fs = _check_fs(fs)
    a = _check_signal(aw, "aw")
    return float((np.sum(a ** 4) / fs) ** 0.25)


def crest_factor(aw: Any) -> float:
    """Crest factor: max |aw| / r.m.s. of aw (ISO 2631-1 6.2.1); dimensionless.

    Raises
    ------
    ValueError
        NaN, empty input, or an all-zero signal (crest factor undefined).
    """
    a = _check_signal(aw, "aw")
    rms = weighted_rms(a)
    if rms == 0.0:
        raise ValueError("aw is identically zero: crest factor undefined")
    return float(np.max(np.abs(a)) / rms)


def crest_factor_check(aw: Any) -> tuple[float, bool, str]:
    """Crest factor with the advice of ISO 2631-1 6.2.1.

    Returns
    -------
    (crest_factor, exceeds, message)
        ``exceeds`` is True when the crest factor is above 9; the message then says that the
        basic method may underestimate and MTVV / VDV should be reported (6.3).
    """
    cf = crest_factor(aw)
    if cf > CREST_FACTOR_LIMIT:
        return cf, True, (f"crest factor {cf:.1f} > {CREST_FACTOR_LIMIT:g}: the basic r.m.s. "
                          "method may underestimate; report MTVV and VDV (ISO 2631-1 6.3)")
    return cf, False, f"crest factor {cf:.1f} <= {CREST_FACTOR_LIMIT:g}: basic method applies"


def vibration_total_value(awx: float, awy: float, awz: float,
                          kx: float = 1.0, ky: float = 1.0, kz: float = 1.0) -> float:
    """Vibration total value ``a_v = sqrt(kx^2 awx^2 + ky^2 awy^2 + kz^2 awz^2)``.

    ISO 2631-1:1997 eq. 9 (clause 6.5). Factors per position and purpose are in
    :data:`MULTIPLYING_FACTORS` (comfort seat 1, 1, 1; health seat 1.4, 1.4, 1; backrest
    0.8, 0.5, 0.4; feet 0.25; seat rotation 0.63, 0.4, 0.2 m/rad).

    Parameters
    ----------
    awx, awy, awz : float
        Weighted r.m.s. (or other) values of the three axes (m/s2, or rad/s2 for rotation).
    kx, ky, kz : float
        Multiplying factors (1, or m/rad for rotation).

    Returns
    -------
    float
        a_v in m/s2.
    """
    vals = np.array([awx, awy, awz, kx, ky, kz], dtype=float)
    if not np.all(np.isfinite(vals)):
        raise ValueError("vibration_total_value: inputs contain NaN or inf")
    return float(math.sqrt((kx * awx) ** 2 + (ky * awy) ** 2 + (kz * awz) ** 2))


def msdv(aw_f: Any, fs: float) -> float:
    """Motion sickness dose value ``MSDV_z = [integral aw_f^2 dt]^(1/2)`` (ISO 2631-1 9.2.2).

    Parameters
    ----------
    aw_f : array_like
        Vertical acceleration weighted with ``Wf`` (m/s2).
    fs : float
        Sampling rate (Hz).

    Returns
    -------
    float
        MSDV in m/s^1.5. For ``A sin`` over whole periods T: A/sqrt(2) * sqrt(T).
    """
    fs = _check_fs(fs)
    a = _check_signal(aw_f, "aw_f")
    return float(math.sqrt(np.sum(a * a) / fs))


def comfort_reaction(a: float) -> tuple[str, ...]:
    """Likely comfort reaction(s) of ISO 2631-1:1997 Annex C.2.3 for a weighted value.

    The standard's ranges overlap (0.5-0.63, 0.8-1.0, 1.25-1.6, 2-2.5 m/s2 belong to two
    categories), so every matching label is returned, lowest first. Bounds: lower
    inclusive, upper exclusive.

    Parameters
    ----------
    a : float
        Weighted r.m.s. or vibration total value (m/s2), >= 0.

    Returns
    -------
    tuple of str
        One or two labels.

    Examples
    --------
    >>> comfort_reaction(0.55)
    ('a little uncomfortable', 'fairly uncomfortable')
    """
    a = float(a)
    if not (math.isfinite(a) and a >= 0):
        raise ValueError(f"comfort_reaction needs a finite value >= 0 (m/s2), got {a}")
    return tuple(lbl for lbl, lo, hi in COMFORT_REACTIONS if lo <= a < hi)


# --------------------------------------------------------------------------- table


@dataclass(frozen=True)
class ComfortRow:
    """One row of a :class:`ComfortTable`.

    ``quantity`` is ``"axis"`` (one weighted axis), ``"a_v"`` (total value of a position),
    ``"overall a_v"`` (all positions) or ``"MSDV"``. Values in m/s2 (``vdv`` m/s^1.75,
    ``msdv`` m/s^1.5); NaN where not applicable. ``k`` is 1 or m/rad.
    """

    position: str
    axis: str
    quantity: str
    signal: str
    weighting: str
    k: float
    a_w: float
    k_a_w: float
    mtvv: float
    vdv: float
    crest_factor: float
    crest_flag: bool
    msdv: float
    comfort: str
    note: str


@dataclass(frozen=True)
class ComfortTable:
    """ISO 2631-1 evaluation of one record: a tuple of :class:`ComfortRow`.

    ``purpose`` is ``"comfort"`` or ``"health"``; ``duration_s`` the evaluated length.
    """

    rows: tuple[ComfortRow, ...]
    purpose: str
    fs: float
    duration_s: float

    def as_dicts(self) -> list[dict[str, Any]]:
        """The rows as a list of plain dicts (field name -> value)."""
        return [{f.name: getattr(r, f.name) for f in fields(ComfortRow)} for r in self.rows]

    def to_csv(self, path: str | None = None) -> str:
        """CSV text (header = :class:`ComfortRow` field names); also written to ``path``."""
        buf = io.StringIO()
        names = [f.name for f in fields(ComfortRow)]
        wr = csv.writer(buf, lineterminator="\n")
        wr.writerow(names)
        for d in self.as_dicts():
            wr.writerow([_fmt(d[n], csv_mode=True) for n in names])
        text = buf.getvalue()
        if path is not None:
            with open(path, "w", encoding="utf-8", newline="") as fh:
                fh.write(text)
        return text

    def to_markdown(self) -> str:
        """A Markdown table of the main columns (values rounded to 3 significant digits)."""
        cols = ("position", "axis", "quantity", "signal", "weighting", "k", "a_w", "k_a_w",
                "mtvv", "vdv", "crest_factor", "msdv", "comfort", "note")
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        for d in self.as_dicts():
            lines.append("| " + " | ".join(_fmt(d[c]) for c in cols) + " |")
        return "\n".join(lines) + "\n"


def _fmt(v: Any, csv_mode: bool = False) -> str:
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "" if not csv_mode else "nan"
        return repr(v) if csv_mode else f"{v:.3g}"
    return str(v)


_AXIS_SUFFIX = MappingProxyType({"x": "a_x", "y": "a_y", "z": "a_z",
                                 "rx": "alpha_x", "ry": "alpha_y", "rz": "alpha_z"})


def _get(result: Any, key: str) -> np.ndarray:
    try:
        return np.asarray(result[key], dtype=float)
    except (KeyError, IndexError, TypeError):
        if key == "time" and hasattr(result, "time"):
            return np.asarray(result.time, dtype=float)
        raise ValueError(f"result has no signal {key!r}") from None


def comfort_table(result: Any, fs: float | None = None, *, purpose: str = "comfort",
                  seat: str | None = "seat", seat_rotation: str | None = "seat",
                  backrest: str | Sequence[str] | None = None,
                  feet: str | Sequence[str] | None = None,
                  extra: Mapping[str, Sequence[str]] | None = None,
                  skip_s: float = 0.0) -> ComfortTable:
    """ISO 2631-1 evaluation of a simulation result or a measurement.

    Each position is given either as a name prefix (``"seat"`` -> ``seat.a_x``,
    ``seat.a_y``, ``seat.a_z``; rotation -> ``seat.alpha_x/y/z``) or as three explicit
    signal names (x, y, z). Missing signals of a prefix are skipped; explicit names must
    exist. Each axis is weighted and scaled as in :data:`MULTIPLYING_FACTORS`; per position
    a total value a_v, over all positions the overall a_v (ISO 2631-1 8.2.3), and MSDV_z of
    the seat (``Wf``) are added, with the Annex C comfort labels.

    Parameters
    ----------
    result : mapping or object with ``__getitem__``
        Signals by name (contract names, m/s2 and rad/s2) and ``"time"`` (s), uniformly
        sampled; ``result.time`` is used if there is no ``"time"`` key.
    fs : float, optional
        Sampling rate (Hz); default from ``time``.
    purpose : str
        ``"comfort"`` (all positions) or ``"health"`` (seat surface only, k = 1.4, 1.4, 1).
    seat, seat_rotation : str or None
        Prefix of the seat surface signals (default ``"seat"``: the contract's seat-base
        inputs, equal to the seat surface for a rigid seat). None to leave out.
    backrest, feet : str or sequence of 3 str, optional
        Prefix or (x, y, z) names of backrest and floor accelerations.
    extra : mapping label -> (x, y, z) names, optional
        Other points (e.g. ``{"head": ("head.a_x", "head.a_y", "head.a_z")}``), weighted
        Wd, Wd, Wk with k = 1 for information; not part of any total (the standard has no
        factors for them).
    skip_s : float
        Seconds discarded at the start after weighting (filter start-up).

    Returns
    -------
    ComfortTable
        With ``to_markdown()`` and ``to_csv(path=None)``.

    Raises
    ------
    ValueError
        Unknown purpose, missing time or signals, non-uniform time, mismatched lengths,
        NaN, record shorter than 1 s after ``skip_s``.
    """
    if purpose not in ("comfort", "health"):
        raise ValueError(f"unknown purpose {purpose!r}; allowed: 'comfort', 'health'")
    t = None
    try:
        t = _get(result, "time")
    except ValueError:
        if fs is None:
            raise ValueError("result has no 'time' and fs was not given") from None
    if fs is None:
        if t is None or t.ndim != 1 or t.size < 2:
            raise ValueError("time must be 1-D with at least 2 samples to infer fs")
        dt = np.diff(t)
        if not (np.all(np.isfinite(dt)) and np.all(dt > 0)
                and np.allclose(dt, dt.mean(), rtol=1e-6, atol=0.0)):
            raise ValueError("time is not uniformly sampled; pass fs or resample")
        fs = 1.0 / float(dt.mean())
    fs = _check_fs(fs)
    n_skip = int(round(skip_s * fs))

    positions: list[tuple[str, list[tuple[str, str, str, float, bool]], bool]] = []

    def names_for(spec: str | Sequence[str], axes: tuple[str, ...]) -> list[tuple[str, bool]]:
        if isinstance(spec, str):
            return [(f"{spec}.{_AXIS_SUFFIX[ax]}", False) for ax in axes]
        spec = list(spec)
        if len(spec) != 3:
            raise ValueError(f"expected 3 signal names (x, y, z), got {spec!r}")
        return [(nm, True) for nm in spec]

    def add(position: str, key: tuple[str, str] | None, spec: Any, in_total: bool,
            default_axes: tuple[str, ...] = ("x", "y", "z")) -> None:
        if spec is None:
            return
        if key is not None:
            table = MULTIPLYING_FACTORS[key]
        else:
            table = (("x", "Wd", 1.0), ("y", "Wd", 1.0), ("z", "Wk", 1.0))
        axes = tuple(ax for ax, _, _ in table) if key is not None else default_axes
        entries = []
        for (ax, wname, k), (sig, required) in zip(table, names_for(spec, axes)):
            entries.append((ax, sig, wname, k, required))
        positions.append((position, entries, in_total))

    if purpose == "health":
        add("seat", ("health", "seat"), seat, True)
    else:
        add("seat", ("comfort", "seat"), seat, True)
        add("seat_rotation", ("comfort", "seat_rotation"), seat_rotation, True)
        add("backrest", ("comfort", "backrest"), backrest, True)
        add("feet", ("comfort", "feet"), feet, True)
    for label, spec in (extra or {}).items():
        add(str(label), None, spec, False)

    n_ref = None if t is None else t.size
    rows: list[ComfortRow] = []
    totals: list[float] = []
    nan = math.nan
    seat_z_signal = None
    for position, entries, in_total in positions:
        kaw_list = []
        for ax, sig, wname, k, required in entries:
            try:
                x = _get(result, sig)
            except ValueError:
                if required:
                    raise
                continue
            if x.ndim != 1:
                raise ValueError(f"signal {sig!r} must be 1-D, got shape {x.shape}")
            if n_ref is None:
                n_ref = x.size
            if x.size != n_ref:
                raise ValueError(f"signal {sig!r} has {x.size} samples, time has {n_ref}")
            x = _check_signal(x, sig)
            aw = weight(x, fs, wname)[n_skip:]
            if aw.size < fs:
                raise ValueError(f"record too short: {aw.size / fs:.3g} s after skip_s, "
                                 "need >= 1 s")
            a_w = weighted_rms(aw)
            if a_w > 0:
                cf, flag, msg = crest_factor_check(aw)
            else:
                cf, flag, msg = nan, False, "zero signal"
            m_val, v_val = mtvv(aw, fs), vdv(aw, fs)
            notes = [msg] if flag else []
            t_eval = aw.size / fs
            if a_w > 0 and (m_val / a_w > MTVV_RATIO_LIMIT
                            or v_val / (a_w * t_eval ** 0.25) > VDV_RATIO_LIMIT):
                notes.append("MTVV/a_w > 1.5 or VDV/(a_w T^0.25) > 1.75: report MTVV/VDV "
                             "(ISO 2631-1 6.3.3)")
            rows.append(ComfortRow(position, ax, "axis", sig, wname, k, a_w, k * a_w,
                                   m_val, v_val, cf, flag, nan,
                                   "; ".join(comfort_reaction(k * a_w)) if in_total else "",
                                   "; ".join(notes)))
            kaw_list.append(k * a_w)
            if position == "seat" and ax == "z":
                seat_z_signal = (sig, x)
        if kaw_list:
            av = float(math.sqrt(sum(v * v for v in kaw_list)))
            note = "" if in_total else "informative: no ISO 2631-1 factors for this point"
            rows.append(ComfortRow(position, "", "a_v", "", "", nan, nan, av, nan, nan, nan,
                                   False, nan, "; ".join(comfort_reaction(av)), note))
            if in_total:
                totals.append(av)
    if totals and purpose == "comfort":
        overall = float(math.sqrt(sum(v * v for v in totals)))
        rows.append(ComfortRow("all", "", "overall a_v", "", "", nan, nan, overall, nan, nan,
                               nan, False, nan, "; ".join(comfort_reaction(overall)),
                               "ISO 2631-1 8.2.3: root-sum-of-squares of position totals"))
    if seat_z_signal is not None:
        sig, x = seat_z_signal
        awf = weight(x, fs, "Wf")[n_skip:]
        rows.append(ComfortRow("seat", "z", "MSDV", sig, "Wf", 1.0, weighted_rms(awf), nan, nan,
                               nan, nan, False, msdv(awf, fs), "",
                               "ISO 2631-1 9.2.2; Wf needs tens of seconds to settle"))
    if not rows:
        raise ValueError("no signals found in result for the requested positions")
    duration = (n_ref - n_skip) / fs if n_ref is not None else nan
    return ComfortTable(tuple(rows), purpose, fs, float(duration))
