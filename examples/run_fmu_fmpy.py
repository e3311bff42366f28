"""Run SeatedHuman.fmu with fmpy on a seat acceleration signal; plot head and trunk.

    python examples/run_fmu_fmpy.py [--fmu build/fmu/SeatedHuman.fmu] [--duration 10]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from seatmodel.interface import enum_value
from seatmodel.studies import LabRun

INPUTS = ("seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x", "seat.alpha_y", "seat.alpha_z")


def run(fmu: str | Path = "build/fmu/SeatedHuman.fmu", *, duration: float = 10.0,
        contact_model: str = "MB_shear", axis: str = "z", show_plot: bool = True,
        plot_path: str | Path | None = None) -> np.ndarray:
    """Simulate ``duration`` s of the lab signal along ``axis``; returns fmpy's result."""
    t, acc = LabRun(contact_model, axis, duration).record()
    signal = np.zeros(t.size, dtype=[("time", "f8")] + [(name, "f8") for name in INPUTS])
    signal["time"] = t
    for k, name in enumerate(INPUTS):
        signal[name] = acc[:, k]
    outputs = [f"{seg}.a_{a}" for seg in ("head", "trunk") for a in "xyz"] + ["seat.F_z"]
    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=duration, step_size=1e-3,
                          output_interval=1e-3, input=signal, output=outputs,
                          start_values={"contact_model": enum_value("ContactModel",
                                                                    contact_model)})
    if show_plot or plot_path:
        import matplotlib
        if not show_plot:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 1, sharex=True, figsize=(9, 5))
        ax[0].plot(signal["time"], signal[f"seat.a_{axis}"], lw=0.5, label=f"seat.a_{axis}")
        ax[0].plot(result["time"], result[f"head.a_{axis}"], lw=0.5, label=f"head.a_{axis}")
        ax[0].legend()
        ax[1].plot(result["time"], result[f"trunk.a_{axis}"], lw=0.5, label=f"trunk.a_{axis}")
        ax[1].set_xlabel("time (s)")
        ax[1].legend()
        ax[0].set_ylabel("m/s2")
        ax[1].set_ylabel("m/s2")
        if plot_path:
            fig.savefig(plot_path)
        if show_plot:
            plt.show()
        plt.close(fig)
    return result


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu")
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--contact-model", default="MB_shear")
    a = p.parse_args()
    run(a.fmu, duration=a.duration, contact_model=a.contact_model)
