"""The full car's design search: front./rear. paths into its axles' LFDs, its objectives against the quarter car's,
a tiny NSGA-II run that finds a better design than the start, and the command line."""

import copy
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from airspring.io.errors import ConfigError
from airspring.io.quantities import load_toml
from airspring.vehicle.config import build_full_car, inline_lfds
from airspring.vehicle.design import get_value, parse_vary, set_value
from airspring.vehicle.optimize import evaluate_design, optimize
from airspring.vehicle.road import iso8608, write_road
from test_full_car_cli import _error_line

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "full_car.toml"
#: judder frequencies of the tiny runs (both wheel hops of the example lie between 8 and 25 Hz at 0.3 mm)
FREQS = [8.0, 12.0, 16.0, 25.0]


@pytest.fixture(scope="module")
def data():
    return inline_lfds(load_toml(CAR), CAR.parent, str(CAR))


def test_front_and_rear_paths_vary_one_axle_lfd(data):
    v = parse_vary("front.valve[0].area=1mm^2:12mm^2", data)
    assert (v.path, v.low, v.high, v.column) == ("front.valve[0].area", 1e-6, 1.2e-5, "front.valve[0].area_mm2")
    assert get_value(data, "front.valve[0].area") == pytest.approx(4e-6, rel=1e-15)
    assert get_value(data, "rear.chamber[lower].volume") == pytest.approx(1.4e-3, rel=1e-15)
    changed = set_value(data, "rear.chamber[lower].volume", 2.0e-3)
    car, base = build_full_car(changed), build_full_car(data)
    assert car.rear.lfd.chambers[1].volume == pytest.approx(2.0e-3, rel=1e-15)
    assert car.front.lfd == base.front.lfd  # the front axle is untouched
    assert (
        get_value(set_value(data, "vehicle.rear.anti_roll_stiffness", 4e4), "vehicle.rear.anti_roll_stiffness") == 4e4
    )
    assert (
        data["vehicle"]["rear"]["lfd"]["chamber"][1]["volume"]
        != changed["vehicle"]["rear"]["lfd"]["chamber"][1]["volume"]
    )  # a copy: the base stays as it was


@pytest.mark.parametrize(
    "path, message",
    [
        ("valve[0].area", "front.valve[0].area"),  # a full car's path names its axle
        ("front.valve[3].area", "index 3 out of range"),
        ("vehicle.front.trak", "did you mean 'track'"),
        ("vehicle.pitch_inertia", None),  # a body key of the full car: allowed
    ],
)
def test_full_car_paths_are_named_in_errors(data, path, message):
    if message is None:
        assert get_value(data, path) == pytest.approx(2500.0)
        return
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace(".", r"\.")):
        get_value(data, path)


def test_a_file_path_lfd_must_be_read_in_first():
    with pytest.raises(ConfigError, match="inline_lfds"):
        get_value(load_toml(CAR), "front.valve[0].area")


def test_decoupled_full_car_objectives_are_the_quarter_cars(data):
    # I_pitch = M a b, no anti-roll bars, both tracks alike: the front corner is exactly the quarter car of body
    # mass M b / (2 L) on the front LFD (tests/test_full_car.py), so its road holding and judder are the
    # quarter car's. Measured: road holding 2.5e-7 apart (two rides at rtol 1e-6, different state vectors), the
    # judder peak 7e-9 (the shootings' residuals, tolerance 3e-7); 2e-6 and 1e-6 asserted
    M, a, L = 1700.0, 1.3, 2.9
    b = L - a
    dec = copy.deepcopy(data)
    dec["vehicle"]["pitch_inertia"] = f"{M * a * b!r} kg*m^2"
    for axle in ("front", "rear"):
        dec["vehicle"][axle]["anti_roll_stiffness"] = "0 N/m"
    quarter = copy.deepcopy(data["vehicle"]["front"]["lfd"])
    front = data["vehicle"]["front"]
    quarter["vehicle"] = {
        "body_mass": f"{M * b / (2 * L)!r} kg",
        **{k: front[k] for k in ("wheel_mass", "tire_stiffness", "tire_damping")},
    }
    road = iso8608("B", 40.0, seed=4)
    rf = evaluate_design(dec, ["road_holding_front", "judder_front"], road, 14.0, 3e-4, FREQS)
    rq = evaluate_design(quarter, ["road_holding", "judder"], road, 14.0, 3e-4, FREQS)
    assert rf["valid"] and rq["valid"], (rf["note"], rq["note"])
    assert rf["road_holding_front_wheel_load_ratio_rms_max"] == pytest.approx(
        rq["road_holding_wheel_load_ratio_rms"], rel=2e-6
    )
    assert rf["judder_front_wheel_load_ratio_max"] == pytest.approx(rq["judder_wheel_load_ratio_max"], rel=1e-6)


