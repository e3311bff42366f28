"""ISO 8608 random road profiles for a two-track (left/right) vehicle.

The vertical road displacement of each wheel track is a stationary Gaussian
random process along the travelled distance with the one-sided displacement
power spectral density of ISO 8608 (waviness w = 2)::

    Gd(n) = Gd(n0) * (n / n0) ** -2,    n0 = 0.1 cycle/m

``Gd(n0)`` (m3, i.e. m2 / (cycle/m)) is the geometric mean of the road class A..H.

Profile synthesis (all deterministic from ``seed``):

* A periodic profile of ``n_samples`` points spaced ``dx_m`` apart is made by
  inverse FFT from spectral lines with the exact amplitude
  ``sqrt(2 Gd(n_k) dn)`` and uniformly random phase, for ``n_min <= n_k <= n_max``
  (default band 0.011-2.83 cycle/m, wavelengths 91 m down to 0.35 m: the band
  ISO 8608 classifies; zero outside). Default: 2**17 points at 0.025 m, a
  3276.8 m period, i.e. 164 s at 20 m/s before the profile repeats (it repeats
  without a jump).
* Left/right correlation: the right track's spectral line is
  ``gamma(n) X_L + sqrt(1 - gamma(n)**2) X_W`` with ``X_W`` an independent line of
  the same amplitude, so both tracks have the PSD ``Gd(n)`` and the coherence
  (magnitude) between them is ``gamma(n) = exp(-coherence_decay * n * track_m)``.
  This exponential coherence is a modelling choice of this project (not part of
  ISO 8608): tracks are fully correlated for wavelengths much longer than the
  track width and nearly independent for wavelengths about the track width
  (``gamma = exp(-2) = 0.14`` there with the default ``coherence_decay = 2``).
* Start-up: the profile is multiplied by a taper that is 0 for the first
  ``lead_in_m`` metres (and at negative distances), rises as a raised cosine over
  ``ramp_m`` metres and is 1 after that. The front axle starts at distance
  ``lead_in_m``, the rear axle one wheelbase behind it, so the vehicle starts on
  a flat road, in static equilibrium, and the road comes in smoothly.
* Front and rear wheels run on the same tracks: the rear wheel sees the front
  wheel's profile delayed by ``wheelbase / speed``.

References
----------
ISO 8608:2016, Mechanical vibration - Road surface profiles - Reporting of
measured data, clause 5 / annex (classification, Gd(n0) geometric means).
Values here: /work/shared/reference/iso8608_road_classes.csv (status CONFIRMED).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

N0_CYCLE_PER_M = 0.1
"""Reference spatial frequency n0 of ISO 8608 (cycle/m)."""

ROAD_CLASSES: tuple[str, ...] = ("A", "B", "C", "D", "E", "F", "G", "H")
"""ISO 8608 road classes; enumeration value = index + 1."""

#: Geometric mean of Gd(n0) for each class (m3). Source: ISO 8608:2016 class table
#: via shared/reference/iso8608_road_classes.csv, status CONFIRMED (A..H); the
#: class upper limit is twice, the lower limit half of these values.
GD_N0_M3: dict[str, float] = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}


def road_class_name(road_class: str | int) -> str:
    """Return the class letter for a letter or an enumeration value 1..8."""
    if isinstance(road_class, str):
        if road_class.upper() not in ROAD_CLASSES:
            raise ValueError(f"unknown road class {road_class!r}; allowed: "
                             f"{', '.join(ROAD_CLASSES)}")
        return road_class.upper()
    if int(road_class) != road_class or not 1 <= int(road_class) <= len(ROAD_CLASSES):
        raise ValueError(f"invalid road class value {road_class!r}; allowed 1..8 (A..H)")
    return ROAD_CLASSES[int(road_class) - 1]


def displacement_psd(n: np.ndarray | float, road_class: str | int) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n)`` in m3 (m2 per cycle/m).

    Parameters
    ----------
    n : array_like
        Spatial frequency (cycle/m), > 0.
    road_class : str or int
        'A'..'H' or 1..8.

    Examples
    --------
    >>> float(displacement_psd(0.1, "C"))
    0.000256
    """
    n = np.asarray(n, dtype=float)
    if np.any(n <= 0):
        raise ValueError("spatial frequency n must be > 0 (cycle/m)")
    return GD_N0_M3[road_class_name(road_class)] * (n / N0_CYCLE_PER_M) ** -2


