"""A long drive of the quarter car: the heated gas lifts the body as its equation of state says; the CLI.

Where the body's load is carried at a pressure fixed by the load (p - p_a) A_T = W, the gas of the two chambers
(joined by the valve, so at one pressure on the slow time scale) fills the volume
V = V_0 - (A_1 + A_2) z = m R T / p: a mean temperature T above T_0 lifts the body by
Delta h = V_0 (T / T_0 - 1) / (A_1 + A_2) (the net displacement area of the reference LFD, 80 cm^2).
"""

import numpy as np
import pytest

import airspring as asp
from airspring.vehicle.duty import drive
from airspring.vehicle.road import repeated, sine


@pytest.fixture(scope="module")
def hot_drive():
    car = asp.load_quarter_car("examples/quarter_car.toml")
    return car, drive(car, asp.iso8608("C", 200.0, seed=1), 100 / 3.6, 120.0, every=30.0)


def test_the_heated_gas_lifts_the_body_by_its_equation_of_state(hot_drive):
    """The ride height change of the last window (the gas 60 K warmer after two minutes, the body 77 mm up)
    against V_0 (T/T_0 - 1)/(A_1 + A_2) with that window's mean gas temperature (the chambers' mean, weighted by
    their masses at rest): within 1 % (measured 0.2 %; the rest is the mean force of a nonlinear spring under
    an 8 mm rms stroke). The first window (its stroke 20 mm rms while the gas heats) reads 22 % lower: there the
    mean of V = m R T / p is not m R mean(T) / p, so it is not asserted."""
    car, r = hot_drive
    lfd = car.lfd
    v0 = sum(c.volume for c in lfd.chambers)
    net = sum(float(c.displacement_area(0.0)) for c in lfd.chambers)
    t_mean = r.mean_temperature @ (lfd.initial_masses() / lfd.initial_masses().sum())
    predicted = v0 * (t_mean / lfd.initial_temperature - 1.0) / net
    assert r.ride_height[-1] > 0.05 and t_mean[-1] - lfd.initial_temperature > 40  # a hot drive, not a flat one
    assert r.ride_height[-1] == pytest.approx(predicted[-1], rel=0.01)


def test_drive_columns_and_the_warming(hot_drive):
    _, r = hot_drive
    frame = r.to_pandas()
    assert list(frame.columns) == [
        "time_min",
        "time_s",
        "body_accel_wk_rms_m_s2",
        "wheel_load_ratio_rms",
        "ride_height_mm",
        "stroke_dynamic_rms_mm",
        "t_mean_upper_k",
        "t_mean_lower_k",
    ]
    assert list(frame["time_s"]) == [30.0, 60.0, 90.0, 120.0]
    assert np.all(r.mean_temperature[-1] - r.mean_temperature[0] > 20)  # warmed (near its balance after 1 min)
    assert r.valid and r.summary()["final_thermal_state"]["t_mean_upper_k"] == frame["t_mean_upper_k"].iloc[-1]


def test_a_road_repeated_back_and_forth_is_continuous():
    """The profile, then backwards: the height at L + d is that at L - d, and at 2L + d that at d (to 1e-7 m: the
    repeated road interpolates the profile's samples, 5 mm apart on a 10 mm sine; measured 6e-9 m)."""
    road = sine(wavelength=1.7, amplitude=0.01, length=5.0)
    r = repeated(road, 12.0)
    d = np.array([0.3, 1.1, 2.4])
    np.testing.assert_allclose(r.height(5.0 + d), road.height(5.0 - d), atol=1e-7)
    np.testing.assert_allclose(r.height(10.0 + d[:1]), road.height(d[:1]), atol=1e-7)
    assert r.length == 12.0


def test_drive_bad_arguments():
    car = asp.load_quarter_car("examples/quarter_car.toml")
    road = sine(wavelength=2.0, amplitude=0.005, length=20.0)
    for kwargs, match in (
        ({"duration": 5.0, "every": 10.0}, "shorter than one window"),
        ({"duration": -1.0}, "duration"),
        ({"duration": 10.0, "every": 0.0}, "every"),
    ):
        with pytest.raises(ValueError, match=match):
            drive(car, road, 10.0, **kwargs)


