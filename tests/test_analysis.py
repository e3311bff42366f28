"""Tests of seatmodel.analysis (H1 transmissibility, apparent mass, summaries) and plotting.

The reference systems are base-excited 1-DOF and 2-DOF mass-spring-damper chains driven by
``random_noise``. They are discretised exactly for a piecewise-linear input
(``cont2discrete`` method ``foh``, fs = 1000 Hz), and the H1 estimate is compared with the
FRF of that discrete system; the discrete FRF differs from the continuous one by less than
0.05 % and 0.01 degree below 12 Hz (asserted too).
"""

import numpy as np
import pytest
from scipy import signal

from seatmodel import analysis as an
from seatmodel.excitation import random_noise

FS = 1000.0


def sdof_tf(fn=4.0, zeta=0.25):
    """Absolute-acceleration transmissibility of a base-excited SDOF.

    (2 z w s + w^2) / (s^2 + 2 z w s + w^2)
    """
    w = 2 * np.pi * fn
    return np.array([2 * zeta * w, w * w]), np.array([1.0, 2 * zeta * w, w * w])


def two_dof_tfs(m1=20.0, k1=3.0e4, c1=1300.0, m2=50.0, k2=4.0e4, c2=1100.0):
    """Base -> mass 1 (k1, c1) -> mass 2 (k2, c2). Returns (num1, den), (num2, den) of X_i/X_base.

    Acceleration transmissibility equals displacement transmissibility. Default poles: a
    mode at 2.78 Hz with damping ratio 0.33 (human-like) and two real poles (7.5, 13.3 Hz).
    """
    d11 = np.array([m1, c1 + c2, k1 + k2])
    d22 = np.array([m2, c2, k2])
    d12 = np.array([c2, k2])  # coupling (appears with a minus sign)
    den = np.polysub(np.polymul(d11, d22), np.polymul(d12, d12))
    base = np.array([c1, k1])
    return (np.polymul(base, d22), den), (np.polymul(base, d12), den)


def simulate(num, den, u, fs=FS):
    """Exact response to the piecewise-linear input u (foh discretisation) and the discrete tf."""
    numd, dend, _ = signal.cont2discrete((num, den), 1.0 / fs, method="foh")
    numd = np.atleast_1d(np.squeeze(numd))
    sos = signal.tf2sos(numd, dend)
    return signal.sosfilt(sos, u), (numd, dend)


def frf_discrete(tfd, f, fs=FS):
    return signal.freqz(tfd[0], tfd[1], worN=f, fs=fs)[1]


def frf_continuous(num, den, f):
    return signal.freqs(num, den, worN=2 * np.pi * f)[1]


def h1_errors(f, H, coh, exact, band=(0.5, 12.0), coh_min=0.95):
    sel = (f >= band[0]) & (f <= band[1]) & (coh > coh_min)
    mag = np.abs(np.abs(H[sel]) / np.abs(exact[sel]) - 1.0)
    ph = np.abs(np.degrees(np.angle(H[sel] / exact[sel])))
    return sel, mag.max(), ph.max()


@pytest.fixture(scope="module")
def noise():
    return random_noise(60.0, FS, seed=11)


def test_h1_sdof_matches_exact_frf(noise):
    num, den = sdof_tf()
    y, tfd = simulate(num, den, noise)
    f, H, coh = an.transmissibility(noise, y, FS)
    assert f[1] == pytest.approx(0.05)  # default 20 s segments
    sel, emag, eph = h1_errors(f, H, coh, frf_discrete(tfd, f))
    assert sel.sum() >= 0.95 * np.sum((f >= 0.5) & (f <= 12.0))  # coherence high nearly everywhere
    # Tolerance of the brief: 2 % / 2 degrees (observed 0.7..1.5 % / 0.5..0.7 degree over
    # seeds 11..14: the random leakage error of H1 near the resonance, see the docstring).
    assert emag < 0.02 and eph < 2.0
    # the discretisation itself is negligible against that tolerance
    band = (f >= 0.5) & (f <= 12.0)
    hc, hd = frf_continuous(num, den, f[band]), frf_discrete(tfd, f[band])
    assert np.max(np.abs(np.abs(hd / hc) - 1)) < 1e-3
    assert np.max(np.abs(np.degrees(np.angle(hd / hc)))) < 0.01
    # peak near the damped resonance of the analytic FRF
    fp, gp = an.peak(f, H)
    fgrid = np.linspace(0.5, 12.0, 23001)
    hex_ = np.abs(frf_continuous(num, den, fgrid))
    assert fp == pytest.approx(fgrid[np.argmax(hex_)], abs=0.05)
    assert gp == pytest.approx(hex_.max(), rel=0.02)


