"""The lab transmissibility test through SeatedHuman.fmu: random 0.1-12 Hz, 0.3 m/s2 rms.

    python examples/lab_transmissibility.py [--axis z] [--duration 60]
"""

from __future__ import annotations

import argparse

from seatmodel.analysis import peak, transmissibility
from seatmodel.studies import LAB_FS_HZ, LabRun, run_lab_fmu


def lab(fmu: str = "build/fmu/SeatedHuman.fmu", *, axis: str = "z", duration: float = 60.0,
        contact_model: str = "MB_shear") -> dict[str, tuple[float, float]]:
    """Seat-to-pelvis/trunk/head transmissibility peaks (frequency Hz, gain) along ``axis``."""
    run = run_lab_fmu(fmu, LabRun(contact_model, axis, duration))
    out = {}
    for seg in ("pelvis", "trunk", "head"):
        f, h, _ = transmissibility(run[f"seat.a_{axis}"], run[f"{seg}.a_{axis}"], LAB_FS_HZ)
        out[seg] = peak(f, h, (0.5, 12.0))
    return out


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu")
    p.add_argument("--axis", default="z", choices=["x", "y", "z"])
    p.add_argument("--duration", type=float, default=60.0)
    a = p.parse_args()
    for seg, (f, g) in lab(a.fmu, axis=a.axis, duration=a.duration).items():
        print(f"seat -> {seg}: peak {g:.2f} at {f:.2f} Hz")
