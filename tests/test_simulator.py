"""Mechanics the occupant model must obey (issue: seated human model, acceptance)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from seatmodel.analysis import transmissibility
from seatmodel.config import BACKREST_SUPPORTS, CONTACT_MODELS, POSTURES, ModelConfig
from seatmodel.errors import SimulationError
from seatmodel.excitation import lab_input, random_noise
from seatmodel.interface import G_STANDARD, OUTPUT_NAMES
from seatmodel.scene import build_scene
from seatmodel.simulator import Simulator, run_from_rest, settled_cache_dir, settled_key, simulate

from rigid import rigid_xml

FS = 1000.0


def _zero_run(contact_model, duration=20.0, **params):
    t = np.arange(int(duration * FS) + 1) / FS
    return simulate(t, np.zeros((t.size, 6)), contact_model, params or None)


def _assert_at_rest(r, mass_kg):
    """The seat carries the body weight and nothing moves (contract: |a| < 0.01 m/s2)."""
    weight = mass_kg * G_STANDARD
    assert np.all(np.abs(r["seat.F_z"] + weight) < 0.005 * weight)
    parts = r["contact.pan.F_z"] + r["contact.backrest.F_z"] + r["contact.floor.F_z"]
    np.testing.assert_allclose(parts, r["seat.F_z"], atol=1e-9)
    d_pelvis = np.sqrt(sum(r[f"pelvis.d_{a}"] ** 2 for a in "xyz"))
    assert d_pelvis.max() < 1e-3
    r_head = np.sqrt(sum(r[f"head.r_{a}"] ** 2 for a in "xyz"))
    assert np.degrees(r_head.max()) < 0.5
    for seg in ("pelvis", "trunk", "head", "knee_l", "knee_r"):
        for a in "xyz":
            assert np.abs(r[f"{seg}.a_{a}"]).max() < 0.01, (seg, a)


@pytest.mark.slow
@pytest.mark.parametrize("contact_model,posture,support",
                         list(itertools.product(CONTACT_MODELS, POSTURES, BACKREST_SUPPORTS)))
def test_static_equilibrium(contact_model, posture, support):
    """20 s of zero input: the seat carries the body weight, nothing moves."""
    _assert_at_rest(_zero_run(contact_model, posture=posture, backrest_support=support), 75.0)


@pytest.mark.slow
@pytest.mark.parametrize("contact_model,mass,stature,posture,support", [
    (cm, m, s, "erect", "high") for cm in CONTACT_MODELS
    for m, s in ((50.0, 1.52), (100.0, 1.87), (120.0, 2.0))] + [
    (cm, 120.0, 2.0, "slouched", "low") for cm in CONTACT_MODELS] + [
    ("FE", 45.0, 1.5, "erect", "high")])
def test_at_rest_for_body_sizes(contact_model, mass, stature, posture, support):
    """From a small woman to a large man the occupant sits still with zero input."""
    r = _zero_run(contact_model, **{"body.mass": mass, "body.stature": stature,
                                    "posture": posture, "backrest_support": support})
    _assert_at_rest(r, mass)


@pytest.mark.parametrize("posture,support", list(itertools.product(POSTURES, BACKREST_SUPPORTS)))
def test_mb_shear_rests_on_fe_floor_load(posture, support):
    """MB_shear's feet carry FE's static in-plane floor load (the indentation table's),
    not what the path of sinking in left them (their friction sticks, noslip)."""
    from seatmodel.seat.indentation import floor_static
    from seatmodel.seat.indentation_table import floor_static as fe_floor_static

    sim = Simulator({"posture": posture, "backrest_support": support},
                    contact_model="MB_shear")
    sim.reset()
    measured, fe = floor_static(sim), fe_floor_static(posture, support)
    assert set(measured) == set(fe) == {"foot_l", "foot_r"}
    for foot, force in fe.items():
        assert measured[foot] == pytest.approx(force, abs=0.05), foot


def test_mb_shear_floor_load_scales_with_body_mass():
    """A 100 kg occupant's feet carry FE's floor load of the reference body times the
    mass ratio (as the restraints' static forces are scaled)."""
    from seatmodel.control import REFERENCE_BODY
    from seatmodel.seat.indentation import floor_static
    from seatmodel.seat.indentation_table import floor_static as fe_floor_static

    sim = Simulator({"body.mass": 100.0}, contact_model="MB_shear", settled_cache=False)
    sim.reset()
    ratio = 100.0 / REFERENCE_BODY[0]
    measured = floor_static(sim)
    for foot, force in fe_floor_static("erect", "high").items():
        assert measured[foot] == pytest.approx([f * ratio for f in force], abs=0.05), foot


def test_a_malformed_floor_load_is_a_clear_error():
    """A settling floor load that is not two numbers for a geom of the model fails the
    build with a message naming it."""
    xml = build_scene(ModelConfig(contact_model="MB_shear")).xml
    name = 'name="settle_floor_load_foot_l" data="'
    bad = xml.replace(name, name + "1 ")
    assert bad != xml
    with pytest.raises(SimulationError, match="settle_floor_load_foot_l"):
        Simulator(contact_model="MB_shear", xml=bad, settled_cache=False)
    missing = xml.replace('name="settle_floor_load_foot_l"', 'name="settle_floor_load_nofoot"')
    with pytest.raises(SimulationError, match="settle_floor_load_nofoot"):
        Simulator(contact_model="MB_shear", xml=missing, settled_cache=False)


def test_static_load_scales_with_body_mass():
    r = _zero_run("MB_shear", duration=1.0, **{"body.mass": 100.0, "body.stature": 1.9})
    assert r["seat.F_z"][0] == pytest.approx(-100.0 * G_STANDARD, rel=0.005)
    assert abs(r["seat.F_x"][0]) < 0.01 * 100 * G_STANDARD


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_rigid_limit(axis):
    """Joints locked and contacts stiff: the pelvis moves with the seat (T = 1 within 2 %)."""
    t = np.arange(int(30 * FS)) / FS
    acc = lab_input(random_noise(30.0, FS, rms=0.3, seed=1), axis)
    rigid = rigid_xml(build_scene(ModelConfig("MB_shear")).xml)
    r = simulate(t, acc, "MB_shear", xml=rigid)
    f, h, coh = transmissibility(r[f"seat.a_{axis}"], r[f"pelvis.a_{axis}"], FS)
    band = (f >= 0.5) & (f <= 12.0)
    assert np.all(np.abs(np.abs(h[band]) - 1.0) < 0.02)
    assert np.all(coh[band] > 0.99)


@pytest.mark.slow
@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_low_frequency_limit(lab_runs, contact_model, axis):
    """A body that stays on the seat follows it at 0.1-0.5 Hz."""
    r = lab_runs(contact_model, axis)
    for seg in ("pelvis", "trunk", "head"):
        f, h, _ = transmissibility(r[f"seat.a_{axis}"], r[f"{seg}.a_{axis}"], FS)
        low = (f >= 0.1) & (f <= 0.5)
        mag = np.abs(h[low])
        assert np.all((mag > 0.9) & (mag < 1.1)), (seg, mag.min(), mag.max())


@pytest.mark.slow
@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("rms", [0.3, 2.0])
def test_stability_and_no_drift(lab_runs, contact_model, axis, rms):
    r = lab_runs(contact_model, axis, rms=rms)
    assert np.all(np.isfinite(r.outputs))
    # the body stays on the seat: no drift beyond the cushion and restraint compliance
    d = np.abs(np.stack([r[f"pelvis.d_{a}"] for a in "xyz"]))
    assert d.max() < 0.05
    if contact_model == "MB_friction":
        assert np.abs(r["pelvis.d_y"]).max() < 0.02
    # no trend: the last 10 s mean displacement is near zero
    tail = r.time > r.time[-1] - 10.0
    assert np.abs(r[f"pelvis.d_{axis}"][tail].mean()) < 0.005


def test_deterministic():
    t = np.arange(3000) / FS
    acc = lab_input(random_noise(3.0, FS, seed=3), "y")
    a = simulate(t, acc, "MB_friction")
    b = simulate(t, acc, "MB_friction")
    assert np.array_equal(a.outputs, b.outputs)


def test_simulate_equals_stepping():
    """simulate (the core's batch run) and stepping (the FMU's path) give the same bits."""
    t = np.arange(1500) / FS
    acc = lab_input(random_noise(1.5, FS, seed=4), "x")
    acc[:, 5] = 0.05 * np.sin(2 * np.pi * 2 * t)
    r = simulate(t, acc, "MB_shear")
    sim = Simulator({"contact_model": "MB_shear"})
    rows = [sim.outputs()]
    for k in range(1, t.size):
        sim.advance(acc[k - 1], 1e-3)
        rows.append(sim.outputs())
    assert np.array_equal(np.array(rows), r.outputs)


def test_any_step_advances_exactly():
    sim = Simulator({"contact_model": "MB_shear"})
    u = np.array([0.2, 0.0, 0.1, 0.0, 0.0, 0.0])
    for dt in (0.0005, 0.0045, 0.001 + 1e-15, 0.0023, 0.01):
        t0 = sim.time
        sim.advance(u, dt)
        assert sim.time == t0 + dt
    assert sim.model.opt.timestep == 0.001


def test_half_millisecond_steps_agree():
    """Communication steps of 1 ms and 0.5 ms (inputs held) give close results."""
    t = np.arange(2001) / FS
    acc = lab_input(random_noise(2.001, FS, band=(0.5, 8.0), seed=5), "z")
    a = Simulator({"contact_model": "MB_shear"})
    b = Simulator({"contact_model": "MB_shear"})
    i = OUTPUT_NAMES.index("head.d_z")
    worst = 0.0
    for k in range(1, t.size):
        a.advance(acc[k - 1], 1e-3)
        b.advance(acc[k - 1], 5e-4)
        b.advance(acc[k - 1], 5e-4)
        worst = max(worst, abs(a.outputs()[i] - b.outputs()[i]))
    scale = np.abs(a.outputs()[i]) + 1e-4
    assert worst < 0.05 * max(scale, 1e-3)


def test_state_round_trip_is_bit_exact():
    sim = Simulator({"contact_model": "MB_friction"})
    u = np.array([0.3, -0.2, 0.1, 0.0, 0.01, 0.0])
    for _ in range(50):
        sim.advance(u, 1e-3)
    saved = sim.get_state()
    first = []
    for _ in range(30):
        sim.advance(u, 1e-3)
        first.append(sim.outputs())
    sim.set_state(saved)
    second = []
    for _ in range(30):
        sim.advance(u, 1e-3)
        second.append(sim.outputs())
    assert np.array_equal(np.array(first), np.array(second))


@pytest.mark.parametrize("bad,match", [
    (lambda a: a.__setitem__((5, 2), np.nan),
     r"^sample 5: input 'seat.a_z' set to non-finite value nan$"),
    (lambda a: a.__setitem__((7, 0), np.inf), "sample 7: input 'seat.a_x' .* value inf"),
    (lambda a: a.__setitem__((9, 4), -1000.5),
     r"^sample 9: input 'seat.alpha_y' = -1000.5 rad/s2 is outside \[-1000.0, 1000.0\]$"),
])
def test_bad_input_values(bad, match):
    """The core's check, in the FMU's words (fmi2SetReal's message without "value
    rejected"), with the record's sample."""
    t = np.arange(100) / FS
    acc = np.zeros((100, 6))
    bad(acc)
    with pytest.raises(ValueError, match=match):
        simulate(t, acc)


def test_bad_input_shapes_and_names():
    t = np.arange(100) / FS
    with pytest.raises(ValueError, match="shape"):
        simulate(t, np.zeros((100, 3)))
    with pytest.raises(ValueError, match="contact_model"):
        simulate(t, np.zeros((100, 6)), "MB_glue")
    with pytest.raises(ValueError, match="unknown parameter 'body.weight'"):
        simulate(t, np.zeros((100, 6)), parameters={"body.weight": 70})
    with pytest.raises(ValueError, match="body.mass"):
        simulate(t, np.zeros((100, 6)), parameters={"body.mass": 300})
    with pytest.raises(ValueError, match="uniformly"):
        simulate(np.r_[t[:50], t[50:] * 1.01], np.zeros((100, 6)))
    sim = Simulator()
    before = sim.get_state()
    with pytest.raises(ValueError, match="^input 'seat.a_y' set to non-finite value nan$"):
        sim.advance([0, math.nan, 0, 0, 0, 0], 1e-3)
    with pytest.raises(ValueError, match="step size"):
        sim.advance(np.zeros(6), 0.0)
    with pytest.raises(ValueError, match=r"^input 'seat.a_x' = 2000.0 m/s2 is outside "
                                         r"\[-1000.0, 1000.0\]$"):
        sim.advance([2000.0, 0, 0, 0, 0, 0], 1e-3)
    assert sim.get_state() == before and sim.time == 0.0  # nothing stepped, nothing lost
    sim.advance([1000.0, 0, 0, 0, 0, 0], 1e-3)  # the limit itself is accepted


#: The input that breaks every contact model: all six seat accelerations held at the largest
#: accepted value (1000 m/s2, rad/s2) from 0.1 s on, at the largest accepted step (2 ms).
#: Measured (one seat, FE on the discrete integrator): unstable at 0.214 s (MB_shear),
#: 0.254 s (FE), 0.654 s (MB_friction); at 1 ms MB_friction does not break within 4 s.
BREAKING_DT_S = 0.002
BREAKING_WINDOW_S = 1.0


def breaking_input(dt=BREAKING_DT_S, duration=BREAKING_WINDOW_S):
    t = np.arange(int(round(duration / dt))) * dt
    acc = np.zeros((t.size, 6))
    acc[int(round(0.1 / dt)):, :] = 1000.0  # the largest accepted input
    return t, acc


@pytest.mark.parametrize("contact_model", CONTACT_MODELS)
def test_instability_is_reported_not_returned_as_nan(contact_model):
    """The largest accepted accelerations on all six inputs, held, at the largest accepted
    step, break every contact model; simulate (the batch run) and stepping (the FMU's path) report
    it at the same communication point."""
    t, acc = breaking_input()
    params = {"solver.dt": BREAKING_DT_S}
    with pytest.raises(SimulationError, match="unstable at t = ") as whole:
        simulate(t, acc, contact_model, params)
    sim = Simulator(params, contact_model=contact_model)
    with pytest.raises(SimulationError, match="unstable at t = ") as stepped:
        for k in range(t.size - 1):
            sim.advance(acc[k], BREAKING_DT_S)
    assert str(whole.value) == str(stepped.value)
    assert 0.1 < sim.time < BREAKING_WINDOW_S


# -- the settled-state cache ------------------------------------------------------------------

def _moving_input(n=800):
    t = np.arange(n) / FS
    acc = lab_input(random_noise(n / FS, FS, seed=6), "z")[:n]
    acc[:, 0] = 0.8 * np.sin(2 * np.pi * 3.0 * t)
    acc[:, 4] = 0.2 * np.sin(2 * np.pi * 1.5 * t)
    return t, acc


def _cache_files(folder):
    return sorted(folder.glob("*.state")) if folder.is_dir() else []


HEAVIER = {"body.mass": 80.0}  # not the defaults: a model whose settled state does not ship


@pytest.mark.parametrize("contact_model", [
    "MB_shear", "MB_friction", pytest.param("FE", marks=pytest.mark.slow)])
def test_settled_cache_gives_the_bits_of_settling(tmp_path, monkeypatch, contact_model):
    """Settled, stored, then loaded: simulate, stepping and the state are the same to the
    bit as with settling every time."""
    folder = tmp_path / "settled"
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", str(folder))
    t, acc = _moving_input()
    settled = simulate(t, acc, contact_model, HEAVIER, settled_cache=False)
    assert _cache_files(folder) == []  # settled_cache=False stores nothing
    cold = Simulator(HEAVIER, contact_model=contact_model)
    assert not cold.settled_from_cache and "settled here" in cold.settled_origin
    assert [p.name for p in _cache_files(folder)] == [f"{settled_key(cold.xml)}.state"]
    warm = Simulator(HEAVIER, contact_model=contact_model)
    assert warm.settled_from_cache
    assert warm.get_state() == cold.get_state()
    np.testing.assert_array_equal(warm.outputs(), cold.outputs())
    for k in range(200):  # the FMU's path
        cold.advance(acc[k], 1e-3)
        warm.advance(acc[k], 1e-3)
    assert warm.get_state() == cold.get_state()
    np.testing.assert_array_equal(warm.outputs(), cold.outputs())
    cached = simulate(t, acc, contact_model, HEAVIER)
    assert np.array_equal(cached.outputs, settled.outputs)
    assert np.ptp(cached["head.a_z"]) > 0.1  # a moving response, not a trivial one
    # one settling serves several runs: the same numbers as a fresh simulate
    assert np.array_equal(run_from_rest(warm, t, acc).outputs, settled.outputs)


def test_settled_cache_settles_again_for_a_damaged_entry(tmp_path, monkeypatch):
    folder = tmp_path / "settled"
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", str(folder))
    reference = Simulator(HEAVIER, contact_model="MB_shear", settled_cache=False)
    Simulator(HEAVIER, contact_model="MB_shear")
    (path,) = _cache_files(folder)
    good = path.read_bytes()
    for damaged in (good[:-9], good[:100] + bytes([good[100] ^ 1]) + good[101:], b"x"):
        path.write_bytes(damaged)
        sim = Simulator(HEAVIER, contact_model="MB_shear")
        assert not sim.settled_from_cache
        assert sim.get_state() == reference.get_state()
        assert path.read_bytes() == good  # stored again, whole
    assert Simulator(HEAVIER, contact_model="MB_shear").settled_from_cache


@pytest.mark.parametrize("contact_model", ["MB_shear", "FE"])
def test_default_occupant_starts_from_the_shipped_settled_state(monkeypatch, contact_model):
    """The default occupant settles nowhere, cache or not: its state ships with the package
    (as in the FMU), and it is the state the core's settling gives (the shipped files are
    regenerated by ``python -m seatmodel.fmu.model_files``)."""
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", "0")
    shipped = Simulator(contact_model=contact_model)
    assert shipped.settled_from_cache
    assert shipped.settled_origin.endswith(f"settled state from {contact_model}_erect_high.settled")
    settled = Simulator(contact_model=contact_model, xml=shipped.xml)  # the same text, settled
    assert "settled here" in settled.settled_origin
    assert settled.get_state() == shipped.get_state()


def test_settled_cache_key_and_switch(tmp_path, monkeypatch):
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", "0")
    assert settled_cache_dir() is None
    sim = Simulator(HEAVIER, contact_model="MB_shear")
    assert not sim.settled_from_cache
    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", str(tmp_path / "c"))
    assert settled_cache_dir() == tmp_path / "c"
    monkeypatch.delenv("SEATMODEL_SETTLED_CACHE")
    monkeypatch.setenv("SEATMODEL_CACHE", str(tmp_path / "user"))
    assert settled_cache_dir() == tmp_path / "user" / "settled"
    # the key follows the model text: another body, another entry
    other = Simulator({"contact_model": "MB_shear", "body.mass": 90.0}, settled_cache=False)
    assert settled_key(other.xml) != settled_key(sim.xml)
    assert settled_key(sim.xml) == settled_key(Simulator(HEAVIER, contact_model="MB_shear",
                                                         settled_cache=False).xml)


# The seed paper's finding (MB_friction restricts trunk pitch in fore-aft excitation) is
# tested with the shipped parameters in tests/test_findings.py.


def test_public_api_names():
    import seatmodel

    assert seatmodel.simulate is simulate and seatmodel.Simulator is Simulator
    sig = seatmodel.excitation.random_noise(2.0, 100.0, rms=0.3, seed=0)
    assert sig.shape == (200,) and abs(np.std(sig) - 0.3) < 1e-9
    assert callable(seatmodel.analysis.transmissibility) and callable(seatmodel.iso2631.weight)


def test_default_occupant_needs_no_parameter_program_and_no_settling(tmp_path):
    """A fresh process with an empty user cache: the default occupant is the scene's text
    with the shipped settled state (no parameter program fitted, nothing settled, no model
    files written), and it runs as the FMU's model files would (the test above and
    tests/fmu/test_native_fmu.py hold the numbers)."""
    import json
    import os
    import subprocess
    import sys

    from seatmodel.core import _library_path

    env = dict(os.environ, SEATMODEL_CACHE=str(tmp_path), SEATMODEL_CORE_LIB=str(_library_path()))
    env.pop("SEATMODEL_SETTLED_CACHE", None)
    out = subprocess.run([sys.executable, "-c", """
import json
from seatmodel.parametric import _cached
from seatmodel.linear import linearize
lm = linearize("MB_shear")
print(json.dumps({"fits": _cached.cache_info().currsize, "states": lm.n_states}))
"""], env=env, capture_output=True, text=True, check=True).stdout
    got = json.loads(out.strip().splitlines()[-1])
    assert got["fits"] == 0 and got["states"] > 100
    assert not (tmp_path / "models").exists() and not (tmp_path / "settled").exists()


def test_a_given_model_text_is_settled_once_and_a_bad_entry_again(tmp_path, monkeypatch):
    """The xml path (calibration's and the tests' variants): settled by the core, stored,
    loaded bit for bit; an entry whose state does not fit the model (valid digest, wrong
    sizes) is settled again, not used."""
    import hashlib

    from seatmodel.config import model_config
    from seatmodel.scene import build_scene

    monkeypatch.setenv("SEATMODEL_SETTLED_CACHE", str(tmp_path))
    xml = build_scene(model_config(HEAVIER, "MB_shear")).xml
    cold = Simulator(contact_model="MB_shear", xml=xml)
    assert "settled here (14 s simulated: a given model text)" in cold.settled_origin
    warm = Simulator(contact_model="MB_shear", xml=xml)
    assert warm.settled_origin.endswith("settled state from the settled-state cache")
    assert warm.get_state() == cold.get_state()
    (path,) = _cache_files(tmp_path)
    bad = path.read_bytes()[:24] + bytes(16)
    path.write_bytes(bad + hashlib.sha256(bad).digest())
    again = Simulator(contact_model="MB_shear", xml=xml)
    assert "settled here" in again.settled_origin and not again.settled_from_cache
    assert again.get_state() == cold.get_state()
