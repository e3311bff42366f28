"""The seatmodel command: every subcommand writes its CSV, PNG and summary (short runs)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from seatmodel.cli import build_parser, main


def _png_ok(path):
    data = path.read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for cmd in ("simulate", "transmissibility", "compare-contacts", "ride", "render"):
        assert cmd in text
    for cmd in ("simulate", "transmissibility", "compare-contacts", "ride"):
        args = build_parser().parse_args([cmd, "--out", "x"])
        assert args.duration == 60.0  # the reference experiments' 60 s


def test_simulate(tmp_path):
    assert main(["simulate", "--out", str(tmp_path), "--duration", "3", "--axis", "x"]) == 0
    rows = list(csv.reader(open(tmp_path / "result.csv")))
    assert rows[0][0] == "time" and "head.a_x" in rows[0] and len(rows) == 3002
    assert _png_ok(tmp_path / "simulate.png")
    assert "head.a_x" in (tmp_path / "summary.md").read_text()


@pytest.mark.integration
def test_compare_contacts_short(tmp_path, project_fmus):
    code = main(["compare-contacts", "--out", str(tmp_path), "--duration", "4",
                 "--fmu", str(project_fmus["occupant"]), "--no-progress"])
    assert code == 0
    for ax in "xyz":
        assert _png_ok(tmp_path / f"transmissibility_{ax}.png")
    rows = list(csv.DictReader(open(tmp_path / "transmissibility.csv")))
    combos = {(r["contact_model"], r["excitation_axis"]) for r in rows}
    assert combos == {(m, a) for m in ("MB_friction", "MB_shear", "FE") for a in "xyz"}
    cost = {r["contact_model"]: float(r["us_per_1ms_step"])
            for r in csv.DictReader(open(tmp_path / "compute_time.csv"))}
    assert set(cost) == {"MB_friction", "MB_shear", "FE"} and min(cost.values()) > 0
    summary = (tmp_path / "summary.md").read_text()
    assert "FE / MB_shear cost ratio" in summary and "real-time factor" in summary


@pytest.mark.integration
def test_ride_short(tmp_path, project_fmus):
    code = main(["ride", "--out", str(tmp_path), "--duration", "8", "--fmu",
                 str(project_fmus["occupant"]), "--vehicle-fmu", str(project_fmus["vehicle"]),
                 "--road-class", "D", "--no-progress"])
    assert code == 0
    two = list(csv.DictReader(open(tmp_path / "comfort_feedback.csv")))
    one = list(csv.DictReader(open(tmp_path / "comfort_no_feedback.csv")))
    positions = {r["position"] for r in two}
    assert {"seat", "backrest", "head"} <= positions
    def seat_z(rows):
        return next(float(r["a_w"]) for r in rows if r["position"] == "seat" and r["axis"] == "z")
    assert seat_z(two) > 0.05 and seat_z(one) > 0.05
    assert seat_z(two) != pytest.approx(seat_z(one), rel=1e-6)  # feedback changes the ride
    assert _png_ok(tmp_path / "ride.png") and _png_ok(tmp_path / "comfort.png")
    data = np.loadtxt(tmp_path / "ride.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 8001 and np.all(np.isfinite(data))
