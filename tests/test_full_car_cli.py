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
    write_road(iso8608("B", 40.0, seed=4, tracks=2), path)  # a synthetic two-track road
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
    assert s["roll_accel_rms_rad_s2"] > 0  # two tracks unlike: the body rolls
    df = pd.read_csv(out / "ride.csv")
    assert {"time_s", "heave_mm", "roll_mrad", "seat_accel_m_s2", "tire_force_rr_n", "stroke_fl_mm"} <= set(df)


def test_a_full_car_response_has_the_body_and_every_corner(cli, tmp_path):
    out = tmp_path / "resp"
    r = cli("vehicle", "response", CAR, "-a", 1, "-f", 3, "-f", 12, "--speed", 60, "--tracks", "opposite", "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "response.csv")
    assert list(df.columns[: len(FULL_RESPONSE_COLUMNS)]) == list(FULL_RESPONSE_COLUMNS)
    assert df["converged"].all() and (df["body_roll_gain_rad_per_m"] > 0).all()
    assert (df["body_heave_gain"] < 1e-6).all()  # opposite tracks: roll without heave


@pytest.mark.parametrize(
    "args, option",
    [
        ((CAR, "-a", 1, "-f", 2, "--speed", 60, "--tracks", "sideways"), "--tracks"),
        ((CAR, "-a", 1, "-f", 2), "--speed"),
        ((QUARTER, "-a", 1, "-f", 2, "--tracks", "parallel"), "--tracks"),
        ((QUARTER, "-a", 1, "-f", 2, "--speed", 60), "--speed"),
    ],
)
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


def _bad_car(tmp_path, old, new):
    """examples/full_car.toml with one line changed, beside copies of its LFD files."""
    import shutil

    for f in ("full_car_front_lfd.toml", "full_car_rear_lfd.toml"):
        shutil.copy(ROOT / "examples" / f, tmp_path / f)
    text = CAR.read_text()
    assert old in text
    path = tmp_path / "car.toml"
    path.write_text(text.replace(old, new, 1))
    (tmp_path / "a_directory").mkdir()
    (tmp_path / "broken.toml").write_text("name = \n[[chamber")
    return path


BAD_CARS = [
    (('lfd = "full_car_front_lfd.toml"', 'lfd = "missing_lfd.toml"'), "vehicle.front.lfd"),
    (('lfd = "full_car_front_lfd.toml"', 'lfd = "a_directory"'), "vehicle.front.lfd"),  # unreadable
    (('lfd = "full_car_rear_lfd.toml"', 'lfd = "broken.toml"'), "vehicle.rear.lfd"),  # not TOML
    (('pitch_inertia = "2500 kg*m^2"', 'pitch_inertia = "-2500 kg*m^2"'), "vehicle.pitch_inertia"),
    (('roll_inertia = "600 kg*m^2"', 'roll_inertia = "-600 kg*m^2"'), "vehicle.roll_inertia"),
    (('cg_to_front_axle = "1.3 m"', 'cg_to_front_axle = "3.1 m"'), "vehicle.cg_to_front_axle"),  # behind the rear
    (('cg_to_front_axle = "1.3 m"', 'cg_to_front_axle = "-0.2 m"'), "vehicle.cg_to_front_axle"),  # ahead of the front
    (('track = "1.62 m"', 'track = "0 m"'), "vehicle.front.track"),
]


@pytest.mark.parametrize("command", ["ride", "response", "optimize"])
@pytest.mark.parametrize("change, key", BAD_CARS)
def test_a_bad_full_car_is_one_error_line_naming_its_key_and_nothing_written(cli, road, tmp_path, command, change, key):
    config = _bad_car(tmp_path, *change)
    out = tmp_path / "out"
    args = {
        "ride": ("--road", road, "--speed", 50),
        "response": ("-a", 1, "-f", 2, "--speed", 50),
        "optimize": ("--vary", "front.valve[0].area=2mm^2:8mm^2", "--road", road, "--speed", 50),
    }[command]
    line = _error_line(cli("vehicle", command, config, *args, "--out", out))
    assert key in line and not out.exists()


@pytest.mark.parametrize("tracks, one_track", [("opposite", True), ("opposite", False), ("sideways", True)])
def test_a_ride_names_a_bad_tracks_option_and_writes_nothing(cli, road, tmp_path, tracks, one_track):
    path = road
    if one_track:
        path = tmp_path / "one.csv"
        write_road(iso8608("B", 30.0, seed=4), path)
    out = tmp_path / "ride"
    line = _error_line(cli("vehicle", "ride", CAR, "--road", path, "--speed", 50, "--tracks", tracks, "--out", out))
    assert f"--tracks {tracks}" in line and not out.exists()
    if tracks == "opposite":
        assert ("one track" in line) == one_track


def test_a_full_car_rides_one_track_in_parallel_and_plots(cli, tmp_path):
    path = tmp_path / "one.csv"
    write_road(iso8608("B", 20.0, seed=4), path)
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", CAR, "--road", path, "--speed", 50, "--tracks", "parallel", "--out", out)
    assert r.exit_code == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["tracks"] == "parallel" and s["roll_accel_rms_rad_s2"] < 1e-9  # both sides alike: no roll
    assert (out / "ride_psd.png").stat().st_size > 10_000


def test_a_full_car_response_runs_on_workers_and_plots(cli, tmp_path):
    out = tmp_path / "resp"
    r = cli(
        "vehicle",
        "response",
        CAR,
        "-a",
        0.3,
        "-f",
        8,
        "-f",
        16,
        "--speed",
        50,
        "--workers",
        2,
        "--down",
        "--cycles",
        2,
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "response.csv")
    assert list(df["frequency_hz"]) == [8, 16] and df["converged"].all()  # rows in the order given
    assert (out / "response.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "args, option",
    [
        (("--workers", 0), "--workers"),
        (("--workers", 2, "--scheduler", "tcp://localhost:1"), "--scheduler"),
        (("--cycles", -1), "--cycles"),
    ],
)
def test_bad_full_car_response_executor_options_are_named(cli, tmp_path, args, option):
    out = tmp_path / "resp"
    line = _error_line(cli("vehicle", "response", CAR, "-a", 1, "-f", 2, "--speed", 50, *args, "--out", out))
    assert option in line and not out.exists()
