"""SSP 1.0 export/import, and the exported package run in ecos against the harness."""

from __future__ import annotations

import subprocess
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from seatmodel.cosim.ssp import NS, read_ssp, simulate_ssp, write_ssp
from seatmodel.interface import G_STANDARD

pytestmark = pytest.mark.integration

PARAMS = {"vehicle": {"vehicle.speed": 15.0, "road.seed": 3, "seat.F_static_z": -80 * G_STANDARD},
          "occupant": {"body.mass": 80.0}}


@pytest.mark.parametrize("ssv_files", [False, True])
def test_write_read_round_trip(fmus, tmp_path, ssv_files):
    ssp = write_ssp(tmp_path / "s.ssp", {"vehicle": fmus["vehicle"], "occupant": fmus["occupant"]},
                    parameters={**PARAMS, "vehicle": {**PARAMS["vehicle"], "road.class": "D"}},
                    stop_time=3.0, ssv_files=ssv_files)
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    assert {"SystemStructure.ssd", "resources/VehicleRide.fmu",
            "resources/RigidOccupant.fmu"} <= names
    assert ("resources/vehicle.ssv" in names) == ssv_files
    assert root.get("version") == "1.0"
    assert len(root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)) == 12
    system = read_ssp(ssp, tmp_path / "x")
    assert system.stop_time == 3.0 and set(system.fmus) == {"vehicle", "occupant"}
    assert ("vehicle.seat.a_z", "occupant.seat.a_z") in system.connections
    assert ("occupant.seat.M_y", "vehicle.seat.M_y") in system.connections
    p = system.parameters()
    assert p["vehicle"] == {"vehicle.speed": 15.0, "road.seed": 3,
                            "seat.F_static_z": -80 * G_STANDARD, "road.class": 4}
    assert p["occupant"] == {"body.mass": 80.0}


def test_write_rejects_bad_connection(fmus, tmp_path):
    with pytest.raises(ValueError, match="unit mismatch"):
        write_ssp(tmp_path / "bad.ssp", {"vehicle": fmus["vehicle"], "occupant": fmus["occupant"]},
                  connections=[("vehicle.seat.a_z", "occupant.seat.alpha_y")])
    assert not (tmp_path / "bad.ssp").exists()


def _read_ecos_csv(path):
    with open(path) as f:
        header = [h.strip() for h in f.readline().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    cols = {}
    for k, h in enumerate(header):
        cols[h.split("[")[0].replace("::", ".")] = data[:, k]
    return cols


def test_ssp_runs_in_ecos_like_the_harness(fmus, tmp_path, ecos_exe):
    # road.class is not set here: ecos 0.7 registers no Enumeration variables (it warns
    # "No variable named 'road.class' of type int") so it would keep the default anyway.
    ssp = write_ssp(tmp_path / "ride.ssp", {"vehicle": fmus["vehicle"],
                                            "occupant": fmus["occupant"]},
                    parameters=PARAMS, stop_time=2.0)
    run = subprocess.run([ecos_exe, "simulate", "--path", str(ssp), "--stepSize", "0.001",
                          "--stopTime", "2", "--parameterSet", "default", "--noParallel"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    e = _read_ecos_csv(tmp_path / "ride.csv")
    h = simulate_ssp(ssp, 0.001, method="jacobi", isolated=True,
                     record=["vehicle.seat.a_z", "vehicle.seat.alpha_y", "occupant.seat.F_z"])
    assert len(e["time"]) == len(h)
    assert np.allclose(e["time"], h["time"], atol=1e-9)
    # parameters reached the FMUs in ecos: 80 kg occupant, 15 m/s
    assert e["occupant.seat.F_z"][0] == pytest.approx(-80 * G_STANDARD, abs=1e-5)
    assert np.std(e["vehicle.seat.a_z"]) > 0.1
    # ecos steps Jacobi, as the harness here; its CSV has 6 decimals, so the tolerance is
    # the print quantisation (5e-7) plus a little
    for name in ("vehicle.seat.a_z", "vehicle.seat.alpha_y", "occupant.seat.F_z"):
        assert np.max(abs(e[name] - h[name])) < 2e-6, name


def test_ssp_vehicle_with_seated_human_runs_in_ecos(project_fmus, tmp_path, ecos_exe):
    """The product case: VehicleRide + SeatedHuman exported as SSP, run in ecos and in the
    harness (both Jacobi). Tolerance: ecos prints 6 decimals; 1e-5 covers the printing."""
    params = {"vehicle": {"vehicle.speed": 20.0, "road.seed": 3}, "occupant": {"body.mass": 75.0}}
    ssp = write_ssp(tmp_path / "ride_human.ssp", {"vehicle": project_fmus["vehicle"],
                                                  "occupant": project_fmus["occupant"]},
                    parameters=params, stop_time=1.0)
    run = subprocess.run([ecos_exe, "simulate", "--path", str(ssp), "--stepSize", "0.001",
                          "--stopTime", "1", "--parameterSet", "default", "--noParallel"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600,
                         env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert run.returncode == 0, run.stdout + run.stderr
    e = _read_ecos_csv(tmp_path / "ride_human.csv")
    names = ["vehicle.seat.a_z", "occupant.head.a_z", "occupant.seat.F_z"]
    h = simulate_ssp(ssp, 0.001, method="jacobi", record=names)
    # ecos may stop one row short of the harness (it leaves out t = stop_time)
    n = len(e["time"])
    assert n >= len(h) - 1 and np.allclose(e["time"], h["time"][:n], atol=1e-9)
    h = h[:n]
    assert e["occupant.seat.F_z"][0] == pytest.approx(-75 * G_STANDARD, rel=1e-3)
    assert np.std(e["occupant.head.a_z"]) > 0.01
    for name in names:
        assert np.max(abs(e[name] - h[name])) < 1e-5 * max(1.0, np.max(abs(h[name]))), name