def test_cli_drive_writes_its_duty_and_names_bad_options(tmp_path, cli):
    road = tmp_path / "road.csv"
    assert cli("road", "sine", "--wavelength", 3, "--amplitude", 5, "--length", 60, "--out", road).exit_code == 0
    cfg = "examples/quarter_car.toml"
    r = cli(
        "vehicle", "ride", cfg, "--road", road, "--speed", 50, "--duration", 0.5, "--every", 10, "--out", tmp_path / "o"
    )
    assert r.exit_code == 0, r.stderr
    import pandas as pd

    frame = pd.read_csv(tmp_path / "o" / "duty.csv")
    assert list(frame["time_s"]) == [10.0, 20.0, 30.0] and (tmp_path / "o" / "duty.png").exists()
    for args, what in (
        (("--every", 10), "--duration"),
        (("--duration", 0.1, "--every", 30), "shorter than one"),
        (("--duration", -1), "--duration"),
        (("--duration", 1, "--seat", "0,0"), "--seat"),
    ):
        bad = cli("vehicle", "ride", cfg, "--road", road, "--speed", 50, *args, "--out", tmp_path / "bad")
        assert bad.exit_code == 2 and what in bad.stderr and bad.stderr.count("error:") == 1, (args, bad.stderr)
        assert not (tmp_path / "bad").exists()
    full = cli(
        "vehicle", "ride", "examples/full_car.toml", "--road", road, "--speed", 50, "--duration", 1, "--tracks", "x"
    )
    assert full.exit_code == 2 and "--tracks" in full.stderr and full.stderr.count("error:") == 1


def test_a_drive_that_empties_a_chamber_says_so():
    """A lower chamber of 0.8 L (empty at 67 mm of extension) under the hot duty that lifts the body some 75 mm:
    the integration stops where the chamber empties and says so (RideStopped names it); a window whose
    compressions take a chamber below 2 % of its volume makes a drive not valid, naming the chamber and when."""
    from dataclasses import replace

    from airspring.vehicle.duty import _collapsed

    car = asp.load_quarter_car("examples/quarter_car.toml")
    upper, lower = car.lfd.chambers
    small = car.replace(lfd=car.lfd.replace(chambers=(upper, replace(lower, volume=0.8e-3))))
    with pytest.raises(asp.RideStopped, match="chamber 'lower' is down to"):
        drive(small, asp.iso8608("C", 200.0, seed=1), 100 / 3.6, 90.0, every=30.0)
    z = np.concatenate([np.full(10, -0.01), np.full(10, -0.066)])  # 1.5 L lower chamber: 20 % then 47 %
    windows = [slice(0, 10), slice(10, 20)]
    assert _collapsed(car, z, windows, np.array([1.0, 2.0])) == ("", None)
    z[15] = -0.124  # 0.8 % left of the lower chamber
    text, at = _collapsed(car, z, windows, np.array([1.0, 2.0]))
    assert "chamber 'lower' down to less than 2%" in text and "t = 2 s" in text and at == 2.0


def test_a_ride_says_where_a_chamber_emptied():
    """The ride's own check (every ride, not only a long drive): the first output instant at which a chamber's
    volume V(z) = V_0 - int A dz falls below 2 % of V_0. The reference lower chamber (1.5 L, empty at 125 mm of
    extension) keeps 0.8 % at z = -124 mm and 20 % at -10 mm, so only the instant with -124 mm is flagged."""
    from airspring.vehicle.dynamics import COLLAPSE_SHARE, chamber_emptied

    lfd = asp.load_quarter_car("examples/quarter_car.toml").lfd
    lower = lfd.chambers[1]
    t = np.arange(6) * 0.5
    z = np.full(6, -0.01)
    assert chamber_emptied(lfd, z, t) == ("", None)
    z[3:5] = -0.124
    assert lower.volume_at(-0.124) / lower.volume < COLLAPSE_SHARE < lower.volume_at(-0.01) / lower.volume
    text, at = chamber_emptied(lfd, z, t)
    assert at == 1.5 and "chamber 'lower' down to less than 2%" in text and "t = 1.5 s" in text


def test_an_ordinary_ride_is_valid():
    car = asp.load_quarter_car("examples/quarter_car.toml")
    r = asp.ride(car, sine(2.0, 0.005, 20.0), 10.0)
    assert r.valid and r.emptied == "" and r.emptied_at is None


# -- the full car's long drive ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def hot_full_drive():
    from airspring.vehicle.full_duty import full_drive

    car = asp.load_full_car("examples/full_car.toml")
    return car, full_drive(car, asp.iso8608("C", 200.0, seed=1), 100 / 3.6, 40.0, every=20.0)


