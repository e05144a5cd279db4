"""The full car on the command line: vehicle ride and vehicle response of a kind = "full" configuration."""
import json
from pathlib import Path

import pandas as pd
import pytest

from airspring.vehicle.full_response import FULL_RESPONSE_COLUMNS
from airspring.vehicle.road import iso8608, write_road

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "full_car.toml"
QUARTER = ROOT / "examples" / "quarter_car.toml"


@pytest.fixture
def road(tmp_path):
    path = tmp_path / "road.csv"
    write_road(iso8608("B", 40.0, seed=4, tracks=2), path)       # a synthetic two-track road
    return path


def _error_line(r):
    lines = [line for line in r.stderr.splitlines() if line.startswith("error:")]
    assert r.exit_code == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


def test_a_full_car_rides_both_tracks_and_writes_its_files(cli, road, tmp_path):
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", CAR, "--road", road, "--speed", 50, "--seat", "0.3,0.4", "--out", out)
    assert r.exit_code == 0, r.stderr
    assert "total vibration value" in r.stdout and "rr: wheel load ratio rms" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert (s["seat_x_m"], s["seat_y_m"]) == (0.3, 0.4)
    assert s["roll_accel_rms_rad_s2"] > 0                      # two tracks unlike: the body rolls
    df = pd.read_csv(out / "ride.csv")
    assert {"time_s", "heave_mm", "roll_mrad", "seat_accel_m_s2", "tire_force_rr_n", "stroke_fl_mm"} <= set(df)


def test_a_full_car_response_has_the_body_and_every_corner(cli, tmp_path):
    out = tmp_path / "resp"
    r = cli("vehicle", "response", CAR, "-a", 1, "-f", 3, "-f", 12, "--speed", 60, "--tracks", "opposite",
            "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "response.csv")
    assert list(df.columns[:len(FULL_RESPONSE_COLUMNS)]) == list(FULL_RESPONSE_COLUMNS)
    assert df["converged"].all() and (df["body_roll_gain_rad_per_m"] > 0).all()
    assert (df["body_heave_gain"] < 1e-6).all()                # opposite tracks: roll without heave


@pytest.mark.parametrize("args, option", [
    ((CAR, "-a", 1, "-f", 2, "--speed", 60, "--tracks", "sideways"), "--tracks"),
    ((CAR, "-a", 1, "-f", 2), "--speed"),
    ((QUARTER, "-a", 1, "-f", 2, "--tracks", "parallel"), "--tracks"),
    ((QUARTER, "-a", 1, "-f", 2, "--speed", 60), "--speed"),
])
def test_bad_response_options_name_the_option(cli, args, option):
    assert option in _error_line(cli("vehicle", "response", *args))


@pytest.mark.parametrize("seat", ["1", "a,b", "nan,0"])
def test_a_bad_seat_point_is_named(cli, road, tmp_path, seat):
    out = tmp_path / "o"
    line = _error_line(cli("vehicle", "ride", CAR, "--road", road, "--speed", 50, "--seat", seat, "--out", out))
    assert "--seat" in line and not out.exists()


def test_a_seat_point_on_a_quarter_car_is_named(cli, road):
    assert "--seat" in _error_line(cli("vehicle", "ride", QUARTER, "--road", road, "--speed", 50, "--seat", "0,0"))


@pytest.mark.parametrize("command", [("check",), ("harmonic", "-a", 1, "-f", 2)])
def test_an_lfd_command_on_a_full_car_names_where_its_lfds_are(cli, command):
    line = _error_line(cli(command[0], CAR, *command[1:]))
    assert "vehicle.kind" in line and "vehicle.front.lfd" in line
