"""``airspring vehicle response`` and ``airspring vehicle ride``: outputs and clean user errors (exit 2, no output)."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "quarter_car.toml"


@pytest.fixture
def road_csv(tmp_path):
    """A synthetic road: two 1 - cos bumps (5 and 3 mm) over 30 m, with a comment header."""
    x = np.arange(0.0, 30.0, 0.05)
    h = 2.5 * (1 - np.cos(2 * np.pi * np.clip((x - 5) / 0.8, 0, 1))) + 1.5 * (
        1 - np.cos(2 * np.pi * np.clip((x - 15) / 0.4, 0, 1))
    )
    p = tmp_path / "road.csv"
    p.write_text(
        "# synthetic road (tests/test_vehicle_cli.py)\ndistance_m,height_mm\n"
        + "".join(f"{a:.3f},{b:.5f}\n" for a, b in zip(x, h))
    )
    return p


def test_ride_writes_the_time_series_and_the_summary(cli, road_csv, tmp_path):
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", CAR, "--road", road_csv, "--speed", "40", "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "ride.csv")
    assert list(df.columns) == [
        "time_s",
        "road_mm",
        "body_mm",
        "wheel_mm",
        "stroke_mm",
        "body_accel_m_s2",
        "wheel_load_n",
        "tire_contact",
    ]
    # the duration is the road length over the speed (29.95 m at 40 km/h); 1 kHz output
    assert df["time_s"].iloc[-1] == pytest.approx(29.95 / (40 / 3.6), abs=1e-3)
    assert df["road_mm"].max() == pytest.approx(5.0, rel=1e-3)
    s = json.loads((out / "summary.json").read_text())
    for key in (
        "body_accel_rms_m_s2",
        "body_accel_wk_rms_m_s2",
        "wheel_load_ratio_rms",
        "stroke_rms_mm",
        "lift_off_fraction",
    ):
        assert np.isfinite(s[key])
    # the summary's numbers are those of the table (std of the tire force over the static load)
    assert s["wheel_load_ratio_rms"] == pytest.approx(
        df["wheel_load_n"].std(ddof=0) / s["static_wheel_load_n"], rel=1e-6
    )
    assert abs(s["energy_residual_rel"]) < 1e-5
    assert (out / "ride_psd.png").stat().st_size > 0


def test_response_writes_the_table_and_plot(cli, tmp_path):
    out = tmp_path / "resp"
    r = cli(
        "vehicle",
        "response",
        CAR,
        "--amplitude",
        "0.5",
        "--frequency",
        "1",
        "--frequency",
        "12",
        "--workers",
        "1",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "response.csv")
    assert list(df.columns[:8]) == [
        "road_amplitude_mm",
        "frequency_hz",
        "body_gain",
        "wheel_gain",
        "stroke_gain",
        "wheel_load_ratio",
        "body_accel_m_s2",
        "converged",
    ]
    assert df["converged"].all() and list(df["frequency_hz"]) == [1.0, 12.0]
    # body acceleration = (2 pi f)^2 x body amplitude for the first harmonic
    np.testing.assert_allclose(
        df["body_accel_m_s2"], (2 * np.pi * df["frequency_hz"]) ** 2 * df["body_gain"] * 0.5e-3, rtol=1e-3
    )
    assert (out / "response.png").stat().st_size > 0


def _bad(cli, tmp_path, *args, match):
    out = tmp_path / "out"
    r = cli("vehicle", *args, "--out", out)
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.stderr, r.stderr
    assert match in lines[0], lines[0]
    assert not out.exists()


@pytest.mark.parametrize("speed", ["0", "-30"])
def test_ride_rejects_a_speed_not_positive(cli, road_csv, tmp_path, speed):
    _bad(cli, tmp_path, "ride", CAR, "--road", road_csv, "--speed", speed, match="--speed")


def test_ride_rejects_a_road_without_its_columns(cli, tmp_path):
    p = tmp_path / "road.csv"
    p.write_text("x_m,z_mm\n0,0\n1,0\n2,0\n3,0\n")
    _bad(cli, tmp_path, "ride", CAR, "--road", p, "--speed", "50", match="distance_m, height_mm")


def test_ride_rejects_a_road_with_nans(cli, tmp_path):
    p = tmp_path / "road.csv"
    p.write_text("distance_m,height_mm\n0,0\n1,nan\n2,0\n3,0\n4,0\n")
    _bad(cli, tmp_path, "ride", CAR, "--road", p, "--speed", "50", match="height_mm")


def test_ride_rejects_a_missing_road_file(cli, tmp_path):
    _bad(cli, tmp_path, "ride", CAR, "--road", tmp_path / "nope.csv", "--speed", "50", match="nope.csv")


def _weak(tmp_path):
    text = CAR.read_text().replace(
        'temperature = "20 degC"      # no pressure: levelled on the body',
        'temperature = "20 degC"\npressure = "1.2 bar"',
    )
    p = tmp_path / "weak.toml"
    p.write_text(text)
    return p


def test_a_body_the_lfd_cannot_carry_is_an_error(cli, road_csv, tmp_path):
    cfg = _weak(tmp_path)
    _bad(cli, tmp_path, "ride", cfg, "--road", road_csv, "--speed", "50", match="initial.pressure")
    _bad(cli, tmp_path, "response", cfg, "--amplitude", "1", "--frequency", "2", match="cannot carry the body")


def test_response_rejects_bad_options(cli, tmp_path):
    _bad(cli, tmp_path, "response", CAR, "--frequency", "2", match="--amplitude")
    _bad(cli, tmp_path, "response", CAR, "--amplitude", "1", match="frequencies")
    _bad(cli, tmp_path, "response", CAR, "--amplitude", "-1", "--frequency", "2", match="--amplitude")
    _bad(cli, tmp_path, "response", CAR, "--amplitude", "1", "--frequency", "2", "--workers", "0", match="--workers")


def test_a_configuration_without_vehicle_is_an_error(cli, reference_config_path, tmp_path):
    _bad(cli, tmp_path, "response", reference_config_path, "--amplitude", "1", "--frequency", "2", match="[vehicle]")


def test_response_points_that_are_not_a_periodic_state_exit_3(cli, tmp_path):
    """A point whose periodic state is not found says so beside its numbers, the files are written, and the
    exit status is 3. A solver allowed one Newton step per point (``[solver] max_newton = 1``) reaches the
    state at 0.5 Hz (nearly quasi-static after the two warm-up cycles), not at the wheel hop."""
    cfg = tmp_path / "one_newton_step.toml"
    cfg.write_text(CAR.read_text() + "\n[solver]\nmax_newton = 1\n")
    out = tmp_path / "resp"
    r = cli("vehicle", "response", cfg, "-a", "1", "-f", "0.5", "-f", "17.2", "--workers", "1", "--out", out)
    assert r.exit_code == 3, r.stderr
    assert "NOT CONVERGED" in r.stdout and "1 of 2 points did not converge" in r.stdout
    df = pd.read_csv(out / "response.csv")
    assert list(df["converged"]) == [True, False] and list(df["valid"]) == [True, False]
    assert df["residual"].iloc[1] > 1e-3
    # the converged point is physically valid: the gas barely warms (mean temperature within 5 K of 20 degC)
    # and the LFD dissipates
    assert abs(df["t_mean_upper_k"].iloc[0] - 293.15) < 5 and df["wd_lfd_j"].iloc[0] > 0


def test_the_wheel_hop_at_1_mm_is_reached_in_smaller_frequency_steps():
    """At 1 mm the wheel-hop peak sharpens (wheel-load ratio 0.12 at 17 Hz, 0.41 at 17.75 Hz, the gas 47 K
    above ambient): from 15.2 Hz the prediction misses the state, the chain approaches it in smaller steps
    (9 intermediate frequencies). The state is the one a chain of 0.25 Hz steps finds, within what the
    shooting tolerance allows (1e-6 of the road amplitude in positions; measured 6e-10 in the wheel-load
    ratio). That chain is approached again only on the steep rise (0.12 at 17.0 Hz, 0.33 at 17.25 Hz),
    where its gas state moves by more than 5 % against the prediction (sweep._jumped), and stays on
    the same branch."""
    import airspring as asp

    car = asp.load_quarter_car(CAR)
    coarse = asp.response(car, [1e-3], [15.16, 17.748], workers=1, progress=False).table
    fine = asp.response(car, [1e-3], np.append(np.arange(15.25, 17.7, 0.25), 17.748), workers=1, progress=False).table
    assert coarse["converged"].all() and coarse["substeps"].iloc[1] > 0
    assert fine["converged"].all()
    assert fine.loc[fine["substeps"] > 0, "frequency_hz"].tolist() == [17.25]
    assert coarse["wheel_load_ratio"].iloc[1] == pytest.approx(fine["wheel_load_ratio"].iloc[-1], rel=1e-5)
    assert coarse["wheel_load_ratio"].iloc[1] > 0.4


def test_two_stable_states_at_the_wheel_hop_a_sweep_up_and_a_sweep_down():
    """At 1 mm and 17.98 Hz the nonlinear wheel-hop resonance has two periodic states: a sweep up follows
    the upper branch (wheel-load ratio 0.431), a sweep down the lower one (0.325). Both are stable (largest
    Floquet multiplier 0.993 and 0.990, below 1 by 7-10x the ~1e-3 accuracy of the variational Jacobian):
    the response of the car there depends on where it comes from (a jump with hysteresis)."""
    import airspring as asp

    car = asp.load_quarter_car(CAR)
    # each sweep starts from rest well outside the resonance (16 Hz up, 19 Hz down)
    freqs = [16.0, 17.0, 17.5, 17.98, 18.5, 19.0]
    up = asp.response(car, [1e-3], freqs, workers=1, progress=False).table.set_index("frequency_hz")
    down = asp.response(car, [1e-3], freqs, workers=1, progress=False, direction="down").table.set_index("frequency_hz")
    assert up["converged"].all() and down["converged"].all()
    assert up.loc[17.98, "wheel_load_ratio"] == pytest.approx(0.431, abs=2e-3)
    assert down.loc[17.98, "wheel_load_ratio"] == pytest.approx(0.325, abs=2e-3)
    assert up.loc[17.98, "floquet_multiplier"] < 0.998 and down.loc[17.98, "floquet_multiplier"] < 0.998
    # away from the fold both directions find the same state
    for f in (16.0, 18.5):
        assert up.loc[f, "wheel_load_ratio"] == pytest.approx(down.loc[f, "wheel_load_ratio"], rel=1e-5)
    with pytest.raises(ValueError, match="direction"):
        asp.response(car, [1e-3], freqs, workers=1, progress=False, direction="sideways")


def test_response_point_above_the_temperature_bound_is_not_valid(tmp_path):
    """The rig's validity checks apply to the quarter car: a bound below the periodic mean temperature flags it."""
    import airspring as asp

    car = asp.load_quarter_car(CAR)
    ok = asp.response(car, [1e-3], [5.0], workers=1, progress=False).table.iloc[0]
    t_mean = max(ok["t_mean_upper_k"], ok["t_mean_lower_k"])
    low = asp.response(car, [1e-3], [5.0], workers=1, progress=False, max_temperature=t_mean - 0.01).table.iloc[0]
    assert ok["valid"] and low["converged"] and not low["valid"]
    assert "mean gas temperature" in low["validity"]