def test_a_decoupled_full_car_drives_as_its_front_quarter_car():
    """At pitch inertia M a b and without anti-roll bars the body is two point masses at the axles, and with both
    tracks alike each front corner is a quarter car of body mass M b / (2 L) on the front LFD, wheel and tire
    (exact; tests/test_full_car.py checks the ride). So the long drives agree window by window: the heating, the
    ride height and the wheel load, to the two integrations' own errors (rtol 1e-6: 1.8e-5 of the range on the
    ride; measured 4.5e-5 relative on the window means, 2e-4 asserted). The full ride's output grid ends one sample
    before the quarter car's (at t_end, not on it), so the last window lacks one sample of 10 000 (measured
    9.7e-5): it is compared to 1e-3 (one sample's share of a mean square, at up to 10x the mean)."""
    from airspring.vehicle.car import QuarterCar
    from airspring.vehicle.full_car import FullCar
    from airspring.vehicle.full_duty import full_drive

    car = asp.load_full_car("examples/full_car.toml")
    a, b, M, L = car.a, car.b, car.body_mass, car.wheelbase
    dec = FullCar(
        body_mass=M,
        pitch_inertia=M * a * b,
        roll_inertia=car.roll_inertia,
        wheelbase=L,
        cg_to_front_axle=a,
        front=_axle(car.front, anti_roll_stiffness=0.0),
        rear=_axle(car.rear, anti_roll_stiffness=0.0),
    )
    qc = QuarterCar(
        dec.front.lfd,
        body_mass=M * b / (2 * L),
        wheel_mass=dec.front.wheel_mass,
        tire_stiffness=dec.front.tire_stiffness,
        tire_damping=dec.front.tire_damping,
    )
    road, v = asp.iso8608("C", 200.0, seed=1), 100 / 3.6
    full = full_drive(dec, road, v, 60.0, every=20.0)
    quarter = drive(qc, road, v, 60.0, every=20.0)
    assert quarter.mean_temperature[-1].min() - qc.lfd.initial_temperature > 5  # the gas heats
    n = len(qc.lfd.chambers)
    pairs = (
        (full.ride_height[:, 0], quarter.ride_height),
        (full.wheel_load_ratio_rms[:, 0], quarter.wheel_load_ratio_rms),
        (full.stroke_dynamic_rms[:, 0], quarter.stroke_dynamic_rms),
        (full.mean_temperature[:, :n] - 273.15, quarter.mean_temperature - 273.15),
    )
    for got, want in pairs:
        assert got[:-1] == pytest.approx(want[:-1], rel=2e-4)
        assert got[-1] == pytest.approx(want[-1], rel=1e-3)


def _axle(axle, **kw):
    import dataclasses

    return dataclasses.replace(axle, **kw)


def test_full_drive_columns_and_symmetry(hot_full_drive):
    """A one-track road drives both sides alike: the left and right corners of an axle give the same figures
    (their struts see the same road; to the integration's tolerance, 1e-6 relative)."""
    car, r = hot_full_drive
    frame = r.to_pandas()
    assert list(frame["time_s"]) == [20.0, 40.0] and r.valid and r.collapsed == ""
    assert {"seat_accel_wk_rms_m_s2", "ride_height_fl_mm", "t_mean_rr_upper_k"} <= set(frame.columns)
    assert np.all(r.total_vibration_value >= r.seat_accel_wk_rms)  # a root-sum-square that contains it
    for left, right in ((0, 1), (2, 3)):
        assert r.ride_height[:, left] == pytest.approx(r.ride_height[:, right], rel=1e-6)
    s = r.summary()
    assert s["windows"] == 2 and set(s["ride_height_change_mm"]) == {"fl", "fr", "rl", "rr"}


def test_cli_full_drive_writes_its_duty(tmp_path, cli):
    road = tmp_path / "road.csv"
    assert cli("road", "sine", "--wavelength", 3, "--amplitude", 5, "--length", 60, "--out", road).exit_code == 0
    out = tmp_path / "o"
    r = cli("vehicle", "ride", "examples/full_car.toml", "--road", road, "--speed", 50, "--duration", 0.5,
            "--every", 15, "--seat", "0.3,0.2", "--out", out)  # fmt: skip
    assert r.exit_code == 0, r.stderr
    import json

    import pandas as pd

    frame = pd.read_csv(out / "duty.csv")
    assert list(frame["time_s"]) == [15.0, 30.0] and (out / "duty.png").exists()
    s = json.loads((out / "summary.json").read_text())
    assert s["seat_x_m"] == 0.3 and s["seat_y_m"] == 0.2 and s["valid"] is True