def test_h1_two_dof_both_outputs_axis(noise):
    (n1, den), (n2, _) = two_dof_tfs()
    y1, tf1 = simulate(n1, den, noise)
    y2, tf2 = simulate(n2, den, noise)
    f, H, coh = an.transmissibility(noise, np.vstack([y1, y2]), FS)  # (2, N), axis=-1
    assert H.shape == (2, f.size)
    for i, tfd in enumerate((tf1, tf2)):
        sel, emag, eph = h1_errors(f, H[i], coh[i], frf_discrete(tfd, f))
        assert sel.sum() > 0.9 * np.sum((f >= 0.5) & (f <= 12.0))
        assert emag < 0.02 and eph < 2.0
    # time along axis 0 gives the same numbers
    f0, H0, _ = an.transmissibility(noise, np.column_stack([y1, y2]), FS, axis=0)
    np.testing.assert_allclose(H0.T, H, rtol=1e-9)
    assert np.all(np.isnan(H[:, f > 30.0]))  # no input power there: NaN, not noise
    # the 2-DOF chain has two resonances inside 0.5..12 Hz: check the H1 sees a real peak
    fp, gp = an.peak(f, H[1])
    assert fp == pytest.approx(2.5, abs=0.5) and gp > 1.5


def test_h1_is_wrong_for_a_different_system(noise):
    """Guard: the comparison really discriminates (a 5 % stiffer system fails it)."""
    num, den = sdof_tf(fn=4.0)
    y, _ = simulate(num, den, noise)
    f, H, coh = an.transmissibility(noise, y, FS)
    _, tfd_other = simulate(*sdof_tf(fn=4.0 * 1.025), noise[:10])
    _, emag, eph = h1_errors(f, H, coh, frf_discrete(tfd_other, f))
    assert emag > 0.02 or eph > 2.0


def test_identity_and_output_noise():
    rng = np.random.default_rng(0)
    x = random_noise(60.0, 100.0, seed=1)
    f, H, coh = an.transmissibility(x, x, 100.0)
    band = (f >= 0.2) & (f <= 11.8)
    np.testing.assert_allclose(H[band], 1.0, atol=1e-9)
    np.testing.assert_allclose(coh[band], 1.0, atol=1e-9)
    # uncorrelated output noise: H1 stays close to 1, coherence drops below 1
    y = x + 0.3 * rng.standard_normal(x.size)
    f, H, coh = an.transmissibility(x, y, 100.0)
    assert np.median(np.abs(H[band])) == pytest.approx(1.0, abs=0.1)
    assert np.median(coh[band]) < 0.98


def test_transmissibility_matrix_two_inputs():
    fs = 200.0
    xa = random_noise(60.0, fs, seed=1)
    xb = random_noise(60.0, fs, seed=2)
    res = {"seat.a_x": xa, "seat.a_z": xb, "out1": 2.0 * xa, "out2": -0.5 * xb, "out3": xa + xb}
    f, H, coh = an.transmissibility_matrix(res, ["seat.a_x", "seat.a_z"],
                                           ["out1", "out2", "out3"], fs)
    assert H.shape == coh.shape == (3, 2, f.size)
    band = (f >= 0.3) & (f <= 11.5)
    np.testing.assert_allclose(H[0, 0, band], 2.0, atol=1e-9)
    np.testing.assert_allclose(H[1, 1, band], -0.5, atol=1e-9)
    np.testing.assert_allclose(coh[0, 0, band], 1.0, atol=1e-9)
    # cross terms of independent multisines: low coherence (not zero with 9 averages)
    assert np.median(coh[0, 1, band]) < 0.4
    assert np.median(coh[2, 0, band]) < 0.8
    assert np.median(np.abs(H[2, 0, band])) == pytest.approx(1.0, abs=0.3)
    with pytest.raises(ValueError, match="no signal 'nope'"):
        an.transmissibility_matrix(res, ["nope"], ["out1"], fs)


