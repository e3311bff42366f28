import numpy as np
import pytest

from seatmodel.anthropometry import SEGMENT_NAMES, Anthropometry


def test_twelve_segments_sum_to_body_mass():
    for mass in (45.0, 75.0, 120.0):
        a = Anthropometry(mass, 1.75)
        segs = a.segments()
        assert list(segs) == list(SEGMENT_NAMES) and len(segs) == 12
        assert sum(s.mass_kg for s in segs.values()) == pytest.approx(mass, rel=1e-12)
        for required in ("pelvis", "lumbar", "thorax", "neck", "head", "thigh_l", "leg_l"):
            assert required in segs


def test_scaling_with_mass_and_stature():
    ref = Anthropometry(75.0, 1.75).segments()
    tall = Anthropometry(75.0, 2.0).segments()
    heavy = Anthropometry(90.0, 1.75).segments()
    k = 2.0 / 1.75
    assert tall["thigh_l"].length_m == pytest.approx(ref["thigh_l"].length_m * k)
    assert np.allclose(tall["thorax"].inertia_kg_m2, np.array(ref["thorax"].inertia_kg_m2) * k**2)
    assert heavy["head"].mass_kg == pytest.approx(ref["head"].mass_kg * 90 / 75)


def test_de_leva_reference_man():
    # de Leva 1996 Table 4 male: thigh 14.16 % of 73 kg = 10.337 kg, 0.4222 m
    a = Anthropometry(73.0, 1.741).segments()
    assert a["thigh_l"].mass_kg == pytest.approx(10.337, abs=1e-3)
    assert a["thigh_l"].length_m == pytest.approx(0.4222, abs=1e-4)


@pytest.mark.parametrize("mass,stature,name", [(10.0, 1.75, "body.mass"), (44.9, 1.75, "body.mass"),
                                               (120.1, 1.75, "body.mass"),
                                               (75.0, 1.49, "body.stature"),
                                               (75.0, 2.01, "body.stature"),
                                               (75.0, 3.0, "body.stature")])
def test_out_of_the_contracts_range(mass, stature, name):
    """The contract's ranges (45-120 kg, 1.5-2.0 m), named in the message."""
    with pytest.raises(ValueError, match=name):
        Anthropometry(mass, stature)


def test_the_contracts_range_limits_are_accepted():
    for mass, stature in ((45.0, 1.5), (120.0, 2.0)):
        assert sum(s.mass_kg for s in Anthropometry(mass, stature).segments().values()) == (
            pytest.approx(mass, rel=1e-12))
