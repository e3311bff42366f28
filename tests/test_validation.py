"""seatmodel validate through the FMU (short run): the report lists every target per model."""

from __future__ import annotations

import csv
import json

import pytest

from seatmodel.cli import main

pytestmark = pytest.mark.integration


def test_validate_short(tmp_path, project_fmus):
    assert main(["validate", "--out", str(tmp_path), "--duration", "8", "--fmu",
                 str(project_fmus["occupant"]), "--no-progress"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "validation.csv")))
    for cm in ("MB_friction", "MB_shear", "FE"):
        names = {r["target"] for r in rows if r["contact_model"] == cm}
        assert {"vz_apparent_mass_resonance", "vz_apparent_mass_peak", "vz_stht_resonance",
                "vz_stht_peak", "vz_low_freq_transmissibility", "vz_softening"} <= names
    low = [r for r in rows if r["target"] == "vz_low_freq_transmissibility"]
    assert all(0.8 < float(r["model"]) < 1.2 for r in low)
    found = json.loads((tmp_path / "findings.json").read_text())
    assert [f["claim"] for f in found] == [1, 2, 3, 4]
    text = (tmp_path / "summary.md").read_text()
    assert "UNVERIFIED-RECALL" in text and "Wan & Schimmels" in text
    for png in ("apparent_mass.png", "seat_to_head.png"):
        assert (tmp_path / png).stat().st_size > 10_000
