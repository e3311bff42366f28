"""Couple a user's own Python FMU (a measured seat-motion player) with SeatedHuman.fmu.

``examples/SeatMotionPlayer.py`` is a pythonfmu model that plays a recorded seat
acceleration table; :func:`build_player` turns it into ``SeatMotionPlayer.fmu`` with
pythonfmu's own build tool (``pythonfmu build``), and :func:`couple` runs it with
SeatedHuman.fmu through the project's harness (:class:`seatmodel.cosim.harness.CoSimulation`:
the player's ``seat.a_*``/``seat.alpha_*`` outputs join SeatedHuman's inputs of the same
names). Both instances see the outputs of t_k when they step from t_k (Jacobi), so
SeatedHuman gets sample k over [t_k, t_k+1), exactly as ``seatmodel.simulate`` of the same
record.

    python examples/couple_measured_seat_motion.py --fmu build/fmu/SeatedHuman.fmu \\
        --record my_seat_motion.csv --out build/measured

Without ``--record`` a 5 s wide-band vertical record stands in for a measurement. The
player FMU needs the Python that built it (with numpy) at run time; SeatedHuman.fmu does not.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from seatmodel.cosim.harness import CoSimulation
from seatmodel.interface import INPUT_NAMES  # SeatedHuman's six seat inputs, the table's columns

PLAYER_SCRIPT = Path(__file__).resolve().with_name("SeatMotionPlayer.py")


def write_record(path: str | Path, time: np.ndarray, seat_acc: np.ndarray) -> Path:
    """Write a seat-motion table: ``time`` (n,) in s and ``seat_acc`` (n, 6), columns
    a_x, a_y, a_z (m/s2), alpha_x, alpha_y, alpha_z (rad/s2); 17 digits, so the player
    reads back the very doubles."""
    path = Path(path)
    data = np.column_stack([np.asarray(time, dtype=float), np.asarray(seat_acc, dtype=float)])
    np.savetxt(path, data, fmt="%.17g", delimiter=",", header=",".join(("time",) + INPUT_NAMES),
               comments="")
    return path


def build_player(record_csv: str | Path, out_dir: str | Path) -> Path:
    """Build ``out_dir/SeatMotionPlayer.fmu`` playing ``record_csv`` with pythonfmu's own
    tool, run as ``python -m pythonfmu build`` by this Python (the one the FMU will need)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        record = Path(tmp) / "seat_motion.csv"  # the name the player reads in resources/
        shutil.copyfile(record_csv, record)
        res = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f",
                              str(PLAYER_SCRIPT), "-d", str(out_dir), "--no-external-tool",
                              str(record)], capture_output=True, text=True)
    fmu = out_dir / "SeatMotionPlayer.fmu"
    if res.returncode != 0 or not fmu.is_file():
        raise RuntimeError(f"pythonfmu build failed ({res.returncode}):\n{res.stdout}{res.stderr}")
    return fmu


def couple(human_fmu: str | Path, player_fmu: str | Path, stop_time: float, *,
           step_size: float = 0.001, contact_model: str = "MB_shear",
           show_plot: bool = False) -> np.ndarray:
    """Run the player and SeatedHuman from 0 to ``stop_time`` (s); return the harness result
    (``time``, then ``player.*`` and ``human.*`` outputs)."""
    with CoSimulation({"player": player_fmu, "human": human_fmu}, step_size,
                      parameters={"human": {"contact_model": contact_model}},
                      auto_connect=True, method="jacobi") as sim:
        res = sim.run(stop_time)
    if show_plot:  # seat-to-head vertical transmissibility of the coupled run
        import matplotlib.pyplot as plt

        from seatmodel.analysis import transmissibility
        from seatmodel.plotting import plot_transmissibility

        curve = transmissibility(res["player.seat.a_z"], res["human.head.a_z"], 1 / step_size)
        plot_transmissibility({"head.a_z / seat.a_z": curve})
        plt.show()
    return res


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", default="build/fmu/SeatedHuman.fmu", help="SeatedHuman.fmu")
    p.add_argument("--record", type=Path, default=None, help="seat-motion CSV (time + channels)")
    p.add_argument("--out", type=Path, default=Path("build/measured"))
    p.add_argument("--plot", action="store_true")
    args = p.parse_args(argv)
    record = args.record
    if record is None:
        from seatmodel.excitation import random_noise

        t = np.arange(5000) / 1000.0
        acc = np.zeros((t.size, 6))
        acc[:, 2] = random_noise(5.0, 1000.0, rms=0.5, seed=1)
        args.out.mkdir(parents=True, exist_ok=True)
        record = write_record(args.out / "seat_motion.csv", t, acc)
    player = build_player(record, args.out)
    stop = float(np.loadtxt(record, delimiter=",", skiprows=1, ndmin=2)[-1, 0])
    res = couple(args.fmu, player, stop, show_plot=args.plot)
    print(f"{player}: {len(res)} rows; rms head.a_z {np.std(res['human.head.a_z']):.3f} m/s2, "
          f"mean seat.F_z {np.mean(res['human.seat.F_z']):.1f} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
