"""Frequency-response analysis of seat/occupant records: transmissibility and apparent mass.

Thin, pure wrappers on ``scipy.signal.csd`` / ``welch`` / ``coherence`` (H1 estimator,
``H = Pxy / Pxx``) plus helpers for magnitude, unwrapped phase, peaks and one-third-octave
band summaries. They work the same on simulation output and on measured lab data.

Units follow the signals: a transmissibility of m/s2 per m/s2 is dimensionless; a
rotational output per linear input is rad/s2 per m/s2 (or rad per m for displacements):
the estimator is the same, only the units differ. Frequencies in Hz, time in s.

Only numpy and scipy are imported.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import signal

__all__ = [
    "DEFAULT_SEGMENT_S",
    "transmissibility",
    "transmissibility_matrix",
    "apparent_mass",
    "at_frequency",
    "magnitude",
    "phase_deg",
    "peak",
    "third_octave_centres",
    "third_octave_bands",
]

#: Default Welch segment length (s): 0.05 Hz resolution; 9 averages from 60 s at 75 % overlap.
DEFAULT_SEGMENT_S = 20.0

#: Nominal (preferred) one-third-octave centre frequencies of IEC 61260-1 (base 10) for one
#: decade; other decades by multiplying by powers of ten.
_NOMINAL_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def _check_fs(fs: Any) -> float:
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise ValueError(f"fs must be a positive number (Hz), got {fs!r}") from None
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive finite sampling rate (Hz), got {fs}")
    return fs


def _as_signal(v: Any, name: str) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0:
        raise ValueError(f"{name} must be an array of samples, got a scalar")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def _segment(n: int, fs: float, nperseg: int | None) -> int:
    if nperseg is None:
        nper = int(round(DEFAULT_SEGMENT_S * fs))
        if n < 2 * nper:  # fewer than 3 averages with 50 % overlap: use half the record
            nper = n // 2
    else:
        if isinstance(nperseg, bool) or not isinstance(nperseg, (int, np.integer)):
            raise ValueError(f"nperseg must be an integer number of samples, got {nperseg!r}")
        nper = int(nperseg)
        if nper > n:
            raise ValueError(f"record too short: {n} samples < nperseg = {nper}")
    if nper < 16:
        raise ValueError(f"record too short: {n} samples give segments of {nper} samples (< 16)")
    return nper


def transmissibility(x: Any, y: Any, fs: float, nperseg: int | None = None, *,
                     noverlap: int | None = None, window: Any = "hann",
                     detrend: Any = "constant", axis: int = -1
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H1 estimate of the frequency response from input ``x`` to output(s) ``y``.

    ``H = Pxy / Pxx`` with ``Pxy`` from ``scipy.signal.csd(x, y)`` and ``Pxx`` from
    ``scipy.signal.welch(x)``; ``coherence`` from ``scipy.signal.coherence``, all with the
    same Welch settings. H1 is unbiased by noise on the output, biased low by noise on the
    input.

    Default segments (``nperseg=None``): 20 s (``round(20 * fs)`` samples), Hann window,
    75 % overlap (``noverlap=None`` means ``3 * nperseg // 4`` here, not scipy's 50 %). For
    the reference experiments (0.1-12 Hz, 60 s records) this gives 0.05 Hz resolution
    (several bins per octave even at 0.1 Hz) and 9 overlapping averages (about 5
    independent ones), enough for a stable coherence. The overlap matters: with a
    random-phase multisine the window's main lobe (+-0.1 Hz) mixes neighbouring lines
    with random phases, and near a resonance this shows up as a random error of H1;
    measured on base-excited 1-DOF / 2-DOF systems with damping ratio 0.25-0.33
    (``tests/test_analysis.py``, 4 seeds) it is at most 1.5 % / 0.8 degree with 75 %
    overlap against 2.0 % / 1.3 degree with 50 %; for damping 0.13 it reaches 3-4 %, so
    lightly damped systems need longer records. Records shorter than 40 s use half the
    record per segment.

    Parameters
    ----------
    x : array_like, shape (N,)
        Input, e.g. seat acceleration (m/s2).
    y : array_like, shape (..., N, ...)
        Output(s) with time along ``axis``: m/s2 (transmissibility m/s2 per m/s2), rad/s2
        (rad/s2 per m/s2), rad or m, N (N per m/s2: see :func:`apparent_mass`).
    fs : float
        Sampling rate in Hz.
    nperseg : int, optional
        Segment length in samples.
    noverlap, window, detrend
        As in ``scipy.signal.welch``, except that ``noverlap`` defaults to ``3 * nperseg // 4``.
    axis : int
        Time axis of ``y``.

    Returns
    -------
    f : ndarray
        Frequencies in Hz.
    H : ndarray of complex
        Frequency response, output units per input unit, shape of ``y`` with the time axis
        replaced by frequency. NaN where the input has no power (``Pxx`` below 1e-12 of
        its maximum, e.g. outside the excited band), as is the coherence there.
    coherence : ndarray
        Magnitude-squared coherence in [0, 1], same shape as ``H``.

    Raises
    ------
    ValueError
        fs not positive, NaN/inf, mismatched lengths, ``x`` not 1-D, record too short
        (fewer than 16 samples per segment or ``nperseg`` > N), or ``x`` without power.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> x = rng.standard_normal(6000)
    >>> f, H, coh = transmissibility(x, 2.0 * x, 100.0)
    >>> bool(np.allclose(H, 2.0)), bool(np.allclose(coh, 1.0))
    (True, True)
    """
    fs = _check_fs(fs)
    xa = _as_signal(x, "x")
    ya = _as_signal(y, "y")
    if xa.ndim != 1:
        raise ValueError(f"x must be 1-D, got shape {xa.shape}")
    if ya.ndim == 0:
        raise ValueError("y must be an array")
    ya = np.moveaxis(ya, axis, -1)
    n = xa.size
    if ya.shape[-1] != n:
        raise ValueError(f"mismatched lengths: x has {n} samples, "
                         f"y has {ya.shape[-1]} along axis {axis}")
    nper = _segment(n, fs, nperseg)
    if noverlap is None:
        noverlap = 3 * nper // 4
    if not np.any(xa != xa[0]):
        raise ValueError("x has no power (constant signal): transmissibility undefined")
    kw = dict(fs=fs, window=window, nperseg=nper, noverlap=noverlap, detrend=detrend)
    f, pxx = signal.welch(xa, **kw)
    _, pxy = signal.csd(xa, ya, **kw)
    _, coh = signal.coherence(xa, ya, **kw)
    if not np.any(pxx > 0):
        raise ValueError("x has no power (constant signal): transmissibility undefined")
    with np.errstate(divide="ignore", invalid="ignore"):
        h = pxy / pxx
    tiny = pxx <= 1e-12 * pxx.max()
    h = np.where(tiny, np.nan, h)
    coh = np.where(tiny, np.nan, coh)
    return f, np.moveaxis(h, -1, axis), np.moveaxis(coh, -1, axis)


