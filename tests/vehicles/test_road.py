"""ISO 8608 road: PSD, class scaling, left/right coherence, front/rear delay, determinism."""

import numpy as np
import pytest
from scipy import signal

from seatmodel.vehicles.road import (GD_N0_M3, RoadParams, RoadProfile, displacement_psd,
                                     road_class_name)


@pytest.fixture(scope="module")
def road() -> RoadProfile:
    return RoadProfile(RoadParams(road_class="C", seed=7))


def test_class_values_and_psd_formula():
    assert displacement_psd(0.1, "C") == pytest.approx(256e-6)
    assert displacement_psd(0.2, 3) == pytest.approx(64e-6)  # n^-2
    # each class is 4x the previous one (ISO 8608 table, geometric means)
    vals = [GD_N0_M3[c] for c in "ABCDEFGH"]
    assert np.allclose(np.diff(np.log(vals)) / np.log(4), 1.0)
    with pytest.raises(ValueError, match="allowed: A, B"):
        road_class_name("Z")
    with pytest.raises(ValueError):
        displacement_psd(0.0, "A")


@pytest.mark.parametrize("side", ["left", "right"])
def test_welch_psd_matches_iso8608(road, side):
    # One profile period (3277 m) at 40 samples/m; 8192-point segments -> ~63 averages
    # (50 % overlap). A Welch bin with ~60 averages scatters by about +-25 % (chi-square,
    # 95 %); requiring each bin within a factor 1.6 and the band mean of log(ratio)
    # within 5 % leaves margin without hiding a wrong amplitude (a factor 2 error in
    # Gd, i.e. one half class, fails both).
    x = getattr(road, side)
    f, p = signal.welch(x, fs=1.0 / road.params.dx_m, nperseg=8192)
    band = (f >= 0.05) & (f <= 2.5)
    ratio = p[band] / displacement_psd(f[band], "C")
    assert np.all((ratio > 1 / 1.6) & (ratio < 1.6)), (ratio.min(), ratio.max())
    assert abs(np.mean(np.log(ratio))) < 0.05
    # outside the band there is (almost) nothing
    hi = f > 3.5
    assert np.all(p[hi] < 0.01 * displacement_psd(f[hi], "C"))


def test_class_scaling_rms():
    rms = {c: np.std(RoadProfile(RoadParams(road_class=c, seed=1)).left) for c in "CD"}
    assert rms["D"] / rms["C"] == pytest.approx(2.0, rel=1e-9)  # Gd x4 -> rms x2, same seed


def test_left_right_coherence(road):
    f, coh = signal.coherence(road.left, road.right, fs=1.0 / road.params.dx_m, nperseg=8192)
    expected = np.exp(-road.params.coherence_decay * f * road.params.track_m) ** 2
    for n in (0.05, 0.1, 0.2, 0.4):
        k = np.argmin(abs(f - n))
        sl = slice(k - 3, k + 4)  # average 7 bins: coherence estimate scatters per bin
        assert np.mean(coh[sl]) == pytest.approx(np.mean(expected[sl]), abs=0.12), n


def test_rear_equals_front_delayed(road):
    v, wb = 20.0, 2.7
    t = np.arange(0.0, 20.0, 0.001)
    h = road.wheel_heights(t, v, wb)
    delay = wb / v
    late = t >= delay
    front_delayed = road.wheel_heights(t[late] - delay, v, wb)
    assert np.allclose(h[late, 2], front_delayed[:, 0], atol=1e-12, rtol=0)
    assert np.allclose(h[late, 3], front_delayed[:, 1], atol=1e-12, rtol=0)
    assert np.all(h[~late, 2:] == 0.0)  # rear still on the flat lead-in
    assert np.std(h[:, 0]) > 1e-3


def test_starts_flat_and_deterministic():
    a = RoadProfile(RoadParams(seed=3))
    b = RoadProfile(RoadParams(seed=3))
    c = RoadProfile(RoadParams(seed=4))
    assert np.array_equal(a.left, b.left)
    assert not np.allclose(a.left, c.left)
    assert np.all(a.wheel_heights(0.0, 20.0, 2.7) == 0.0)
    with pytest.raises(ValueError):
        RoadParams(n_min_cycle_per_m=5.0)