def test_a_tiny_search_finds_a_design_better_than_the_start(data):
    # the example's valves (4 mm^2 front, 3 mm^2 rear) are small for its wheel hop at 0.3 mm: measured, larger
    # ones lower the seat comfort and the judder peak together; a 4 x 2 search must find a design that
    # dominates the start (the start: 1.24 m/s^2 and 0.112 on a 40 m class B road at 50 km/h)
    variables = [
        parse_vary("front.valve[0].area=1mm^2:12mm^2", data),
        parse_vary("rear.valve[0].area=1mm^2:12mm^2", data),
    ]
    r = optimize(
        data,
        variables,
        iso8608("B", 40.0, seed=4, tracks=2),
        50 / 3.6,
        population=4,
        generations=2,
        judder_frequencies=FREQS,
        seat=(0.3, 0.4),
        workers=1,
        progress=False,
        seed=1,
    )
    ev = r.evaluations
    cols = ["comfort_seat_wk_rms_m_s2", "judder_wheel_load_ratio_max"]
    assert len(ev) == 8 and ev["valid"].all(), ev["note"].tolist()
    assert ev.loc[0, "front.valve[0].area_mm2"] == pytest.approx(4.0) and ev.loc[
        0, "rear.valve[0].area_mm2"
    ] == pytest.approx(3.0)
    start = ev.loc[0, cols].to_numpy(float)
    p = r.pareto[cols].to_numpy(float)
    assert np.any(np.all(p < start, axis=1)), (start, p)
    # a chosen design is a whole full car: its LFDs are tables, it builds, and its valve is the design's
    knee = r.chosen()["knee"]
    car = build_full_car(tomllib.loads(r.to_toml(knee)))
    assert car.front.lfd.valves[0].area == pytest.approx(knee["front.valve[0].area_mm2"] * 1e-6, rel=1e-5)


@pytest.fixture
def road(tmp_path):
    path = tmp_path / "road.csv"
    write_road(iso8608("B", 30.0, seed=4, tracks=2), path)
    return path


def test_vehicle_optimize_of_a_full_car_writes_designs_that_stand_alone(cli, road, tmp_path):
    out = tmp_path / "opt"
    r = cli(
        "vehicle",
        "optimize",
        CAR,
        "--vary",
        "front.valve[0].area=2mm^2:8mm^2",
        "--road",
        road,
        "--speed",
        50,
        "--population",
        2,
        "--generations",
        1,
        "--judder-points",
        2,
        "--objective",
        "total_vibration",
        "--objective",
        "road_holding_rear",
        "--seat",
        "0.3,0.4",
        "--workers",
        1,
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["designs_evaluated"] == 2 and s["objectives"] == ["total_vibration", "road_holding_rear"]
    knee = out / "knee.toml"
    moved = tmp_path / "elsewhere" / "knee.toml"  # no file beside it: the LFDs are in it
    moved.parent.mkdir()
    moved.write_text(knee.read_text())
    r = cli("vehicle", "response", moved, "-a", 0.3, "-f", 10, "--speed", 50, "--workers", 1)
    assert r.exit_code == 0, r.stderr


@pytest.mark.parametrize(
    "args, option",
    [
        (("--vary", "valve[0].area=2mm^2:8mm^2"), "front.valve[0].area"),
        (
            ("--vary", "front.valve[0].area=2mm^2:8mm^2", "--objective", "comfort", "--objective", "judder_middle"),
            "--objective",
        ),
        (("--vary", "front.valve[0].area=2mm^2:8mm^2", "--seat", "0.3"), "--seat"),
        (("--vary", "rear.chamber[middle].volume=1L:2L"), "rear.chamber[middle].volume"),
    ],
)
def test_bad_full_car_optimize_options_are_named(cli, road, tmp_path, args, option):
    out = tmp_path / "opt"
    line = _error_line(cli("vehicle", "optimize", CAR, *args, "--road", road, "--speed", 50, "--out", out))
    assert option in line and not out.exists()
