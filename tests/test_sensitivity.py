"""Global (Sobol') sensitivity: SALib's estimates against closed forms, physics limits on the LFD, the command.

The estimator path (:func:`saltelli_sample` -> model -> :func:`sobol_indices`) is the one
:func:`airspring.sensitivity` uses; where a closed form exists the estimate must lie within its
own stated 95 % bootstrap interval of the exact index.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import airspring as asp
from airspring.vehicle.design import DesignVariable
from airspring.vehicle.sensitivity import METRICS, check_samples, saltelli_sample, sobol_indices

ROOT = Path(__file__).resolve().parents[1]
LFD = ROOT / "examples" / "lfd_2chamber.toml"
CAR = ROOT / "examples" / "quarter_car.toml"
KAPPA = 1.4
A_UPPER, A_LOWER, V_LOWER = 0.02, -0.012, 1.5e-3  # examples/lfd_2chamber.toml [m^2], [m^3]


def _within_interval(est, conf, exact):
    """Every estimate within its stated interval of the exact value (plus 1e-12 for exact zeros)."""
    assert np.all(np.abs(est - exact) <= conf + 1e-12), (est, conf, exact)


# -- the estimator against closed forms -------------------------------------------------------


def test_additive_model_indices_are_the_variance_shares():
    """Y = sum a_i X_i, X_i uniform: S1 = ST = a_i^2 var_i / sum_j a_j^2 var_j (no interactions)."""
    a = np.array([1.0, -2.0, 0.5])
    lo, hi = np.array([0.0, 1.0, -3.0]), np.array([1.0, 2.0, 3.0])
    variables = [DesignVariable(f"x{k}", lo[k], hi[k], "") for k in range(3)]
    X = saltelli_sample(variables, 256, seed=3)
    assert X.shape == (256 * (3 + 2), 3)  # N (D + 2) points, second order off
    assert np.all((X >= lo) & (X <= hi))
    share = a**2 * (hi - lo) ** 2 / 12
    exact = share / share.sum()
    r = sobol_indices(variables, X @ a, seed=3)
    _within_interval(r["S1"], r["S1_conf"], exact)
    _within_interval(r["ST"], r["ST_conf"], exact)
    # the total-index estimator (Jansen) is exact for an additive model up to the sampling of the variance:
    # 1 % at N = 256
    np.testing.assert_allclose(r["ST"], exact, rtol=0.01)


def test_ishigami_function_indices():
    """The Ishigami function (a = 7, b = 0.1) over [-pi, pi]^3: the closed-form variance decomposition."""
    A, B = 7.0, 0.1
    V = A**2 / 8 + B * math.pi**4 / 5 + B**2 * math.pi**8 / 18 + 0.5
    V1, V2, V13 = 0.5 * (1 + B * math.pi**4 / 5) ** 2, A**2 / 8, 8 * B**2 * math.pi**8 / 225
    S1, ST = np.array([V1, V2, 0.0]) / V, np.array([V1 + V13, V2, V13]) / V
    variables = [DesignVariable(f"x{k}", -math.pi, math.pi, "") for k in range(3)]
    X = saltelli_sample(variables, 1024, seed=1)
    Y = np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])
    r = sobol_indices(variables, Y, seed=1)
    _within_interval(r["S1"], r["S1_conf"], S1)
    _within_interval(r["ST"], r["ST_conf"], ST)
    assert r["ST"][2] > 0.2 and abs(r["S1"][2]) < 0.05  # x3 acts only through its interaction with x1


def test_c_inf_over_pressure_and_volume_matches_its_closed_form():
    """c_inf = kappa p0 (A_u^2/V_u + A_l^2/V_l) (eq. (5), constant areas) with p0 and V_u uniform: the indices
    of a product P G(V_u) in closed form; the valve area has no part in it (S1 = ST = 0 exactly)."""
    p1, p2, v1, v2 = 8e5, 10e5, 1.0e-3, 2.0e-3
    r = asp.sensitivity(
        LFD,
        ["initial.pressure=8bar:10bar", "chamber[upper].volume=1L:2L", "valve[0].area=2mm^2:8mm^2"],
        metrics=["c_inf"],
        samples=64,
        seed=2,
        workers=2,
        progress=False,
    )
    assert r.ok and len(r.evaluations) == 64 * 5
    # the evaluations are the closed form itself (the linear theory, to round-off)
    ev = r.evaluations
    p, vu = ev["initial.pressure_bar"] * 1e5, ev["chamber[upper].volume_l"] * 1e-3
    np.testing.assert_allclose(
        ev["c_inf_n_per_mm"] * 1e3, KAPPA * p * (A_UPPER**2 / vu + A_LOWER**2 / V_LOWER), rtol=1e-9
    )
    ep, ep2 = (p1 + p2) / 2, (p1**2 + p1 * p2 + p2**2) / 3
    e_inv, e_inv2 = math.log(v2 / v1) / (v2 - v1), 1 / (v1 * v2)  # E[1/V], E[1/V^2] of V uniform
    eg = KAPPA * (A_UPPER**2 * e_inv + A_LOWER**2 / V_LOWER)
    var_g = KAPPA**2 * A_UPPER**4 * (e_inv2 - e_inv**2)
    var = ep2 * (var_g + eg**2) - ep**2 * eg**2
    s1 = np.array([(ep2 - ep**2) * eg**2, ep**2 * var_g, 0.0]) / var
    st = np.array([var - ep**2 * var_g, ep2 * var_g, 0.0]) / var
    t = r.to_pandas()
    _within_interval(t["S1"].to_numpy(), t["S1_conf"].to_numpy(), s1)
    _within_interval(t["ST"].to_numpy(), t["ST_conf"].to_numpy(), st)
    assert t["S1"].iloc[2] == 0.0 and t["ST"].iloc[2] == 0.0  # f(A_B^(i)) = f(A) exactly for the valve


# -- the LFD on the rig: physics limits ---------------------------------------------------------


def _rig(vary, frequency, samples=64, metrics=("cdyn", "wd")):
    return asp.sensitivity(
        LFD,
        vary,
        metrics=list(metrics),
        amplitude=1e-3,
        frequency=frequency,
        samples=samples,
        seed=1,
        workers=2,
        progress=False,
    )


def test_ambient_pressure_has_no_part_in_the_dynamic_characteristics():
    """With constant bearing areas the ambient pressure enters the force only as the offset -p_a A_T: c_dyn, W_d
    and the loss angle (first harmonic, loop area) do not see it. What is left of it is the periodic state's
    convergence (its relative residual below 1e-8: the first-order estimate, linear in that difference, below 1e-6;
    the total one, quadratic, below 1e-12 and inside its interval). The valve area, the one other parameter, then
    carries all the variance: S1 = ST = 1 exactly, within the intervals."""
    r = _rig(
        ["ambient.pressure=0.8bar:1.2bar", "valve[0].area=2mm^2:8mm^2"],
        5.0,
        samples=32,
        metrics=("cdyn", "wd", "loss_angle"),
    )
    assert r.ok
    t = r.to_pandas()
    amb = t[t["parameter"] == "ambient.pressure"]
    assert np.all(np.abs(amb["ST"]) < 1e-12) and np.all(np.abs(amb["S1"]) < 1e-6), amb
    assert np.all(np.abs(amb["ST"]) <= amb["ST_conf"] + 1e-12)
    valve = t[t["parameter"] == "valve[0].area"]
    _within_interval(valve["S1"].to_numpy(), valve["S1_conf"].to_numpy(), 1.0)
    _within_interval(valve["ST"].to_numpy(), valve["ST_conf"].to_numpy(), 1.0)


def test_low_frequency_stiffness_depends_on_the_volume_not_the_valve():
    """Far below the valve's relaxation frequency (f0 = 15.4 Hz for 4 mm^2; 0.05 Hz is 0.003 f0) the valve
    equalizes the chamber pressures whatever its area (2-8 mm^2): c_dyn is that of the joined volume, set by
    the chamber volume; far above (200 Hz, 13 f0) the valve is closed and c_dyn -> c_inf, again the volumes.
    Near f0 (5 Hz) the valve area carries the variance instead. Bounds: the valve's total index below 0.02
    at the limits (what is left of the valve's flow there, of order f/f0 and f0/f times the spread of c_dyn,
    is a small share of the variance), and the volume then carries the rest, ST >= 1 - 0.02 within its
    interval (two parameters: the variance has no other source)."""
    vary = ["valve[0].area=2mm^2:8mm^2", "chamber[upper].volume=1L:2L"]
    for f in (0.05, 200.0):
        t = _rig(vary, f, samples=32, metrics=("cdyn",)).to_pandas()
        assert t["ST"].iloc[0] < 0.02 and t["ST"].iloc[1] + t["ST_conf"].iloc[1] >= 0.98, (f, t)
    t = _rig(vary, 5.0, samples=32, metrics=("cdyn",)).to_pandas()
    assert t["ST"].iloc[0] > 0.5 and t["ST"].iloc[0] > t["ST"].iloc[1], t


def test_c0_valves_open_does_not_depend_on_the_valve():
    """c0 (eq. (1)): one pressure over the joined volume: p0 and the volume enter it, the valve area not (exactly 0)."""
    r = asp.sensitivity(
        LFD,
        ["valve[0].area=2mm^2:8mm^2", "chamber[lower].volume=1L:2L"],
        metrics=["c0"],
        samples=16,
        workers=1,
        progress=False,
    )
    t = r.to_pandas()
    assert t["ST"].iloc[0] == 0.0 and t["S1"].iloc[0] == 0.0
    assert t["ST"].iloc[1] == pytest.approx(1.0, abs=t["ST_conf"].iloc[1])  # the only parameter that enters


def test_unusable_evaluations_are_counted_and_give_no_indices():
    """An ambient (wall) temperature of up to 250 degC gives mean gas temperatures above the plausible 150 degC:
    those evaluations are not valid; the indices of c_dyn are then not computed (NaN), the count is stated."""
    r = _rig(["ambient.temperature=20degC:250degC", "valve[0].area=2mm^2:8mm^2"], 2.0, samples=4)
    bad = int((~r.evaluations["ok_rig"].astype(bool)).sum())
    assert 0 < bad < len(r.evaluations)
    assert r.not_ok == {"cdyn": bad, "wd": bad} and not r.ok
    assert r.to_pandas()[["S1", "ST"]].isna().all().all()
    assert f"{bad} of {len(r.evaluations)} evaluations" in r.notes["cdyn"]
    assert r.evaluations.loc[~r.evaluations["ok_rig"].astype(bool), "note"].str.contains("rig:").all()


def test_every_metric_has_a_table_column():
    assert set(METRICS) >= {"cdyn", "wd", "loss_angle", "c0", "c_inf", "comfort", "road_holding", "judder"}
    assert all(m.column for m in METRICS.values())


def test_quarter_car_judder_metric():
    """The vehicle metrics of a quarter car through the design evaluation of vehicle optimize (judder: the
    largest wheel-load ratio under a 0.3 mm road over 5-30 Hz; 3 frequencies keep the test short)."""
    r = asp.sensitivity(
        CAR,
        ["valve[0].area=2mm^2:12mm^2", "vehicle.tire_damping=0N*s/m:200N*s/m"],
        metrics=["judder"],
        judder_frequencies=[8.0, 12.0, 16.0],
        samples=2,
        workers=2,
        progress=False,
    )
    assert r.ok and len(r.evaluations) == 8
    assert r.evaluations["judder_wheel_load_ratio_max"].between(0, 1).all()
    assert np.isfinite(r.to_pandas()[["S1", "ST", "ST_conf"]].to_numpy()).all()


# -- bad input (library) ------------------------------------------------------------------------


@pytest.mark.parametrize("n", [0, 1, 3, 100, 2.0, True])
def test_samples_must_be_a_power_of_two(n):
    with pytest.raises(ValueError, match="power of two"):
        check_samples(n)
    assert check_samples(64) == 64
    with pytest.raises(ValueError, match="at most 1048576"):  # bounded: refused at once, nothing allocated
        check_samples(1 << 30)


def test_library_bad_input():
    with pytest.raises(ValueError, match="did you mean 'cdyn'"):
        asp.sensitivity(LFD, ["valve[0].area=2mm^2:8mm^2"], metrics=["cydn"], amplitude=1e-3, frequency=1.0)
    with pytest.raises(asp.ConfigError, match="needs a quarter car"):
        asp.sensitivity(LFD, ["valve[0].area=2mm^2:8mm^2"], metrics=["judder"])
    with pytest.raises(ValueError, match="need an amplitude and a frequency"):
        asp.sensitivity(LFD, ["valve[0].area=2mm^2:8mm^2"], metrics=["cdyn"])
    with pytest.raises(asp.ConfigError, match="LOW < HIGH"):
        asp.sensitivity(LFD, ["valve[0].area=8mm^2:2mm^2"], metrics=["c_inf"])
    with pytest.raises(asp.ConfigError, match="gives an invalid configuration"):  # a bound the model cannot have
        asp.sensitivity(LFD, ["chamber[upper].volume=0.01L:2L"], metrics=["cdyn"], amplitude=10e-3, frequency=1.0)


# -- the command --------------------------------------------------------------------------------


def test_cli_writes_the_indices_and_their_plot(cli, tmp_path):
    out = tmp_path / "out"
    r = cli(
        "study",
        "sensitivity",
        LFD,
        "--vary",
        "initial.pressure=8bar:10bar",
        "--vary",
        "valve[0].area=2mm^2:8mm^2",
        "--metric",
        "cdyn",
        "--metric",
        "c_inf",
        "-a",
        1,
        "-f",
        5,
        "--samples",
        8,
        "--workers",
        1,
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    t = pd.read_csv(out / "sensitivity.csv")
    assert list(t.columns) == ["metric", "parameter", "S1", "S1_conf", "ST", "ST_conf"]
    assert list(t["metric"]) == ["cdyn", "cdyn", "c_inf", "c_inf"]
    assert t[["S1", "ST"]].notna().all().all()
    assert (out / "sensitivity.png").stat().st_size > 10_000
    ev = pd.read_csv(out / "evaluations.csv")
    assert len(ev) == 8 * (2 + 2) and "valve[0].area_mm2" in ev.columns
    s = json.loads((out / "summary.json").read_text())
    assert s["samples"] == 8 and s["evaluations"] == 32 and s["seed"] == 1 and s["ok"] is True
    assert "N x (D + 2)" in r.stderr and "valve[0].area" in r.stdout


def test_cli_exit_3_when_evaluations_are_not_valid(cli, tmp_path):
    out = tmp_path / "out"
    r = cli(
        "study",
        "sensitivity",
        LFD,
        "--vary",
        "ambient.temperature=20degC:250degC",
        "-a",
        1,
        "-f",
        2,
        "--metric",
        "cdyn",
        "--samples",
        2,
        "--workers",
        1,
        "--out",
        out,
    )
    assert r.exit_code == 3, r.stderr
    assert "indices not computed" in r.stderr and "evaluations did not converge, are not physically valid" in r.stderr
    assert pd.read_csv(out / "sensitivity.csv")[["S1", "ST"]].isna().all().all()


@pytest.mark.parametrize(
    "args, match",
    [
        (
            ["--vary", "valve[0].area=2mm^2:8mm^2", "--metric", "cydn"],
            "--metric: unknown metric 'cydn'; did you mean 'cdyn'?",
        ),
        (["--vary", "valve[0].area=8mm^2:2mm^2"], "expected LOW < HIGH"),
        (["--vary", "valve[0].area=2mm^2:2mm^2"], "expected LOW < HIGH"),
        (["--vary", "valve[0].area=2mm^2:8mm^2", "--samples", "0"], "--samples 0: expected a power of two"),
        (["--vary", "valve[0].area=2mm^2:8mm^2", "--samples", "12"], "--samples 12: expected a power of two"),
        (["--vary", "valve[0].area=2mm^2:8mm^2", "--samples", "2.5"], "--samples = 2.5: expected a whole number"),
        (["--vary", "valve[0].aera=2mm^2:8mm^2"], "valve[0].aera: unknown key; did you mean 'area'?"),
        (["--vary", "chamber[middle].volume=1L:2L"], "no [[chamber]] named 'middle'"),
        (
            [
                "--vary",
                "valve[0].area=2mm^2:8mm^2",
                "--metric",
                "comfort",
                "--road",
                "r.csv",
                "--speed",
                "50",
                "-a",
                "1",
            ],
            "--amplitude 1.0: only the rig metrics",
        ),
        (
            ["--vary", "valve[0].area=2mm^2:8mm^2", "--metric", "c_inf", "-f", "2"],
            "--frequency 2.0: only the rig metrics",
        ),
        (
            ["--vary", "valve[0].area=2mm^2:8mm^2", "--metric", "judder"],
            "--metric judder: a vehicle metric needs a quarter car's configuration",
        ),
        (["--vary", "valve[0].area=2mm^2:8mm^2", "--metric", "comfort", "--speed", "50"], "missing --road"),
        (["--vary", "valve[0].area=2mm^2:8mm^2", "--seed", "-1"], "--seed = -1"),
    ],
)
def test_cli_bad_input(cli, tmp_path, args, match):
    out = tmp_path / "out"
    rig = not any(m in args for m in ("comfort", "judder", "c_inf"))
    r = cli("study", "sensitivity", LFD, *(["-a", 1, "-f", 2] if rig else []), "--out", out, *args)
    assert r.exit_code == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and match in lines[0], r.stderr
    assert not out.exists()


def test_cli_missing_operating_point(cli, tmp_path):
    out = tmp_path / "out"
    r = cli("study", "sensitivity", LFD, "--vary", "valve[0].area=2mm^2:8mm^2", "-a", 1, "--out", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: missing --frequency") and not out.exists()


def test_cli_configuration_errors_before_any_computation(cli, tmp_path):
    """A bound that cannot be evaluated (a 0.01 L chamber does not admit a 10 mm stroke) and a full car's file for a
    vehicle metric: one error line naming them, nothing computed (no progress line) or written."""
    out = tmp_path / "out"
    r = cli("study", "sensitivity", LFD, "--vary", "chamber[upper].volume=0.01L:2L", "-a", 10, "-f", 2, "--out", out)
    assert r.exit_code == 2 and not out.exists()
    assert r.stderr.count("\n") == 1 and "--vary chamber[upper].volume" in r.stderr and "LOW = 0.01 L" in r.stderr
    full = ROOT / "examples" / "full_car.toml"
    r = cli(
        "study", "sensitivity", full, "--vary", "vehicle.body_mass=1000kg:1400kg", "--metric", "judder", "--out", out
    )
    assert r.exit_code == 2 and not out.exists() and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith("error: ") and "quarter car" in r.stderr


def test_an_executor_gives_the_same_indices_as_this_process():
    """The evaluations on any concurrent.futures executor (one task each) are those computed here, in SALib's order."""
    from concurrent.futures import ThreadPoolExecutor

    vary = ["initial.pressure=8bar:10bar", "chamber[lower].volume=1L:2L"]
    here = asp.sensitivity(LFD, vary, metrics=["c0", "c_inf"], samples=4, workers=1, progress=False)
    with ThreadPoolExecutor(2) as ex:
        there = asp.sensitivity(LFD, vary, metrics=["c0", "c_inf"], samples=4, executor=ex, progress=False)
    pd.testing.assert_frame_equal(here.to_pandas(), there.to_pandas())
    cols = ["design", "c0_n_per_mm", "c_inf_n_per_mm"]
    pd.testing.assert_frame_equal(here.evaluations[cols], there.evaluations[cols])


def test_cli_quarter_car_ride_metrics(cli, tmp_path):
    """comfort and road_holding of a quarter car on a road at a speed (the ride of vehicle optimize)."""
    from airspring.vehicle.road import iso8608, write_road

    road = tmp_path / "road.csv"
    write_road(iso8608("B", 20.0, seed=1), road)
    out = tmp_path / "out"
    r = cli(
        "study",
        "sensitivity",
        CAR,
        "--vary",
        "valve[0].area=2mm^2:12mm^2",
        "--metric",
        "comfort",
        "--metric",
        "road_holding",
        "--road",
        road,
        "--speed",
        54,
        "--samples",
        2,
        "--workers",
        1,
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    t = pd.read_csv(out / "sensitivity.csv")
    assert list(t["metric"]) == ["comfort", "road_holding"] and t[["S1", "ST"]].notna().all().all()
    ev = pd.read_csv(out / "evaluations.csv")
    assert len(ev) == 2 * 3 and ev["ok_vehicle"].all() and (ev["comfort_wk_rms_m_s2"] > 0).all()
    s = json.loads((out / "summary.json").read_text())
    assert s["speed_m_s"] == pytest.approx(15.0) and s["amplitude_mm"] is None
