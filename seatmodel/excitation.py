"""Seat-base excitation signals: wide-band random, sine sweep, sine, and lab-input arrays.

Accelerations in m/s2 (rad/s2 for rotational axes), time in s, frequencies in Hz. The
signals start at t = 0 and are sampled at ``fs``; the number of samples is always
``round(duration * fs)``. ``taper_s`` applies a raised-cosine fade-in and fade-out of that
length (s), so a simulation starting from rest sees a smooth onset.

Only numpy and scipy are used.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import signal

__all__ = ["AXES", "time_vector", "random_noise", "sine_sweep", "sine", "lab_input"]

#: Column order of :func:`lab_input` (and of ``seatmodel.simulate``'s ``seat_acc``):
#: a_x, a_y, a_z, alpha_x, alpha_y, alpha_z.
AXES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")


def _n_samples(duration: float, fs: float) -> int:
    for label, v in (("duration", duration), ("fs", fs)):
        try:
            ok = math.isfinite(float(v)) and float(v) > 0
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{label} must be a positive finite number, got {v!r}")
    n = int(round(duration * fs))
    if n < 2:
        raise ValueError(f"duration * fs = {duration * fs:g} gives fewer than 2 samples")
    return n


def _taper(n: int, fs: float, taper_s: float) -> np.ndarray:
    if not (math.isfinite(taper_s) and taper_s >= 0):
        raise ValueError(f"taper_s must be >= 0 (s), got {taper_s}")
    w = np.ones(n)
    m = int(round(taper_s * fs))
    if m == 0:
        return w
    if 2 * m > n:
        raise ValueError(f"taper_s = {taper_s} s is longer than half the signal ({n / fs / 2:g} s)")
    ramp = 0.5 * (1.0 - np.cos(np.pi * np.arange(m) / m))
    w[:m] = ramp
    w[n - m:] = ramp[::-1]
    return w


def time_vector(n: int, fs: float) -> np.ndarray:
    """Sample times ``arange(n) / fs`` in s.

    Raises
    ------
    ValueError
        n negative or not an integer, fs not positive.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive finite sampling rate (Hz), got {fs}")
    return np.arange(int(n)) / float(fs)


def random_noise(duration: float, fs: float, band: tuple[float, float] = (0.1, 12.0),
                 rms: float = 0.3, seed: int | np.random.Generator | None = 0,
                 taper_s: float = 0.0) -> np.ndarray:
    """Wide-band random acceleration with a flat spectrum in ``band`` (the reference test signal).

    A random-phase multisine: every FFT bin of the record (spacing 1/duration Hz) with
    ``band[0] <= f <= band[1]`` gets amplitude 1 and a uniformly random phase, all other bins
    (DC included) are zero; the inverse FFT is scaled to exactly ``rms``. Its periodogram is
    therefore exactly flat in the band and zero outside, its mean is zero, and its amplitude
    distribution is close to Gaussian. With ``taper_s > 0`` a raised-cosine fade-in/out of
    ``taper_s`` seconds is applied, then the mean is removed and the rms restored (the
    taper leaks a little power outside the band).

    Parameters
    ----------
    duration : float
        Length in s.
    fs : float
        Sampling rate in Hz.
    band : (float, float)
        Lower and upper band edge in Hz, 0 < low < high <= fs/2.
    rms : float
        r.m.s. value in m/s2 (>= 0).
    seed : int, numpy Generator or None
        Random phases; equal seeds give equal signals.
    taper_s : float
        Fade-in/out length in s (default 0: the contract's plain signal).

    Returns
    -------
    ndarray, shape (round(duration * fs),)
        Acceleration in m/s2.

    Raises
    ------
    ValueError
        Bad duration/fs/band/rms/taper_s, or no FFT bin inside the band (record too short).

    Examples
    --------
    >>> a = random_noise(60.0, 100.0)
    >>> a.shape, round(float(a.std()), 6)
    ((6000,), 0.3)
    """
    n = _n_samples(duration, fs)
    try:
        lo, hi = (float(band[0]), float(band[1]))
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"band must be a pair (low, high) in Hz, got {band!r}") from None
    if not (0 < lo < hi <= fs / 2):
        raise ValueError(f"band must satisfy 0 < low < high <= fs/2 = {fs / 2:g} Hz, got {band!r}")
    if not (math.isfinite(rms) and rms >= 0):
        raise ValueError(f"rms must be a finite value >= 0 (m/s2), got {rms}")
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    inband = (f >= lo) & (f <= hi)
    if not np.any(inband):
        raise ValueError(f"no frequency bin inside band {band!r} Hz: record of {n / fs:g} s is "
                         f"too short (bin spacing {fs / n:g} Hz)")
    spec = np.zeros(f.size, dtype=complex)
    spec[inband] = np.exp(2j * np.pi * rng.random(int(inband.sum())))
    x = np.fft.irfft(spec, n=n)
    x *= _taper(n, fs, taper_s)
    x -= x.mean()
    std = x.std()
    if std == 0:
        raise ValueError("band contains only the Nyquist bin with zero amplitude; widen band")
    return x * (rms / std)