@dataclass(frozen=True)
class RoadParams:
    """Parameters of a synthetic two-track ISO 8608 road (units in names)."""

    road_class: str = "C"
    seed: int = 0
    n_min_cycle_per_m: float = 0.011
    n_max_cycle_per_m: float = 2.83
    dx_m: float = 0.025
    n_samples: int = 2 ** 17
    track_m: float = 1.54
    coherence_decay: float = 2.0
    lead_in_m: float = 0.0
    ramp_m: float = 10.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "road_class", road_class_name(self.road_class))
        if not 0 < self.n_min_cycle_per_m < self.n_max_cycle_per_m:
            raise ValueError("need 0 < n_min_cycle_per_m < n_max_cycle_per_m")
        if self.dx_m <= 0 or self.n_max_cycle_per_m > 0.5 / self.dx_m:
            raise ValueError("dx_m must be > 0 and resolve n_max (n_max <= 1 / (2 dx))")
        if self.n_samples < 16 or self.n_samples % 2:
            raise ValueError("n_samples must be an even number >= 16")
        if self.n_min_cycle_per_m < 1.0 / (self.n_samples * self.dx_m):
            raise ValueError("profile period n_samples*dx_m too short for n_min_cycle_per_m")
        if self.track_m < 0 or self.coherence_decay < 0:
            raise ValueError("track_m and coherence_decay must be >= 0")
        if self.lead_in_m < 0 or self.ramp_m < 0:
            raise ValueError("lead_in_m and ramp_m must be >= 0")
        if int(self.seed) != self.seed or self.seed < 0:
            raise ValueError("seed must be a non-negative integer")


class RoadProfile:
    """A synthesised two-track road; evaluate heights at any travelled distance.

    Attributes
    ----------
    x : ndarray
        Sample positions of one period (m), spacing ``params.dx_m``.
    left, right : ndarray
        Untapered periodic heights of the left/right track at ``x`` (m).
    """

    def __init__(self, params: RoadParams) -> None:
        self.params = params
        p = params
        n_lines = p.n_samples // 2 + 1
        dn = 1.0 / (p.n_samples * p.dx_m)
        n = np.arange(n_lines) * dn
        band = (n >= p.n_min_cycle_per_m) & (n <= p.n_max_cycle_per_m)
        amp = np.zeros(n_lines)
        amp[band] = np.sqrt(2.0 * displacement_psd(n[band], p.road_class) * dn)
        rng = np.random.default_rng(int(p.seed))
        phase_l = rng.uniform(0.0, 2.0 * np.pi, n_lines)
        phase_w = rng.uniform(0.0, 2.0 * np.pi, n_lines)
        x_l = amp * np.exp(1j * phase_l)
        x_w = amp * np.exp(1j * phase_w)
        gamma = np.exp(-p.coherence_decay * n * p.track_m)
        x_r = gamma * x_l + np.sqrt(1.0 - gamma ** 2) * x_w
        scale = p.n_samples / 2.0
        self.x = np.arange(p.n_samples) * p.dx_m
        self.left = np.fft.irfft(x_l * scale, n=p.n_samples)
        self.right = np.fft.irfft(x_r * scale, n=p.n_samples)
        self.period_m = p.n_samples * p.dx_m
        self.coherence = gamma
        self.n = n
        # one period closed by its first sample, for fast periodic interpolation
        self._xc = np.append(self.x, self.period_m)
        self._lc = np.append(self.left, self.left[0])
        self._rc = np.append(self.right, self.right[0])

    def taper(self, s: np.ndarray) -> np.ndarray:
        """Start-up taper (1) at distance ``s`` (m): 0, raised-cosine ramp, 1."""
        p = self.params
        s = np.asarray(s, dtype=float)
        if p.ramp_m == 0:
            return (s >= p.lead_in_m).astype(float)
        u = np.clip((s - p.lead_in_m) / p.ramp_m, 0.0, 1.0)
        return 0.5 - 0.5 * np.cos(np.pi * u)

    def heights(self, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Tapered left and right track heights (m) at distance ``s`` (m), linear interpolation."""
        s = np.asarray(s, dtype=float)
        w = self.taper(s)
        sm = np.mod(s, self.period_m)
        left = np.interp(sm, self._xc, self._lc) * w
        right = np.interp(sm, self._xc, self._rc) * w
        return left, right

    def wheel_heights(self, t: np.ndarray | float, speed_m_s: float,
                      wheelbase_m: float) -> np.ndarray:
        """Road heights under the four wheels at time ``t`` (s), shape (..., 4).

        Columns: front-left, front-right, rear-left, rear-right. The front axle is at
        distance ``lead_in_m + speed*t``; the rear axle ``wheelbase_m`` behind it.
        """
        t = np.asarray(t, dtype=float)
        s_front = self.params.lead_in_m + speed_m_s * t
        left, right = self.heights(np.stack([s_front, s_front - wheelbase_m], axis=-1))
        return np.stack([left[..., 0], right[..., 0], left[..., 1], right[..., 1]], axis=-1)


def make_road(params: RoadParams | None = None) -> RoadProfile:
    """Synthesise the road described by ``params`` (defaults: class C, seed 0)."""
    return RoadProfile(params if params is not None else RoadParams())
