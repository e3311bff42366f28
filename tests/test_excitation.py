"""Tests of seatmodel.excitation: the reference random signal, sweeps, sines, lab input."""

import numpy as np
import pytest
from scipy import signal

from seatmodel import excitation as ex


def test_random_noise_rms_mean_shape():
    a = ex.random_noise(60.0, 1000.0)
    assert a.shape == (60000,)
    assert abs(a.std() - 0.3) < 1e-12
    assert abs(np.sqrt(np.mean(a**2)) - 0.3) < 1e-12
    assert abs(a.mean()) < 1e-12
    b = ex.random_noise(10.0, 200.0, band=(1.0, 20.0), rms=1.5, seed=3)
    assert b.shape == (2000,) and abs(np.sqrt(np.mean(b**2)) - 1.5) < 1e-12


def test_random_noise_spectrum_flat_in_band_and_empty_outside():
    fs = 100.0
    a = ex.random_noise(60.0, fs)
    # Periodogram of the whole record: exactly flat in the band (random-phase multisine).
    f1, p1 = signal.welch(a, fs=fs, nperseg=a.size, window="boxcar", detrend=False)
    band = (f1 >= 0.1 - 1e-9) & (f1 <= 12.0 + 1e-9)
    assert p1[band].max() / p1[band].min() < 1.0 + 1e-9
    assert p1[~band].sum() / p1.sum() < 1e-20  # nothing outside the band
    # Welch with the analysis settings (20 s Hann segments, 5 averages): the level equals
    # rms^2 / bandwidth and the bin-to-bin scatter is that of 5 averages of a random
    # signal (observed std/mean 0.20..0.23 over seeds 0..5); out-of-band power < 1 %.
    f, p = signal.welch(a, fs=fs, nperseg=2000)
    inner = (f >= 0.3) & (f <= 11.8)  # away from the edges (Hann main lobe 0.1 Hz)
    level = 0.3**2 / (12.0 - 0.1)
    assert abs(np.mean(p[inner]) / level - 1.0) < 0.05
    assert np.std(p[inner]) / np.mean(p[inner]) < 0.3
    assert p[(f < 0.05) | (f > 12.2)].sum() / p.sum() < 0.01


def test_random_noise_deterministic_and_seed_dependent():
    a = ex.random_noise(20.0, 100.0, seed=7)
    b = ex.random_noise(20.0, 100.0, seed=7)
    c = ex.random_noise(20.0, 100.0, seed=8)
    np.testing.assert_array_equal(a, b)
    assert np.corrcoef(a, c)[0, 1] < 0.2


def test_random_noise_taper_fades_in_and_keeps_rms():
    fs = 100.0
    a = ex.random_noise(30.0, fs, taper_s=2.0)
    assert abs(a[0]) < 0.01 and abs(a[-1]) < 0.01
    assert abs(a.std() - 0.3) < 1e-12 and abs(a.mean()) < 1e-12
    plain = ex.random_noise(30.0, fs)
    assert abs(plain[0]) > 1e-6 or abs(plain[1]) > 1e-3  # default has no taper


@pytest.mark.parametrize("kwargs, match", [
    (dict(duration=-1.0, fs=100.0), "duration"),
    (dict(duration=10.0, fs=0.0), "fs"),
    (dict(duration=10.0, fs=20.0, band=(0.1, 12.0)), "fs/2"),
    (dict(duration=10.0, fs=100.0, band=(5.0, 1.0)), "band"),
    (dict(duration=1.0, fs=100.0, band=(0.1, 0.5)), "too short"),
    (dict(duration=10.0, fs=100.0, rms=float("nan")), "rms"),
    (dict(duration=10.0, fs=100.0, taper_s=6.0), "taper_s"),
])
def test_random_noise_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ex.random_noise(**kwargs)


def test_sine_and_sweep():
    fs = 1000.0
    s = ex.sine(2.0, fs, 5.0, 2.0)
    t = ex.time_vector(2000, fs)
    np.testing.assert_allclose(s, 2.0 * np.sin(2 * np.pi * 5.0 * t), atol=1e-12)
    assert abs(np.sqrt(np.mean(s**2)) - 2.0 / np.sqrt(2)) < 1e-9
    sw = ex.sine_sweep(20.0, fs, 0.5, 20.0, 1.0)
    assert sw.shape == (20000,) and abs(sw[0]) < 1e-12 and np.max(np.abs(sw)) <= 1.0 + 1e-12
    # instantaneous frequency of a log sweep at the middle is sqrt(f0 f1) = 3.16 Hz
    analytic = signal.hilbert(sw)
    inst = np.diff(np.unwrap(np.angle(analytic))) * fs / (2 * np.pi)
    assert abs(np.median(inst[9900:10100]) - np.sqrt(0.5 * 20.0)) < 0.05
    with pytest.raises(ValueError, match="method"):
        ex.sine_sweep(2.0, fs, 1.0, 2.0, 1.0, method="cubic")
    with pytest.raises(ValueError, match="freq"):
        ex.sine(1.0, 100.0, 60.0, 1.0)


def test_lab_input_columns():
    sig = np.arange(5.0)
    for i, axis in enumerate(ex.AXES):
        arr = ex.lab_input(sig, axis)
        assert arr.shape == (5, 6)
        np.testing.assert_array_equal(arr[:, i], sig)
        assert np.count_nonzero(np.delete(arr, i, axis=1)) == 0
    assert ex.AXES == ("x", "y", "z", "rx", "ry", "rz")
    with pytest.raises(ValueError, match="axis"):
        ex.lab_input(sig, "pitch")
    with pytest.raises(ValueError, match="NaN"):
        ex.lab_input([1.0, np.nan], "z")
    np.testing.assert_allclose(ex.time_vector(3, 4.0), [0.0, 0.25, 0.5])
