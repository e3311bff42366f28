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


# ------------------------------------------------------------------ finding and building FMUs
@pytest.fixture
def fmu_dirs(tmp_path, monkeypatch):
    """A fake checkout and a user data folder; returns (checkout build/fmu, user fmu dir)."""
    from seatmodel.fmu import project

    checkout = tmp_path / "checkout"
    monkeypatch.setattr(project, "repo_root", lambda: checkout)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return checkout / "build" / "fmu", tmp_path / "data" / "seatmodel" / "fmu"


def _touch(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"PK")
    return path


def test_fmu_search_order_checkout_then_user_folder(fmu_dirs, monkeypatch):
    from seatmodel.fmu import project

    build, user = fmu_dirs
    assert project.fmu_search_dirs() == [build, user]
    assert project.default_fmu_dir() == build  # build-fmu writes where the search starts
    in_user = _touch(user / "SeatedHuman.fmu")
    assert project.find_fmu("SeatedHuman") == in_user
    in_build = _touch(build / "SeatedHuman.fmu")
    assert project.find_fmu("SeatedHuman") == in_build
    monkeypatch.setattr(project, "repo_root", lambda: None)  # an installed package
    assert project.fmu_search_dirs() == [user] and project.default_fmu_dir() == user
    assert project.find_fmu("SeatedHuman") == in_user


def test_command_without_fmu_says_in_one_line_how_to_build_it(fmu_dirs, tmp_path, capsys):
    build, user = fmu_dirs
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--out", str(tmp_path / "out")])
    assert str(exc.value) == (f"error: no SeatedHuman.fmu in {build} or {user}: build it with "
                              "'seatmodel build-fmu' (about a minute) or pass --fmu PATH")
    assert not build.exists() and not user.exists()  # nothing was built behind the user's back
    assert not (tmp_path / "out").exists()


def test_command_uses_found_fmu_and_says_which(fmu_dirs, monkeypatch, tmp_path, capsys):
    import seatmodel.validation

    build, user = fmu_dirs
    fmu = _touch(user / "SeatedHuman.fmu")
    seen = {}

    def fake_validate(path, out, **kw):
        seen["fmu"] = path
        out.mkdir(parents=True)
        (out / "summary.md").write_text("# ok\n")

    monkeypatch.setattr(seatmodel.validation, "validate", fake_validate)
    assert main(["validate", "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    assert seen["fmu"] == fmu
    assert f"using {fmu}" in capsys.readouterr().err


def test_build_fmu_without_compiler_fails_in_one_line(fmu_dirs, tmp_path, monkeypatch):
    empty = tmp_path / "no_tools"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    with pytest.raises(SystemExit) as exc:
        main(["build-fmu", "--out", str(tmp_path / "fmu")])
    assert str(exc.value) == ("error: gcc and objdump not found: building the FMUs needs a C "
                              "compiler and binutils (apt-get install gcc binutils)")
    assert not (tmp_path / "fmu").exists()


def test_build_fmu_default_out_is_the_first_search_folder(fmu_dirs, monkeypatch, capsys):
    from seatmodel.fmu import project

    build, _ = fmu_dirs
    calls = []
    monkeypatch.setattr(project, "build_fmus", lambda out, platforms=None: calls.append(
        (out, platforms)) or [out / "SeatedHuman.fmu", out / "VehicleRide.fmu"])
    assert main(["build-fmu", "--platforms", "linux64"]) == 0
    assert calls == [(build, ["linux64"])]
    assert capsys.readouterr().out.splitlines() == [
        f"built and validated {build / 'SeatedHuman.fmu'}",
        f"built and validated {build / 'VehicleRide.fmu'}"]