def test_apparent_mass_rigid_and_sdof():
    fs = 500.0
    m = 75.0
    a = random_noise(60.0, fs, seed=4)
    force_on_seat = -m * 9.80665 - m * a  # contract seat.F_z for a rigid occupant
    f, M, coh = an.apparent_mass(force_on_seat, a, fs)
    band = (f >= 0.2) & (f <= 11.8)
    np.testing.assert_allclose(M[band], m, rtol=1e-9)
    f, M1, _ = an.apparent_mass(force_on_seat, a, fs, sign=+1)
    np.testing.assert_allclose(M1[band], -m, rtol=1e-9)
    f, Mn, _ = an.apparent_mass(force_on_seat, a, fs, normalise_at=0.5)
    np.testing.assert_allclose(np.abs(Mn[band]), 1.0, rtol=1e-9)
    # SDOF occupant: force on the seat = -m * (body acceleration) -> M = m * T(s)
    num, den = sdof_tf(fn=5.0, zeta=0.3)
    ab, tfd = simulate(num, den, a, fs)
    f, M, coh = an.apparent_mass(-m * ab, a, fs)
    sel, emag, eph = h1_errors(f, M / m, coh, frf_discrete(tfd, f, fs))
    assert emag < 0.02 and eph < 2.0
    with pytest.raises(ValueError, match="sign"):
        an.apparent_mass(force_on_seat, a, fs, sign=2)
    with pytest.raises(ValueError, match="normalise_at"):
        an.apparent_mass(force_on_seat, a, fs, normalise_at=1000.0)


def test_phase_and_magnitude_helpers():
    f = np.linspace(0.0, 10.0, 101)
    H = 3.0 * np.exp(-1j * 2 * np.pi * f * 0.3)  # 0.3 s delay: phase -108 deg/Hz, wraps
    np.testing.assert_allclose(an.magnitude(H), 3.0)
    np.testing.assert_allclose(an.phase_deg(H), -360.0 * 0.3 * f, atol=1e-9)
    wrapped = an.phase_deg(H, unwrap=False)
    assert wrapped.min() >= -180.0 and wrapped.max() <= 180.0


def test_third_octave_bands():
    f = np.arange(0.0, 20.0, 0.05)
    centres, gain = an.third_octave_bands(f, np.full(f.size, 2.0 + 0j), 0.5, 12.5)
    np.testing.assert_allclose(centres, [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5,
                                         6.3, 8, 10, 12.5])
    np.testing.assert_allclose(gain, 2.0)
    # |H| = f: band mean close to the band centre (within the band's half width)
    c, g = an.third_octave_bands(f, f.astype(complex), 1.0, 10.0)
    np.testing.assert_allclose(g, c, rtol=0.12)
    # coarse resolution -> empty low bands are NaN, not zeros
    c, g = an.third_octave_bands(np.arange(0.0, 10.0, 0.5), np.ones(20), 0.1, 1.0)
    assert np.isnan(g[0]) and g[-1] == 1.0


@pytest.mark.parametrize("call, match", [
    (lambda x: an.transmissibility(x, x[:-1], 100.0), "mismatched lengths"),
    (lambda x: an.transmissibility(x, x, 0.0), "fs"),
    (lambda x: an.transmissibility(x, x, -5.0), "fs"),
    (lambda x: an.transmissibility(np.r_[x[:-1], np.nan], x, 100.0), "NaN"),
    (lambda x: an.transmissibility(x[:10], x[:10], 100.0), "too short"),
    (lambda x: an.transmissibility(x, x, 100.0, nperseg=10**6), "too short"),
    (lambda x: an.transmissibility(np.zeros(x.size), x, 100.0), "no power"),
    (lambda x: an.peak(np.arange(5.0), np.ones(5), band=(20.0, 30.0)), "band"),
])
def test_bad_input(call, match):
    x = random_noise(10.0, 100.0, seed=0)
    with pytest.raises(ValueError, match=match):
        call(x)


