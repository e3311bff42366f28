"""Targets table, the measures taken on a run, and the lumped baselines."""

from __future__ import annotations

import numpy as np
import pytest

from seatmodel.analysis import apparent_mass
from seatmodel.excitation import random_noise
from seatmodel.lumped import BOILEAU_RAKHEJA_1998, WAN_SCHIMMELS_1995, simulate_lumped
from seatmodel.targets import load_frf_targets, load_targets, vertical_measures

FS = 1000.0


def test_targets_table_has_the_numeric_vertical_targets():
    t = {x.name: x for x in load_targets()}
    assert t["vz_apparent_mass_resonance"].lower == 4.0 and t["vz_apparent_mass_resonance"].upper == 6.5
    assert t["vz_stht_peak"].numeric and not t["paper_claim_1"].numeric
    assert t["vz_stht_peak"].distance(1.5) == 0.0
    assert t["vz_stht_peak"].distance(2.9) == pytest.approx(0.9 / 0.9)
    assert "Fairley" in t["vz_apparent_mass_resonance"].source


def test_frf_target_format(tmp_path):
    p = tmp_path / "frf.csv"
    p.write_text("# comment\noutput,axis,frequency_hz,gain,phase_deg,lower,upper,source\n"
                 "head.a_x,x,2.0,1.4,,1.2,1.6,lab\n")
    (pt,) = load_frf_targets(p)
    assert (pt.output, pt.axis, pt.frequency_hz, pt.lower, pt.upper) == ("head.a_x", "x", 2.0, 1.2, 1.6)
    p.write_text("output,axis,frequency_hz,gain,phase_deg,lower,upper,source\nhead.a_x,q,2,1,,1,2,x\n")
    with pytest.raises(ValueError, match="axis"):
        load_frf_targets(p)


def _lumped_run(model):
    r = simulate_lumped(model, random_noise(60.0, FS, rms=0.3, seed=0), FS)
    for seg in ("pelvis", "trunk"):
        r[f"{seg}.a_z"] = r["head.a_z"]
    return r


@pytest.mark.parametrize("model,f_am,ratio,f_head,g_head", [
    # plausibility figures recorded with the (recalled) parameter sets in lumped_models.csv
    (WAN_SCHIMMELS_1995, 3.7, None, 4.0, 1.37),
    (BOILEAU_RAKHEJA_1998, 4.55, 1.62, 4.7, 1.78),
])
def test_measures_on_lumped_baselines(model, f_am, ratio, f_head, g_head):
    m = vertical_measures(_lumped_run(model))
    assert m["vz_apparent_mass_resonance"] == pytest.approx(f_am, abs=0.15)
    if ratio is not None:
        assert m["vz_apparent_mass_peak"] == pytest.approx(ratio, abs=0.05)
    assert m["vz_stht_resonance"] == pytest.approx(f_head, abs=0.2)
    assert m["vz_stht_peak"] == pytest.approx(g_head, abs=0.05)
    assert m["vz_low_freq_transmissibility"] == pytest.approx(1.0, abs=0.03)


def test_lumped_static_mass():
    """At 0.5 Hz the apparent mass of a lumped model is its total mass."""
    r = _lumped_run(WAN_SCHIMMELS_1995)
    f, am, _ = apparent_mass(r["seat.F_z"], r["seat.a_z"], FS)
    assert abs(am[np.argmin(np.abs(f - 0.5))]) == pytest.approx(sum(WAN_SCHIMMELS_1995.masses), rel=0.02)
