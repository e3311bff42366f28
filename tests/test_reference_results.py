"""Cross-check reference results: the built FMU in fmpy and in ecos against the shipped
reference cases (seatmodel/data/fmu_reference, written by ``python -m seatmodel.fmu.reference``).

Tolerances: fmpy reads doubles, so the FMU must match the reference (from seatmodel.simulate)
within 1e-9 (absolute, per output, relative to 1 or the output's range if larger); ecos prints
6 decimals in its CSV, so there the tolerance is 2e-6 of the output's magnitude (at least 1),
and only the default contact model can be compared (ecos 0.7 cannot set Enumeration
parameters).
"""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
from fmpy import read_csv, simulate_fmu

from seatmodel.fmu.reference import CONTACT_MODELS as MODELS, reference_dir
from seatmodel.interface import enum_value

REF = reference_dir()
pytestmark = pytest.mark.integration


def _ref(cm):
    d = REF / f"SeatedHuman_{cm}"
    return read_csv(str(d / "SeatedHuman_in.csv")), read_csv(str(d / "SeatedHuman_ref.csv"))


@pytest.mark.parametrize("cm", MODELS)
def test_fmpy_matches_reference(project_fmus, cm):
    inp, ref = _ref(cm)
    names = [n for n in ref.dtype.names if n != "time"]
    res = simulate_fmu(str(project_fmus["occupant"]), start_time=0.0, stop_time=ref["time"][-1],
                       step_size=1e-3, output_interval=1e-3, input=inp, output=names,
                       start_values={"contact_model": enum_value("ContactModel", cm)})
    assert len(res) == len(ref)
    for n in names:
        scale = max(1.0, float(np.ptp(ref[n])))
        assert np.max(np.abs(res[n] - ref[n])) < 1e-9 * scale, n


def test_ecos_matches_reference(project_fmus, tmp_path, ecos_exe):
    inp, ref = _ref("MB_shear")
    names = [n for n in ref.dtype.names if n != "time"]
    # ecos cannot feed an input file into an FMU: the reference input is replayed by the
    # SeatSignal FMU (native, seatmodel.fmu.helpers) connected to SeatedHuman in an SSP
    from seatmodel.cosim.ssp import write_ssp
    from seatmodel.fmu.helper_fmus import build_seat_signal

    signal_fmu = build_seat_signal(tmp_path, REF / "SeatedHuman_MB_shear" / "SeatedHuman_in.csv",
                                   platforms=["linux64"])
    ssp = write_ssp(tmp_path / "xcheck.ssp", {"signal": signal_fmu,
                                              "occupant": project_fmus["occupant"]},
                    stop_time=float(ref["time"][-1]))
    run = subprocess.run([ecos_exe, "simulate", "--path", str(ssp), "--stepSize", "0.001",
                          "--stopTime", str(ref["time"][-1]), "--noParallel"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600,
                         env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert run.returncode == 0, run.stdout + run.stderr
    with open(tmp_path / "xcheck.csv") as fh:
        header = [h.strip().split("[")[0].replace("::", ".") for h in fh.readline().split(",")]
    data = np.loadtxt(tmp_path / "xcheck.csv", delimiter=",", skiprows=1)
    col = {h: data[:, k] for k, h in enumerate(header)}
    n = len(col["time"])
    assert n >= len(ref) - 1
    for name in names:
        e = col[f"occupant.{name}"]
        scale = max(1.0, float(np.max(np.abs(ref[name]))))
        assert np.max(np.abs(e - ref[name][:n])) < 2e-6 * scale, name