def test_plot_transmissibility_and_comfort_bars(tmp_path):
    pytest.importorskip("matplotlib")
    from seatmodel import iso2631, plotting

    f = np.linspace(0.0, 12.0, 241)
    num, den = sdof_tf()
    H = frf_continuous(num, den, f)
    curves = {"A": (f, H, np.ones_like(f)), "B": (f, 0.8 * H, 0.9 * np.ones_like(f))}
    ref = {"corridor": (f, 0.9 * np.abs(H), 1.1 * np.abs(H))}
    out = tmp_path / "t.png"
    fig = plotting.plot_transmissibility(curves, reference=ref, path=out)
    assert len(fig.axes) == 3
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[0].collections) == 1
    ymax = max(line.get_ydata().max() for line in fig.axes[0].lines)
    assert ymax == pytest.approx(np.abs(H[(f >= 0.1) & (f <= 12)]).max())
    assert out.stat().st_size > 1000
    with pytest.raises(ValueError, match="at least one"):
        plotting.plot_transmissibility({})

    t = np.arange(0, 20.0, 0.01)
    res = {"time": t, "seat.a_x": 0.3 * np.sin(2 * np.pi * 2 * t),
           "seat.a_y": 0.1 * np.sin(2 * np.pi * 3 * t), "seat.a_z": 0.5 * np.sin(2 * np.pi * 5 * t)}
    table = iso2631.comfort_table(res, skip_s=5.0)
    out2 = tmp_path / "c.png"
    fig2 = plotting.plot_comfort_bars(table, path=out2)
    bars = fig2.axes[0].patches
    n_plot = sum(r.quantity in ("axis", "a_v", "overall a_v") for r in table.rows)
    assert len(bars) == n_plot
    assert max(b.get_height() for b in bars) == pytest.approx(
        max(r.k_a_w for r in table.rows if r.quantity != "MSDV"))
    assert out2.stat().st_size > 1000


def test_at_frequency_is_the_nearest_bin_apparent_mass_normalises_with():
    f = np.arange(0.0, 10.01, 0.05)  # the default 20 s segments' bins
    H = (1.0 + f) * np.exp(1j * f)
    assert an.at_frequency(f, H, 0.5) == H[10]
    assert an.at_frequency(f, H, 0.524) == H[10] and an.at_frequency(f, H, 0.526) == H[11]
    stack = np.stack([H, 2 * H])  # (2, len(f)): the slice at that bin
    np.testing.assert_array_equal(an.at_frequency(f, stack, 0.5), [H[10], 2 * H[10]])
    np.testing.assert_array_equal(an.at_frequency(f, stack.T, 0.5, axis=0), [H[10], 2 * H[10]])
    for bad in (-0.1, 10.5, float("nan")):
        with pytest.raises(ValueError, match="outside|frequency"):
            an.at_frequency(f, H, bad)
    with pytest.raises(ValueError, match="match H"):
        an.at_frequency(f[:-1], H, 0.5)
    # apparent_mass(normalise_at=) divides by exactly |M| at that bin
    fs, m = 500.0, 75.0
    a = random_noise(60.0, fs, seed=4)
    num, den = sdof_tf(fn=5.0, zeta=0.3)
    ab, _ = simulate(num, den, a, fs)
    fm, M, _ = an.apparent_mass(-m * ab, a, fs)
    _, Mn, _ = an.apparent_mass(-m * ab, a, fs, normalise_at=0.5)
    np.testing.assert_array_equal(Mn, M / abs(an.at_frequency(fm, M, 0.5)))
    assert abs(an.at_frequency(fm, M, 0.5)) == pytest.approx(m, rel=0.02)  # ~ static mass
