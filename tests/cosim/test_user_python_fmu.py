"""A user's own Python model as an FMU (examples/SeatMotionPlayer.py, built by pythonfmu's own
tool) coupled with SeatedHuman.fmu in the harness gives ``seatmodel.simulate``'s numbers."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from seatmodel.excitation import random_noise
from seatmodel.interface import G_STANDARD, INPUT_NAMES, OUTPUT_NAMES
from seatmodel.simulator import simulate

pytestmark = pytest.mark.integration
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "couple_measured_seat_motion.py"
FS_HZ, DURATION_S = 1000.0, 2.0


def _example():
    spec = importlib.util.spec_from_file_location("couple_measured_seat_motion", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_pythonfmu_player_drives_seated_human_like_simulate(project_fmus, tmp_path):
    pytest.importorskip("pythonfmu")
    from pythonfmu import FmuBuilder

    if not FmuBuilder.has_binary():
        pytest.skip("pythonfmu ships no binary for this platform")
    ex = _example()
    t = np.arange(round(DURATION_S * FS_HZ) + 1) / FS_HZ
    acc = np.zeros((t.size, 6))
    acc[:, 2] = random_noise(t.size / FS_HZ, FS_HZ, rms=0.5, seed=3)  # vertical, m/s2
    acc[:, 0] = 0.4 * np.sin(2 * np.pi * 1.5 * t)  # fore-aft, m/s2
    acc[:, 4] = 0.3 * np.sin(2 * np.pi * 0.7 * t)  # pitch, rad/s2
    record = ex.write_record(tmp_path / "measured.csv", t, acc)
    player = ex.build_player(record, tmp_path / "fmu")
    res = ex.couple(project_fmus["occupant"], player, float(t[-1]))

    assert len(res) == t.size and np.allclose(res["time"], t, rtol=0, atol=1e-9)
    # the player outputs the record exactly (17 significant digits in the table)
    for j, name in enumerate(INPUT_NAMES):
        np.testing.assert_array_equal(res[f"player.{name}"], acc[:, j])
    # SeatedHuman in the harness equals simulate on the same record: the same C core on the
    # same doubles, sample k held over [t_k, t_k+1) in both (Jacobi exchange). 1e-9 of each
    # output's range (at least 1) is the bound the shipped references hold fmpy's runs of
    # the FMU to (tests/test_reference_results.py); a one-step lag of the input would miss
    # it by orders of magnitude (checked below).
    ref = simulate(t, acc, "MB_shear")
    lagged = 0.0
    for name in OUTPUT_NAMES:
        got, want = res[f"human.{name}"], ref[name]
        scale = max(1.0, float(np.ptp(want)))
        assert np.max(np.abs(got - want)) <= 1e-9 * scale, name
        lagged = max(lagged, np.max(np.abs(got[1:] - want[:-1])) / scale)
    assert lagged > 1e-4
    # the settled occupant's static load at t = 0 is its weight (contract: -body.mass g;
    # measured: within 1e-4 N)
    assert res["human.seat.F_z"][0] == pytest.approx(-75.0 * G_STANDARD, abs=0.01)