def transmissibility_matrix(result_like: Any, inputs: Sequence[str], outputs: Sequence[str],
                            fs: float, nperseg: int | None = None, **kwargs: Any
                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Single-input H1 estimate from every input to every output.

    Each pair is a separate :func:`transmissibility`. This is the right estimate when the
    inputs were applied one at a time or are mutually uncorrelated (e.g. independent
    :func:`seatmodel.excitation.random_noise` seeds); with correlated inputs each pair also
    carries the effect of the others (a multi-input estimate would be needed).

    Parameters
    ----------
    result_like : mapping or object with ``__getitem__``
        Signal name -> 1-D array (e.g. a dict, or a ``seatmodel`` Result).
    inputs, outputs : sequence of str
        Names of input and output signals.
    fs : float
        Sampling rate in Hz.
    nperseg : int, optional
        As in :func:`transmissibility`; further keywords are passed on.

    Returns
    -------
    f : ndarray, shape (n_f,)
    H : ndarray of complex, shape (len(outputs), len(inputs), n_f)
        ``H[i, j]`` is output ``outputs[i]`` per input ``inputs[j]``.
    coherence : ndarray, shape (len(outputs), len(inputs), n_f)

    Raises
    ------
    ValueError
        A name is missing in ``result_like``, empty name lists, or as in
        :func:`transmissibility`.
    """
    if isinstance(inputs, str) or isinstance(outputs, str):
        raise ValueError("inputs and outputs must be sequences of names, not a single string")
    if len(inputs) == 0 or len(outputs) == 0:
        raise ValueError("inputs and outputs must not be empty")

    def get(name: str) -> np.ndarray:
        try:
            return np.asarray(result_like[name], dtype=float)
        except (KeyError, IndexError, TypeError):
            raise ValueError(f"result_like has no signal {name!r}") from None

    ys = [get(o) for o in outputs]
    lengths = {y.shape for y in ys}
    if len(lengths) != 1 or ys[0].ndim != 1:
        raise ValueError(f"outputs must be 1-D of equal length, got shapes {sorted(lengths)}")
    ymat = np.vstack(ys)
    hs, cs = [], []
    f = None
    for name in inputs:
        f, h, c = transmissibility(get(name), ymat, fs, nperseg, **kwargs)
        hs.append(h)
        cs.append(c)
    return f, np.stack(hs, axis=1), np.stack(cs, axis=1)


def apparent_mass(force: Any, acc: Any, fs: float, nperseg: int | None = None,
                  normalise_at: float | None = None, *, sign: float = -1.0,
                  **kwargs: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apparent mass ``M = sign * H1(acc -> force)`` in kg (N per m/s2).

    Sign convention: the contract's ``seat.F_x/F_y/F_z`` are the force the occupant exerts
    **on** the seat (``seat.F_z = -m g`` at rest). A rigid mass m on a seat accelerating
    upward by a presses down harder, so ``dF_z = -m a``: the apparent mass is ``-dF/da``,
    hence the default ``sign=-1``. Use ``sign=+1`` for a force measured as acting on the
    occupant (e.g. a force plate signal defined positive upward on the body). Static
    offsets are removed by the detrending of the Welch estimate.

    Parameters
    ----------
    force : array_like, shape (N,)
        Seat force (N), e.g. ``seat.F_z`` (vertical) or ``seat.F_x`` (fore-aft).
    acc : array_like, shape (N,)
        Seat acceleration in the same axis (m/s2), e.g. ``seat.a_z``.
    fs : float
        Sampling rate in Hz.
    nperseg : int, optional
        As in :func:`transmissibility` (default 20 s segments).
    normalise_at : float, optional
        If given (Hz), divide by ``|M|`` at the nearest frequency bin, giving the
        dimensionless normalised apparent mass (phase kept). Typical: 0.5 Hz, where M is
        close to the supported static mass.
    sign : float
        -1 (default) for the force on the seat, +1 for the force on the body.

    Returns
    -------
    f : ndarray
        Hz.
    M : ndarray of complex
        Apparent mass in kg, or dimensionless when ``normalise_at`` is given.
    coherence : ndarray

    Raises
    ------
    ValueError
        As in :func:`transmissibility`; ``sign`` not +1/-1; ``normalise_at`` outside the
        frequency range or where M is zero.
    """
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    acc_a = _as_signal(acc, "acc")
    force_a = _as_signal(force, "force")
    if acc_a.ndim != 1 or force_a.ndim != 1:
        raise ValueError("force and acc must be 1-D")
    f, h, coh = transmissibility(acc_a, force_a, fs, nperseg, **kwargs)
    m = sign * h
    if normalise_at is not None:
        if not (math.isfinite(normalise_at) and f[1] <= normalise_at <= f[-1]):
            raise ValueError(f"normalise_at = {normalise_at} Hz is outside {f[1]:g}..{f[-1]:g} Hz")
        ref = abs(at_frequency(f, m, normalise_at))
        if not (np.isfinite(ref) and ref > 0):
            raise ValueError(f"apparent mass is zero or undefined at {normalise_at} Hz")
        m = m / ref
    return f, m, coh


def at_frequency(f: Any, H: Any, freq: float, axis: int = -1) -> Any:
    """``H`` at the frequency bin nearest ``freq`` (Hz): the rule :func:`apparent_mass`
    normalises with, e.g. the apparent mass at 0.5 Hz in kg, ``abs(at_frequency(f, M, 0.5))``.

    ``f`` (Hz) is the frequency axis of ``H`` along ``axis``; returns a scalar for 1-D ``H``,
    else the slice at that bin. Raises ``ValueError`` if ``freq`` is not finite or lies
    outside ``f[0] .. f[-1]``.
    """
    f = np.asarray(f, dtype=float)
    H = np.asarray(H)
    if f.ndim != 1 or f.size == 0 or H.shape[axis] != f.size:
        raise ValueError(f"f must be 1-D and match H along axis {axis}: f {f.shape}, H {H.shape}")
    if not (math.isfinite(freq) and f[0] <= freq <= f[-1]):
        raise ValueError(f"frequency {freq} Hz is outside {f[0]:g}..{f[-1]:g} Hz")
    return np.take(H, int(np.argmin(np.abs(f - freq))), axis=axis)


def magnitude(H: Any) -> np.ndarray:
    """|H| (units of H)."""
    return np.abs(np.asarray(H))


def phase_deg(H: Any, unwrap: bool = True, axis: int = -1) -> np.ndarray:
    """Phase of H in degrees, unwrapped along the frequency ``axis`` by default.

    NaN bins (no input power) are kept NaN and skipped by the unwrapping.
    """
    h = np.asarray(H, dtype=complex)
    ph = np.angle(h)
    if not unwrap:
        return np.degrees(ph)
    ph = np.moveaxis(ph, axis, -1)
    out = np.full(ph.shape, np.nan)
    flat_in = ph.reshape(-1, ph.shape[-1])
    flat_out = out.reshape(-1, ph.shape[-1])
    for i, row in enumerate(flat_in):
        ok = np.isfinite(row)
        flat_out[i, ok] = np.unwrap(row[ok])
    return np.degrees(np.moveaxis(out, -1, axis))


def _band_mask(f: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    lo, hi = band
    if not (lo < hi):
        raise ValueError(f"band must be (low, high) with low < high, got {band!r}")
    return (f >= lo) & (f <= hi)


def peak(f: Any, H: Any, band: tuple[float, float] = (0.5, 12.0)) -> tuple[float, float]:
    """Frequency (Hz) and gain of the largest |H| inside ``band`` (grid maximum, no interpolation).

    Raises
    ------
    ValueError
        Shapes differ, ``H`` not 1-D, or no finite bin in the band.
    """
    fa = np.asarray(f, dtype=float)
    mag = np.abs(np.asarray(H))
    if fa.ndim != 1 or mag.shape != fa.shape:
        raise ValueError(f"f and H must be 1-D of equal length, got {fa.shape} and {mag.shape}")
    m = _band_mask(fa, band) & np.isfinite(mag)
    if not np.any(m):
        raise ValueError(f"no finite frequency bin inside band {band!r} Hz")
    i = np.flatnonzero(m)[np.argmax(mag[m])]
    return float(fa[i]), float(mag[i])


def third_octave_centres(f_lo: float, f_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """One-third-octave bands of IEC 61260-1 (base 10) whose centres lie in [f_lo, f_hi].

    Returns
    -------
    nominal : ndarray
        Preferred (nominal) centre frequencies in Hz (0.1, 0.125, 0.16, ... 1, 1.25, ...).
    exact : ndarray
        Exact centres ``1000 * 10**(n/10)`` Hz; band edges are ``exact * 10**(+-1/20)``.
    """
    if not (0 < f_lo <= f_hi and math.isfinite(f_hi)):
        raise ValueError(f"need 0 < f_lo <= f_hi, got {f_lo}, {f_hi}")
    n_lo = math.floor(10 * math.log10(f_lo / 1000.0)) - 1
    n_hi = math.ceil(10 * math.log10(f_hi / 1000.0)) + 1
    ns = np.arange(n_lo, n_hi + 1)
    exact = 1000.0 * 10.0 ** (ns / 10.0)
    nominal = np.array([_NOMINAL_DECADE[int(n % 10)] * 10.0 ** (3 + (n - n % 10) // 10)
                        for n in ns])
    keep = (nominal >= f_lo * (1 - 1e-9)) & (nominal <= f_hi * (1 + 1e-9))
    return nominal[keep], exact[keep]


def third_octave_bands(f: Any, H: Any, f_lo: float, f_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean |H| in each one-third-octave band (IEC 61260-1 base 10) from f_lo to f_hi.

    A bin belongs to the band ``[fm 10^(-1/20), fm 10^(1/20))`` of its exact centre fm.
    Bands without any finite bin give NaN (resolution too coarse at low frequency).

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Hz.
    H : array_like, shape (..., n_f)
        Frequency response (frequency last).
    f_lo, f_hi : float
        Range of nominal centre frequencies in Hz.

    Returns
    -------
    centres : ndarray
        Nominal centre frequencies (Hz).
    gain : ndarray, shape (..., n_bands)
        Mean |H| per band (units of H).
    """
    fa = np.asarray(f, dtype=float)
    mag = np.abs(np.asarray(H))
    if fa.ndim != 1 or mag.shape[-1] != fa.size:
        raise ValueError(f"f must be 1-D and match the last axis of H, got {fa.shape}, {mag.shape}")
    nominal, exact = third_octave_centres(f_lo, f_hi)
    out = np.full(mag.shape[:-1] + (nominal.size,), np.nan)
    for i, fm in enumerate(exact):
        sel = (fa >= fm * 10 ** (-0.05)) & (fa < fm * 10 ** 0.05)
        if np.any(sel):
            with np.errstate(invalid="ignore"):
                vals = mag[..., sel]
                cnt = np.sum(np.isfinite(vals), axis=-1)
                tot = np.nansum(vals, axis=-1)
                out[..., i] = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
    return nominal, out