def test_response_down_sweeps_the_lower_branch(cli, tmp_path):
    out = tmp_path / "down"
    r = cli(
        "vehicle",
        "response",
        CAR,
        "-a",
        "1",
        "-f",
        "17.5",
        "-f",
        "17.98",
        "-f",
        "19",
        "--down",
        "--workers",
        "1",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "response.csv")
    assert list(df["frequency_hz"]) == [17.5, 17.98, 19.0]  # rows in the order given
    assert df.loc[1, "wheel_load_ratio"] == pytest.approx(0.325, abs=2e-3)  # the lower branch (up: 0.431)
    assert (df["floquet_multiplier"] < 1).all()


def test_titles_carry_the_models_name(cli, road_csv, tmp_path, monkeypatch):
    # the table and the plots are titled with the configuration's name ("reference quarter car"), not the file's
    from airspring import vehicle

    titles = []
    for cls in (vehicle.RideResult, vehicle.ResponseResult):
        monkeypatch.setattr(cls, "plot", lambda self, path=None, title=None: titles.append(title))
    r = cli("vehicle", "ride", CAR, "--road", road_csv, "--speed", "40", "--out", tmp_path / "ride")
    assert r.exit_code == 0, r.stderr
    assert r.stdout.startswith("reference quarter car on road.csv at 40 km/h")
    r = cli("vehicle", "response", CAR, "-a", "0.5", "-f", "1", "--workers", "1", "--out", tmp_path / "resp")
    assert r.exit_code == 0, r.stderr
    assert r.stdout.startswith("reference quarter car: M = 600 kg")
    assert titles == [
        "reference quarter car on road.csv at 40 km/h (Welch PSD)",
        "reference quarter car: quarter car, harmonic road (periodic steady state)",
    ]