def sine_sweep(duration: float, fs: float, f0: float, f1: float, amplitude: float,
               method: str = "logarithmic", taper_s: float = 0.0) -> np.ndarray:
    """Sine sweep ``amplitude * cos(phase(t))`` from ``f0`` to ``f1`` Hz over ``duration`` s.

    Thin wrapper on ``scipy.signal.chirp`` (``method`` as there: ``"logarithmic"``,
    ``"linear"``, ``"quadratic"``, ``"hyperbolic"``), with an optional fade-in/out.

    Returns
    -------
    ndarray, shape (round(duration * fs),)
        Acceleration in m/s2 (or rad/s2).

    Raises
    ------
    ValueError
        Bad duration/fs/taper_s, f0 or f1 not in (0, fs/2], unknown method.
    """
    n = _n_samples(duration, fs)
    for label, v in (("f0", f0), ("f1", f1)):
        if not (math.isfinite(v) and 0 < v <= fs / 2):
            raise ValueError(f"{label} must be in (0, fs/2 = {fs / 2:g}] Hz, got {v}")
    allowed = ("logarithmic", "linear", "quadratic", "hyperbolic")
    if method not in allowed:
        raise ValueError(f"unknown method {method!r}; allowed: {', '.join(allowed)}")
    t = time_vector(n, fs)
    x = amplitude * signal.chirp(t, f0=f0, t1=duration, f1=f1, method=method, phi=-90.0)
    return x * _taper(n, fs, taper_s)


def sine(duration: float, fs: float, freq: float, amplitude: float, phase: float = 0.0,
         taper_s: float = 0.0) -> np.ndarray:
    """Sine ``amplitude * sin(2 pi freq t + phase)``; freq in Hz, phase in rad.

    Returns
    -------
    ndarray, shape (round(duration * fs),)
        Acceleration in m/s2 (or rad/s2).

    Raises
    ------
    ValueError
        Bad duration/fs/taper_s, freq not in [0, fs/2).
    """
    n = _n_samples(duration, fs)
    if not (math.isfinite(freq) and 0 <= freq < fs / 2):
        raise ValueError(f"freq must be in [0, fs/2 = {fs / 2:g}) Hz, got {freq}")
    t = time_vector(n, fs)
    return amplitude * np.sin(2 * np.pi * freq * t + phase) * _taper(n, fs, taper_s)


def lab_input(sig: Any, axis: str) -> np.ndarray:
    """Put a 1-D signal into the (N, 6) seat-acceleration array of ``seatmodel.simulate``.

    Columns a_x, a_y, a_z (m/s2), alpha_x, alpha_y, alpha_z (rad/s2); the other five
    columns are zero.

    Parameters
    ----------
    sig : array_like, shape (N,)
        The excitation.
    axis : str
        ``"x"``, ``"y"``, ``"z"``, ``"rx"``, ``"ry"`` or ``"rz"``.

    Returns
    -------
    ndarray, shape (N, 6)

    Raises
    ------
    ValueError
        Unknown axis, signal not 1-D, NaN/inf.

    Examples
    --------
    >>> lab_input([1.0, 2.0], "z")[:, 2].tolist()
    [1.0, 2.0]
    """
    if axis not in AXES:
        raise ValueError(f"unknown axis {axis!r}; allowed: {', '.join(AXES)}")
    s = np.asarray(sig, dtype=float)
    if s.ndim != 1:
        raise ValueError(f"signal must be 1-D, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError("signal contains NaN or inf")
    out = np.zeros((s.size, 6))
    out[:, AXES.index(axis)] = s
    return out
