"""InstancePool: FMUs extracted once per process, instances reset and reused across runs.

A run on a reused instance must give the bits of a run on a new one, whatever ran on the
instance before (another contact model, other parameters, a failed run).
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from seatmodel.cosim.harness import CoSimulation, InstancePool, Signal
from seatmodel.errors import FmuError
from seatmodel.studies import LabRun, RideCase, run_lab_fmu, run_ride

pytestmark = pytest.mark.integration

#: Two lab cases that differ in everything a case sets: contact model, occupant, seed.
#: A settles in the binary (a 90 kg occupant); B's settled state ships with the FMU.
CASE_A = LabRun("MB_friction", "x", 1.0, rms=0.4, seed=7,
                parameters={"body.mass": 90.0, "contact.friction": 0.8})
CASE_B = LabRun("MB_shear", "z", 1.0, rms=0.3, seed=3, parameters={"backrest_support": "low"})


def _same_bits(a: dict, b: dict) -> bool:
    keys = [k for k in a if k != "timing"]
    assert keys == [k for k in b if k != "timing"] and len(keys) > 10
    return all(np.array_equal(a[k], b[k]) for k in keys)


@pytest.fixture(scope="module")
def occupant(project_fmus):
    return project_fmus["occupant"]


@pytest.fixture(scope="module")
def fresh_b(occupant) -> dict:
    """Case B on a new instance (no pool), the reference of the reuse tests."""
    return run_lab_fmu(occupant, CASE_B)


def test_reused_instance_gives_the_bits_of_a_new_one(occupant, fresh_b):
    fresh_a = run_lab_fmu(occupant, CASE_A)
    assert not _same_bits(fresh_a, fresh_b)  # the two cases really differ
    with InstancePool() as pool:
        after_a = [run_lab_fmu(occupant, CASE_A, pool=pool)]
        after_a.append(run_lab_fmu(occupant, CASE_B, pool=pool))  # new parameters: recompiled
        again = run_lab_fmu(occupant, CASE_B, pool=pool)  # same parameters: model reset only
        assert pool.counts == {"extractions": 1, "instantiations": 1, "resets": 2, "freed": 0}
        assert pool.idle() == 1
    assert pool.counts["freed"] == 1 and pool.idle() == 0  # close freed the kept instance
    assert _same_bits(after_a[0], fresh_a)
    assert _same_bits(after_a[1], fresh_b)
    assert _same_bits(again, fresh_b)
    # the timing says where the time went; a reset instance is not instantiated again
    assert set(again["timing"]) >= {"construction_s", "instantiation_s", "initialization_s",
                                    "stepping_s", "steps"}
    assert again["timing"]["steps"] == 1000


def test_failed_runs_free_their_instance_and_the_next_run_is_right(occupant, fresh_b):
    with InstancePool() as pool:
        run_lab_fmu(occupant, CASE_B, pool=pool)
        # an error status while stepping: the largest accepted accelerations on all six
        # inputs, held, at the largest accepted step, make every contact model unstable
        # (tests/test_simulator.py; tests/fmu: fmi2DoStep returns fmi2Error)
        t = np.array([0.0, 0.002])
        held = Signal(t, np.array([0.0, 1000.0]))
        inputs = ("a_x", "a_y", "a_z", "alpha_x", "alpha_y", "alpha_z")
        with CoSimulation({"occupant": occupant}, 2e-3, pool=pool,
                          parameters={"occupant": {"solver.dt": 0.002}},
                          signals={f"occupant.seat.{n}": held for n in inputs},
                          record=["occupant.head.a_z"]) as sim:
            with pytest.raises(FmuError, match="fmi2DoStep"):
                sim.run(1.0)
        assert pool.counts["freed"] == 1 and pool.idle() == 0
        assert _same_bits(run_lab_fmu(occupant, CASE_B, pool=pool), fresh_b)
        # an error status while setting a parameter (outside its range)
        with pytest.raises(FmuError, match="body.mass"):
            run_lab_fmu(occupant, LabRun("MB_shear", "z", 1.0,
                                         parameters={"body.mass": 200.0}), pool=pool)
        assert pool.counts["freed"] == 2 and pool.idle() == 0
        assert _same_bits(run_lab_fmu(occupant, CASE_B, pool=pool), fresh_b)
        # every failure cost a new instance, never a second extraction
        assert pool.counts == {"extractions": 1, "instantiations": 3, "resets": 2, "freed": 2}


def test_ride_instances_are_reused_with_the_bits_of_new_ones(project_fmus):
    """VehicleRide (native: fmi2Reset, then its model made anew from the parameters) and
    SeatedHuman, both reused: a ride after another ride equals the ride on new instances."""
    vehicle, occupant = str(project_fmus["vehicle"]), str(project_fmus["occupant"])
    first = RideCase(road_class="D", speed_m_s=25.0, duration_s=1.0, seed=5, contact_model="FE",
                     occupant_parameters={"posture": "slouched"})
    second = RideCase(road_class="B", speed_m_s=15.0, duration_s=1.0, seed=1)
    fresh = run_ride(vehicle, occupant, second)
    with InstancePool() as pool:
        run_ride(vehicle, occupant, first, pool=pool)
        reused = run_ride(vehicle, occupant, second, pool=pool)
        assert pool.counts == {"extractions": 2, "instantiations": 2, "resets": 2, "freed": 0}
    assert _same_bits(reused, fresh)
    assert np.ptp(fresh["seat.a_z"]) > 0 and np.ptp(fresh["head.a_z"]) > 0


def test_pool_keys_fmus_by_content_and_cleans_up(occupant, tmp_path, fresh_b):
    copy = tmp_path / "elsewhere" / "Renamed.fmu"
    copy.parent.mkdir()
    shutil.copy(occupant, copy)
    with pytest.raises(ValueError, match="not an existing folder"):
        InstancePool(tmp_path / "extract")
    (tmp_path / "extract").mkdir()
    pool = InstancePool(tmp_path / "extract")
    assert pool.describe(copy)[0] == pool.describe(occupant)[0]
    run_lab_fmu(occupant, CASE_B, pool=pool)
    assert _same_bits(run_lab_fmu(copy, CASE_B, pool=pool), fresh_b)  # the same instance
    assert pool.counts["extractions"] == 1 and pool.counts["resets"] == 1
    # another instance name is another instance, from the same extraction
    with CoSimulation({"other": copy}, 1e-3, pool=pool, record=["other.head.a_z"]) as sim:
        assert np.all(abs(sim.run(0.01)["other.head.a_z"]) < 0.01)  # at rest, zero input
    assert pool.counts["extractions"] == 1 and pool.counts["instantiations"] == 2
    assert len(list((tmp_path / "extract").iterdir())) == 1
    pool.close()
    assert list((tmp_path / "extract").iterdir()) == []  # extraction removed
    assert pool.counts["freed"] == 2
    with pytest.raises(ValueError, match="closed"):
        CoSimulation({"occupant": occupant}, 1e-3, pool=pool)
    with pytest.raises(ValueError, match="InstancePool"):
        CoSimulation({"occupant": occupant}, 1e-3, pool="not a pool")


def test_closing_the_pool_during_a_run_frees_that_instance_after_it(occupant, tmp_path):
    pool = InstancePool(tmp_path)
    with CoSimulation({"occupant": occupant}, 1e-3, pool=pool, record=["occupant.head.a_z"]) \
            as sim:
        sim._instantiate(0.01)  # instance taken from the pool, as in the middle of a run
        pool.close()
        assert len(list(tmp_path.iterdir())) == 1  # still in use: its files stay
    assert pool.counts["freed"] == 1 and pool.idle() == 0
    assert list(tmp_path.iterdir()) == []
