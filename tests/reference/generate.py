"""Regenerate the cross-check reference results of SeatedHuman.fmu (FMI cross-check layout).

    python tests/reference/generate.py

For each contact model, ``SeatedHuman_<model>/`` holds ``SeatedHuman_in.csv`` (time and the six
seat inputs), ``SeatedHuman_ref.csv`` (time and a set of outputs) and ``SeatedHuman_ref.opt``
(start, stop, step, tolerance). The references come from ``seatmodel.simulate``; the test
``tests/test_reference_results.py`` runs the built FMU in fmpy and in ecos and compares. Run
this again, and commit the files, whenever the model or its shipped calibration changes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from seatmodel.excitation import random_noise
from seatmodel.interface import INPUT_NAMES
from seatmodel.simulator import simulate

HERE = Path(__file__).resolve().parent
STOP_S, STEP_S = 1.0, 0.001
OUTPUTS = ("pelvis.a_x", "pelvis.a_z", "trunk.a_x", "head.a_x", "head.a_z", "knee_l.a_z",
           "head.omega_y", "trunk.r_y", "head.d_z", "seat.F_x", "seat.F_z", "seat.M_y",
           "contact.backrest.F_x")


def reference_input() -> tuple[np.ndarray, np.ndarray]:
    n = int(round(STOP_S / STEP_S)) + 1
    t = np.arange(n) * STEP_S
    acc = np.zeros((n, 6))
    acc[:, 0] = random_noise(STOP_S + STEP_S, 1 / STEP_S, band=(0.5, 12.0), rms=0.4, seed=11)[:n]
    acc[:, 2] = 0.5 * np.sin(2 * np.pi * 3.0 * t)
    acc[:, 4] = 0.05 * np.sin(2 * np.pi * 1.5 * t)
    return t, acc


def main() -> None:
    t, acc = reference_input()
    for cm in ("MB_friction", "MB_shear", "FE"):
        d = HERE / f"SeatedHuman_{cm}"
        d.mkdir(exist_ok=True)
        r = simulate(t, acc, cm)
        header = "time," + ",".join(INPUT_NAMES)
        np.savetxt(d / "SeatedHuman_in.csv", np.column_stack([t, acc]), delimiter=",",
                   header=header, comments="", fmt="%.17g")
        np.savetxt(d / "SeatedHuman_ref.csv", np.column_stack([t] + [r[o] for o in OUTPUTS]),
                   delimiter=",", header="time," + ",".join(OUTPUTS), comments="", fmt="%.17g")
        (d / "SeatedHuman_ref.opt").write_text(
            f"StartTime, 0.0\nStopTime, {STOP_S}\nStepSize, {STEP_S}\nRelTol, 1e-9\n"
            f"Parameters, contact_model={cm}\n")
        print(f"wrote {d}")


if __name__ == "__main__":
    main()
