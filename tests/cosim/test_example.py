"""examples/couple_vehicle_occupant.py runs with the rigid occupant."""

import importlib.util
from pathlib import Path

import pytest

from seatmodel.interface import G_STANDARD

pytestmark = pytest.mark.integration


def test_example_with_rigid_occupant(fmus):
    path = Path(__file__).resolve().parents[2] / "examples" / "couple_vehicle_occupant.py"
    spec = importlib.util.spec_from_file_location("couple_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    r = mod.couple(fmus["vehicle"], fmus["occupant"], duration=2.0, road_class="B",
                   occupant_mass=60.0)
    assert 0.05 < r["weighted_rms_a_z"] < r["rms_a_z"] < 2.0
    assert r["mean_F_z"] == pytest.approx(-60.0 * G_STANDARD, rel=0.01)
