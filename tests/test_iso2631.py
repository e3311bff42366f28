"""Tests of seatmodel.iso2631: weightings (analogue and digital) and evaluation quantities."""

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

from seatmodel import iso2631 as iso

NAMES = ("Wk", "Wd", "Wc", "We", "Wj", "Wf", "Wb")
REF_CSV = Path("/work/shared/reference/iso2631_filter_parameters.csv")

# Parameters typed in again from ISO 2631-1:1997 Table A.1 (as in the reference CSV), in the
# order f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K; None = factor absent.
TABLE_A1 = {
    "Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": (0.4, 100, 2.0, 2.0, 0.63, None, None, None, None, 1.0),
    "Wc": (0.4, 100, 8.0, 8.0, 0.63, None, None, None, None, 1.0),
    "We": (0.4, 100, 1.0, 1.0, 0.63, None, None, None, None, 1.0),
    "Wj": (0.4, 100, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wf": (0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wb": (0.4, 100, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
}

THIRD_OCTAVES = np.array([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25,
                          1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50,
                          63, 80])


def formula(name, f):
    """ISO 2631-1 Annex A written out factor by factor, independently of the module."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = TABLE_A1[name]
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = lambda fx: 2 * np.pi * fx  # noqa: E731
    q1 = 1 / math.sqrt(2)
    hh = 1 / (1 + w(f1) / (q1 * s) + (w(f1) / s) ** 2)
    hl = 1 / (1 + s / (q1 * w(f2)) + (s / w(f2)) ** 2)
    if f4 is None:
        ht = 1.0
    else:
        num = 1.0 if f3 is None else 1 + s / w(f3)
        ht = num / (1 + s / (q4 * w(f4)) + (s / w(f4)) ** 2)
    if f5 is None:
        hs = 1.0
    else:
        hs = ((1 + s / (q5 * w(f5)) + (s / w(f5)) ** 2)
              / (1 + s / (q6 * w(f6)) + (s / w(f6)) ** 2) * (w(f5) / w(f6)) ** 2)
    return k * hh * hl * ht * hs


# ---------------------------------------------------------------- analogue responses


@pytest.mark.parametrize("name", NAMES)
def test_response_matches_independent_formula(name):
    h = iso.response(name, THIRD_OCTAVES)
    ref = formula(name, THIRD_OCTAVES)
    assert h.dtype == complex and h.shape == THIRD_OCTAVES.shape
    np.testing.assert_allclose(h, ref, rtol=1e-12)


def test_frozen_table_equals_reference_csv():
    if not REF_CSV.exists():
        pytest.skip("shared reference CSV not available")
    with REF_CSV.open() as fh:
        rows = {r["weighting"]: r for r in csv.DictReader(fh)}
    assert set(rows) == set(iso.WEIGHTINGS)
    for name, p in iso.WEIGHTINGS.items():
        r = rows[name]
        for col, fld in (("f1_hz", "f1_hz"), ("f2_hz", "f2_hz"), ("f3_hz", "f3_hz"),
                         ("f4_hz", "f4_hz"), ("f5_hz", "f5_hz"), ("f6_hz", "f6_hz"), ("K", "k")):
            assert float(r[col]) == getattr(p, fld), (name, col)
        for col, fld in (("Q4", "q4"), ("Q5", "q5"), ("Q6", "q6")):
            if r[col]:
                assert float(r[col]) == getattr(p, fld), (name, col)
        assert float(r["Q1_Q2"]) == pytest.approx(p.q_band, abs=1e-4)


def test_spot_values_wk_wd():
    # The formula values rounded to 3 digits; they coincide with ISO 2631-1 Table 3
    # (Wk 0.482 at 1 Hz is the brief's number, 1.036 at 8 Hz the known plateau).
    expected = {"Wk": {0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 8.0: 1.036},
                "Wd": {1.0: 1.011, 2.0: 0.890, 4.0: 0.512, 8.0: 0.253}}
    for name, table in expected.items():
        for f, v in table.items():
            assert abs(iso.response(name, f)) == pytest.approx(v, abs=0.0015), (name, f)


def test_asymptotes_and_corners():
    # Wk: low f -> (f/f1)^2 (f5/f6)^2 ; high f -> (f2/f)^2 * f4^2/(f3 f)
    low = (0.001 / 0.4) ** 2 * (2.37 / 3.35) ** 2
    assert abs(iso.response("Wk", 0.001)) == pytest.approx(low, rel=1e-3)
    assert abs(iso.response("Wk", 1e4)) == pytest.approx((100 / 1e4) ** 2 * 12.5 / 1e4, rel=1e-3)
    # Wd: above f4 the a-v transition is 1/f (velocity weighting): f4^2/(f3 f) = 2/f
    assert abs(iso.response("Wd", 40.0)) == pytest.approx(2.0 / 40.0, rel=0.02)
    # Wf: f3 = inf, so 1/f^2 from f4 = 0.25 Hz times the 0.63 Hz low-pass: 1/f^4 at high f
    hi = abs(iso.response("Wf", 1e3))
    assert hi == pytest.approx((0.63 / 1e3) ** 2 * (0.25 / 1e3) ** 2, rel=1e-2)
    # Wj: no a-v transition: flat 1 between the step and the 100 Hz band limit
    assert abs(iso.response("Wj", 20.0)) == pytest.approx(1.0, abs=0.02)
    assert np.all(np.abs(iso.response("Wk", [0.0])) == 0.0)


def test_response_bad_input():
    with pytest.raises(ValueError, match="unknown weighting 'Wz'.*Wk"):
        iso.response("Wz", 1.0)
    with pytest.raises(ValueError, match="NaN"):
        iso.response("Wk", [1.0, np.nan])


# ---------------------------------------------------------------- digital filters


def sine_gain(name, f, fs=1000.0, **kw):
    """Steady-state gain of weight() for a unit sine at f (rms over whole periods)."""
    settle = 40.0 if name == "Wf" else 8.0
    periods = max(int(math.ceil(4.0 * f)), 4)
    n_meas = int(round(periods / f * fs))
    t = np.arange(int(settle * fs) + n_meas) / fs
    x = np.sin(2 * np.pi * f * t)
    y = iso.weight(x, fs, name, **kw)[-n_meas:]
    return np.sqrt(np.mean(y**2)) * np.sqrt(2)


SINE_FREQS = [f for f in THIRD_OCTAVES if 0.5 <= f <= 40.0]


@pytest.mark.parametrize("name", NAMES)
def test_weight_of_sine_matches_response(name):
    errs = []
    for f in SINE_FREQS:
        ref = abs(iso.response(name, f))
        if ref < 1e-3:  # Wf above about 4 Hz: below -60 dB, not a meaningful target
            continue
        errs.append(abs(sine_gain(name, f) / ref - 1))
    assert len(errs) >= 7
    # Brief: 2 %. Observed with oversample=8: at most 0.13 % (0.4 % with oversample=1).
    assert max(errs) < 0.02


def test_weight_plain_bilinear_and_oversampled_frequency_response():
    from scipy import signal

    fs = 1000.0
    n = 2**16
    x = np.zeros(n)
    x[n // 8] = 1.0
    f = np.fft.rfftfreq(n, 1 / fs)
    band = (f >= 0.5) & (f <= fs / 4)
    worst = {}
    for name in ("Wk", "Wd", "Wc", "We", "Wj", "Wb"):
        h = np.fft.rfft(iso.weight(x, fs, name)) / np.fft.rfft(x)
        ref = iso.response(name, f[band])
        worst[name] = np.max(np.abs(np.abs(h[band]) / np.abs(ref) - 1))
        # plain bilinear at fs (oversample=1) equals sosfilt with weighting_sos
        y1 = iso.weight(x, fs, name, oversample=1)
        np.testing.assert_allclose(y1, signal.sosfilt(iso.weighting_sos(name, fs), x), atol=1e-15)
        f40 = (f >= 0.5) & (f <= 40.0)
        h1 = np.fft.rfft(y1) / np.fft.rfft(x)
        assert np.max(np.abs(np.abs(h1[f40]) / np.abs(iso.response(name, f[f40])) - 1)) < 0.005
        # ... but it drifts at fs/4 (-48 %: bilinear frequency compression), the reason
        # weight() oversamples by default
        assert abs(abs(h1[f == 250.0][0]) / abs(iso.response(name, 250.0)) - 1) > 0.2
    # oversample=8: to fs/4 within 1 % (observed 0.40..0.71 %)
    assert max(worst.values()) < 0.01, worst


def test_weight_low_sampling_rate():
    # fs = 100 Hz: the 100 Hz band limit lies above Nyquist; still within 1 % to fs/4
    fs = 100.0
    n = 2**15
    x = np.zeros(n)
    x[n // 8] = 1.0
    f = np.fft.rfftfreq(n, 1 / fs)
    band = (f >= 0.5) & (f <= 25.0)
    for name in ("Wk", "Wd"):
        h = np.fft.rfft(iso.weight(x, fs, name)) / np.fft.rfft(x)
        err = np.abs(np.abs(h[band]) / np.abs(iso.response(name, f[band])) - 1)
        assert err.max() < 0.01


def test_weight_axis_and_bad_input():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((3, 2000))
    y = iso.weight(x, 500.0, "Wd")
    np.testing.assert_allclose(iso.weight(x.T, 500.0, "Wd", axis=0).T, y, atol=1e-12)
    with pytest.raises(ValueError, match="unknown weighting"):
        iso.weight(x[0], 500.0, "wk")
    with pytest.raises(ValueError, match="fs"):
        iso.weight(x[0], 0.0, "Wk")
    with pytest.raises(ValueError, match="fs"):
        iso.weighting_sos("Wk", -1.0)
    with pytest.raises(ValueError, match="NaN"):
        iso.weight(np.r_[x[0], np.nan], 500.0, "Wk")
    with pytest.raises(ValueError, match="oversample"):
        iso.weight(x[0], 500.0, "Wk", oversample=0)
    with pytest.raises(ValueError, match="too short"):
        iso.weight([], 500.0, "Wk")


# ---------------------------------------------------------------- evaluation


def test_weighted_rms_vdv_msdv_of_sines():
    fs = 1000.0
    A, T, f = 1.7, 10.0, 4.0
    t = np.arange(int(T * fs)) / fs
    a = A * np.sin(2 * np.pi * f * t)
    assert iso.weighted_rms(a) == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert iso.vdv(a, fs) == pytest.approx((3 / 8) ** 0.25 * A * T**0.25, rel=1e-9)
    # MSDV of a 0.2 Hz sine over 100 s (20 periods): A/sqrt(2) * sqrt(T)
    fs2 = 50.0
    t2 = np.arange(int(100.0 * fs2)) / fs2
    a2 = 0.8 * np.sin(2 * np.pi * 0.2 * t2)
    assert iso.msdv(a2, fs2) == pytest.approx(0.8 / math.sqrt(2) * math.sqrt(100.0), rel=1e-9)
    # sampled peak misses the true crest by at most 1 - cos(pi/250) = 8e-5
    assert iso.crest_factor(a) == pytest.approx(math.sqrt(2), rel=1e-4)


def test_running_rms_and_mtvv_of_burst():
    fs, A, f = 200.0, 2.0, 5.0
    t = np.arange(int(20 * fs)) / fs
    a = np.where((t >= 5.0) & (t < 10.0), A * np.sin(2 * np.pi * f * (t - 5.0)), 0.0)
    r = iso.running_rms(a, fs, tau=1.0)
    assert r.shape == a.shape
    assert np.max(r[t < 5.0]) == 0.0
    inside = (t >= 6.0) & (t < 10.0)  # window fully in the burst: exactly 5 periods
    np.testing.assert_allclose(r[inside], A / math.sqrt(2), rtol=1e-6)
    assert np.max(r[t > 11.0]) == 0.0
    assert iso.mtvv(a, fs) == pytest.approx(A / math.sqrt(2), rel=1e-3)
    # 0.5 s into the burst: half a window of signal -> A/sqrt(2) * sqrt(0.5)
    i = int(round(5.5 * fs)) - 1
    assert r[i] == pytest.approx(A / math.sqrt(2) * math.sqrt(0.5), rel=0.01)
    # MTVV exceeds the overall rms of the shock-like record by sqrt(20 s / 5 s) = 2
    assert iso.mtvv(a, fs) / iso.weighted_rms(a) == pytest.approx(2.0, rel=1e-3)
    # exponential averaging reaches the same plateau after 5 tau (ripple ~ +-5 %)
    re_ = iso.running_rms(a, fs, tau=1.0, method="exponential")
    assert np.mean(re_[(t >= 9.0) & (t < 10.0)]) == pytest.approx(A / math.sqrt(2), rel=0.03)
    with pytest.raises(ValueError, match="tau"):
        iso.running_rms(a, fs, tau=0.001)
    with pytest.raises(ValueError, match="method"):
        iso.running_rms(a, fs, method="box")


def test_crest_factor_flag():
    fs = 100.0
    a = 0.01 * np.sin(2 * np.pi * 2 * np.arange(2000) / fs)
    cf, flag, msg = iso.crest_factor_check(a)
    assert not flag and cf == pytest.approx(math.sqrt(2), rel=5e-3)  # 50 samples per period
    a[1000] = 5.0  # a shock
    cf, flag, msg = iso.crest_factor_check(a)
    assert flag and cf > 9 and "VDV" in msg
    with pytest.raises(ValueError, match="zero"):
        iso.crest_factor(np.zeros(10))


def test_vibration_total_value_and_factors():
    assert iso.vibration_total_value(0.3, 0.4, 1.2) == pytest.approx(math.sqrt(0.09 + 0.16 + 1.44))
    ax, ay, az = 0.3, 0.2, 0.5
    kx, ky, kz = (k for _, _, k in iso.MULTIPLYING_FACTORS[("health", "seat")])
    assert (kx, ky, kz) == (1.4, 1.4, 1.0)
    assert iso.vibration_total_value(ax, ay, az, kx, ky, kz) == pytest.approx(
        math.sqrt((1.4 * ax) ** 2 + (1.4 * ay) ** 2 + az**2))
    assert iso.MULTIPLYING_FACTORS[("comfort", "backrest")] == (
        ("x", "Wc", 0.8), ("y", "Wd", 0.5), ("z", "Wd", 0.4))
    assert iso.MULTIPLYING_FACTORS[("comfort", "seat_rotation")] == (
        ("rx", "We", 0.63), ("ry", "We", 0.4), ("rz", "We", 0.2))
    assert all(k == 0.25 and w == "Wk" for _, w, k in iso.MULTIPLYING_FACTORS[("comfort", "feet")])
    with pytest.raises(ValueError, match="NaN"):
        iso.vibration_total_value(np.nan, 0, 0)


def test_comfort_reaction_overlapping_ranges():
    assert iso.comfort_reaction(0.2) == ("not uncomfortable",)
    assert iso.comfort_reaction(0.4) == ("a little uncomfortable",)
    assert iso.comfort_reaction(0.55) == ("a little uncomfortable", "fairly uncomfortable")
    assert iso.comfort_reaction(0.7) == ("fairly uncomfortable",)
    assert iso.comfort_reaction(0.9) == ("fairly uncomfortable", "uncomfortable")
    assert iso.comfort_reaction(1.3) == ("uncomfortable", "very uncomfortable")
    assert iso.comfort_reaction(2.2) == ("very uncomfortable", "extremely uncomfortable")
    assert iso.comfort_reaction(5.0) == ("extremely uncomfortable",)
    with pytest.raises(ValueError):
        iso.comfort_reaction(-0.1)


def make_result(fs=200.0, T=60.0):
    t = np.arange(int(T * fs)) / fs
    s = lambda A, f: A * np.sin(2 * np.pi * f * t)  # noqa: E731
    return {"time": t, "seat.a_x": s(0.2, 2.0), "seat.a_y": s(0.1, 1.0),
            "seat.a_z": s(0.6, 5.0) + s(0.3, 0.2),
            "seat.alpha_x": s(0.3, 1.0), "seat.alpha_y": np.zeros_like(t),
            "seat.alpha_z": np.zeros_like(t),
            "back_x": s(0.4, 8.0), "back_y": np.zeros_like(t), "back_z": s(0.2, 4.0),
            "head.a_x": s(0.5, 2.0), "head.a_y": np.zeros_like(t), "head.a_z": s(0.5, 5.0)}


def test_comfort_table_values():
    res = make_result()
    tab = iso.comfort_table(res, backrest=("back_x", "back_y", "back_z"),
                            extra={"head": ("head.a_x", "head.a_y", "head.a_z")}, skip_s=20.0)
    assert tab.fs == pytest.approx(200.0) and tab.duration_s == pytest.approx(40.0)
    rows = {(r.position, r.axis, r.quantity): r for r in tab.rows}
    g = lambda n, f: abs(iso.response(n, f)) / math.sqrt(2)  # noqa: E731
    z = rows[("seat", "z", "axis")]
    assert (z.weighting, z.k, z.signal) == ("Wk", 1.0, "seat.a_z")
    assert z.a_w == pytest.approx(math.hypot(0.6 * g("Wk", 5.0), 0.3 * g("Wk", 0.2)), rel=0.01)
    assert z.vdv > 0 and z.mtvv == pytest.approx(z.a_w, rel=0.05) and not z.crest_flag
    rx = rows[("seat_rotation", "rx", "axis")]
    assert rx.weighting == "We" and rx.k_a_w == pytest.approx(0.63 * 0.3 * g("We", 1.0), rel=0.01)
    bx = rows[("backrest", "x", "axis")]
    assert bx.weighting == "Wc" and bx.k_a_w == pytest.approx(0.8 * 0.4 * g("Wc", 8.0), rel=0.01)
    seat_av = math.sqrt(sum(rows[("seat", a, "axis")].k_a_w ** 2 for a in "xyz"))
    assert rows[("seat", "", "a_v")].k_a_w == pytest.approx(seat_av, rel=1e-12)
    totals = [rows[(p, "", "a_v")].k_a_w for p in ("seat", "seat_rotation", "backrest")]
    overall = rows[("all", "", "overall a_v")]
    assert overall.k_a_w == pytest.approx(math.sqrt(sum(v * v for v in totals)), rel=1e-12)
    assert overall.comfort == "; ".join(iso.comfort_reaction(overall.k_a_w))
    # head: informative, not part of the overall total
    assert rows[("head", "", "a_v")].note.startswith("informative")
    assert ("feet", "", "a_v") not in rows
    msdv_row = rows[("seat", "z", "MSDV")]
    # Wf passes the 0.2 Hz part (|Wf| = 0.99) and removes the 5 Hz part (|Wf| = 3e-4)
    assert msdv_row.weighting == "Wf" and msdv_row.msdv == pytest.approx(
        0.3 * g("Wf", 0.2) * math.sqrt(40.0), rel=0.02)
    md = tab.to_markdown()
    assert md.count("\n") == len(tab.rows) + 2 and "| seat | z | axis |" in md
    parsed = list(csv.DictReader(io.StringIO(tab.to_csv())))
    assert len(parsed) == len(tab.rows)
    assert float(parsed[0]["a_w"]) == tab.rows[0].a_w


def test_comfort_table_health_and_csv_file(tmp_path):
    res = make_result(T=20.0)
    tab = iso.comfort_table(res, purpose="health", skip_s=5.0)
    axes = [r for r in tab.rows if r.quantity == "axis"]
    assert [(r.axis, r.k) for r in axes] == [("x", 1.4), ("y", 1.4), ("z", 1.0)]
    assert not any(r.quantity == "overall a_v" for r in tab.rows)
    p = tmp_path / "t.csv"
    text = tab.to_csv(p)
    assert p.read_text() == text


def test_comfort_table_bad_input():
    res = make_result(T=5.0)
    with pytest.raises(ValueError, match="purpose"):
        iso.comfort_table(res, purpose="fun")
    with pytest.raises(ValueError, match="no signal 'nope'"):
        iso.comfort_table(res, backrest=("nope", "back_y", "back_z"))
    bad = dict(res)
    bad["seat.a_z"] = bad["seat.a_z"][:-3]
    with pytest.raises(ValueError, match="samples"):
        iso.comfort_table(bad)
    bad = dict(res)
    bad["time"] = bad["time"] ** 1.1
    with pytest.raises(ValueError, match="uniformly"):
        iso.comfort_table(bad)
    bad = dict(res)
    del bad["time"]
    with pytest.raises(ValueError, match="fs"):
        iso.comfort_table(bad)
    with pytest.raises(ValueError, match="too short"):
        iso.comfort_table(res, skip_s=4.5)
    bad = dict(res)
    bad["seat.a_x"] = bad["seat.a_x"].copy()
    bad["seat.a_x"][3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        iso.comfort_table(bad)


class _ResultLike:
    """Object with .time and __getitem__ (like seatmodel.Result), no 'time' key."""

    def __init__(self, data):
        self._d = {k: v for k, v in data.items() if k != "time"}
        self.time = data["time"]

    def __getitem__(self, key):
        return self._d[key]


def test_comfort_table_result_object_and_shock_notes():
    fs = 200.0
    t = np.arange(int(60 * fs)) / fs
    z = 0.05 * np.sin(2 * np.pi * 5.0 * t)
    z[(t >= 30.0) & (t < 30.5)] += 3.0 * np.sin(2 * np.pi * 6.0 * t[(t >= 30.0) & (t < 30.5)])
    res = _ResultLike({"time": t, "seat.a_z": z})
    tab = iso.comfort_table(res, skip_s=10.0)
    assert tab.fs == pytest.approx(fs)
    (row,) = [r for r in tab.rows if r.quantity == "axis"]
    assert row.signal == "seat.a_z" and row.mtvv / row.a_w > 1.5
    assert "6.3.3" in row.note
    steady = {"time": t, "seat.a_z": 0.05 * np.sin(2 * np.pi * 5.0 * t)}
    calm = iso.comfort_table(steady, skip_s=10.0)
    assert [r.note for r in calm.rows if r.quantity == "axis"] == [""]
