"""The design search: Pareto sets, the knee, a tiny NSGA-II run, the CLI and its bad input."""

from pathlib import Path

import numpy as np
import pytest

from airspring.io.quantities import load_toml
from airspring.vehicle.config import build_quarter_car
from airspring.vehicle.design import parse_vary
from airspring.vehicle.optimize import knee_index, non_dominated, optimize
from airspring.vehicle.road import iso8608, write_road

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml"
# judder frequencies of the tiny runs: two points where the shooting of the reference car converges
FREQS = [5.0, 25.0]


def test_non_dominated_and_knee_exact():
    F = np.array([[1, 5], [2, 3], [3, 3], [4, 1], [2, 3], [5, 5], [1.5, 4.5]], float)
    # [3,3] is dominated by [2,3]; [5,5] by all; the duplicate [2,3] is kept once
    assert sorted(non_dominated(F).tolist()) == [0, 1, 3, 6]
    # scaled to [0,1]^2 the front (1,5), (2,3), (4,1) is (0,1), (1/3,1/2), (1,0): the knee is (2,3)
    assert knee_index(np.array([[1, 5], [2, 3], [4, 1]], float)) == 1


@pytest.fixture(scope="module")
def tiny():
    base = load_toml(EXAMPLE)
    variables = [parse_vary("valve[0].area=2mm^2:10mm^2", base), parse_vary("chamber[lower].volume=1L:2.5L", base)]
    return base, optimize(
        base,
        variables,
        iso8608("B", 20.0, seed=1),
        20.0,
        population=4,
        generations=2,
        judder_frequencies=FREQS,
        workers=1,
        progress=False,
        seed=3,
    )


def test_tiny_optimization_pareto_set_is_non_dominated(tiny):
    base, r = tiny
    ev = r.evaluations
    assert len(ev) == 8 and list(ev["generation"]) == [0] * 4 + [1] * 4
    # design 0 is the starting configuration
    assert ev.loc[0, "valve[0].area_mm2"] == pytest.approx(4.0) and ev.loc[
        0, "chamber[lower].volume_l"
    ] == pytest.approx(1.5)
    cols = ["comfort_wk_rms_m_s2", "judder_wheel_load_ratio_max"]
    p = r.to_pandas()
    assert len(p) >= 1 and list(p.columns[2:]) == ["valve[0].area_mm2", "chamber[lower].volume_l"] + cols
    valid = ev[ev["valid"]][cols].to_numpy()
    for row in p[cols].to_numpy():  # no valid design dominates a Pareto design
        assert not np.any(np.all(valid <= row, axis=1) & np.any(valid < row, axis=1))
    for row in valid:  # every valid design is dominated by or equal to a Pareto design
        assert np.any(np.all(p[cols].to_numpy() <= row, axis=1))
    # the bounds hold
    assert ev["valve[0].area_mm2"].between(2 - 1e-9, 10 + 1e-9).all()


def test_chosen_designs_are_complete_configurations(tiny, tmp_path):
    base, r = tiny
    chosen = r.chosen()
    assert set(chosen) == {"best_comfort", "best_judder", "knee"}
    knee = chosen["knee"]
    path = tmp_path / "knee.toml"
    path.write_text(r.to_toml(knee))
    car = build_quarter_car(load_toml(path), str(path))
    assert car.lfd.valves[0].area == pytest.approx(knee["valve[0].area_mm2"] * 1e-6, rel=1e-12)
    assert car.lfd.chambers[1].volume == pytest.approx(knee["chamber[lower].volume_l"] * 1e-3, rel=1e-12)
    # still levelled on the body: no pressure was written into [initial]
    assert "pressure" not in load_toml(path)["initial"]
    assert r.chosen()["best_comfort"]["comfort_wk_rms_m_s2"] == r.to_pandas()["comfort_wk_rms_m_s2"].min()


def test_optimize_bad_input():
    base = load_toml(EXAMPLE)
    v = [parse_vary("valve[0].area=2mm^2:10mm^2", base)]
    road = iso8608("B", 10.0, seed=1)
    with pytest.raises(ValueError, match="unknown objective 'comfrot'; did you mean 'comfort'"):
        optimize(base, v, road, 20.0, objectives=["comfrot", "judder"])
    with pytest.raises(ValueError, match="at least two objectives"):
        optimize(base, v, road, 20.0, objectives=["judder"])
    with pytest.raises(ValueError, match="speed = -1"):
        optimize(base, v, road, -1.0)
    # every bound must give a valid configuration: refused before any evaluation
    with pytest.raises(
        ValueError,
        match=r"--vary vehicle.wheel_mass: the bound LOW = 0 kg gives an invalid "
        r"configuration: .*expected a positive mass",
    ):
        optimize(base, [parse_vary("vehicle.wheel_mass=0kg:50kg", base)], road, 20.0)


# -- CLI -------------------------------------------------------------------------------------


@pytest.fixture
def vehicle_cli(cli):
    """``airspring vehicle optimize ...``."""
    return lambda *args: cli("vehicle", "optimize", *args)


@pytest.fixture
def road_file(tmp_path):
    p = tmp_path / "road.csv"
    write_road(iso8608("B", 15.0, seed=2), p)
    return p


def test_cli_tiny_run(vehicle_cli, road_file, tmp_path):
    out = tmp_path / "out"
    r = vehicle_cli(
        EXAMPLE,
        "--vary",
        "valve[0].area=2mm^2:10mm^2",
        "--road",
        road_file,
        "--speed",
        "54",
        "--population",
        "3",
        "--generations",
        "1",
        "--judder-points",
        "2",
        "--workers",
        "1",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    names = {p.name for p in out.iterdir()}
    assert {"pareto.csv", "evaluations.csv", "pareto.png", "summary.json"} <= names
    import pandas as pd

    ev = pd.read_csv(out / "evaluations.csv")
    assert len(ev) == 3 and "valve[0].area_mm2" in ev.columns
    if (out / "knee.toml").exists():
        build_quarter_car(load_toml(out / "knee.toml"))


@pytest.mark.parametrize(
    "args,match",
    [
        (
            ["--vary", "valve[0].aera=1mm^2:2mm^2"],
            "--vary valve[0].aera=1mm^2:2mm^2: valve[0].aera: unknown key; did you mean 'area'?",
        ),
        (["--vary", "valve[0].area=1bar:2bar"], "expected an area"),
        (["--vary", "chamber[middle].volume=1L:2L"], "no [[chamber]] named 'middle'"),
        (["--vary", "valve[0].area=1mm^2:2mm^2", "--speed", "0"], "--speed = 0 km/h"),
        (
            ["--vary", "valve[0].area=1mm^2:2mm^2", "--objective", "comfort", "--objective", "judr"],
            "did you mean 'judder'",
        ),
        (["--vary", "valve[0].area=1mm^2:2mm^2", "--population", "1"], "--population = 1"),
    ],
)
def test_cli_bad_input(vehicle_cli, road_file, tmp_path, args, match):
    out = tmp_path / "out"
    full = ["--road", road_file, "--speed", "50", "--out", out] + args
    if "--speed" in args:
        full = ["--road", road_file, "--out", out] + args
    r = vehicle_cli(EXAMPLE, *full)
    assert r.exit_code == 2, r.stdout
    assert r.stderr.startswith("error: ") and match in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_cli_bad_road_and_body(vehicle_cli, tmp_path):
    out = tmp_path / "out"
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,height_mm\n0,1\n1,nan\n2,1\n3,1\n")
    r = vehicle_cli(EXAMPLE, "--vary", "valve[0].area=1mm^2:2mm^2", "--road", bad, "--speed", "50", "--out", out)
    assert r.exit_code == 2 and "bad.csv: row 2" in r.stderr and not out.exists()
    weak = tmp_path / "weak.toml"
    weak.write_text(EXAMPLE.read_text().replace("[initial]\n", '[initial]\npressure = "1.5 bar"\n'))
    good = tmp_path / "road.csv"
    write_road(iso8608("A", 10.0, seed=1), good)
    r = vehicle_cli(weak, "--vary", "valve[0].area=1mm^2:2mm^2", "--road", good, "--speed", "50", "--out", out)
    assert r.exit_code == 2 and "weak.toml" in r.stderr and "initial.pressure" in r.stderr and not out.exists()


def test_judder_counts_stalled_points_below_the_residual_tolerance():
    import pandas as pd

    from airspring.vehicle.optimize import JUDDER_RESIDUAL_TOL, OBJECTIVES, _judder_usable

    t = pd.DataFrame(
        {
            "wheel_load_ratio": [0.01, 0.05, 0.9],
            "converged": [True, False, False],
            "residual": [5e-8, 0.5 * JUDDER_RESIDUAL_TOL, 2e-3],
        }
    )
    assert _judder_usable(t).tolist() == [True, True, False]
    # the largest wheel-load ratio among the usable points (the 2e-3 point is left out)
    assert OBJECTIVES["judder"].value(None, t) == 0.05


def test_judder_response_is_refined_at_its_peak():
    from airspring.vehicle import load_quarter_car
    from airspring.vehicle.optimize import _judder_response, _judder_usable

    t = _judder_response(load_quarter_car(EXAMPLE), 3e-4, np.geomspace(5.0, 30.0, 11))
    assert len(t) == 11 + 2 + 2
    f = t["frequency_hz"].to_numpy()
    assert np.all(np.diff(f) > 0)
    ok = t[_judder_usable(t)]
    k = int(np.flatnonzero(f == ok.loc[ok["wheel_load_ratio"].idxmax(), "frequency_hz"])[0])
    # two halvings of the 18 % log spacing beside the peak: neighbours within 4.6 %
    neighbours = [f[j] for j in (k - 1, k + 1) if 0 <= j < len(f)]
    assert all(max(g / f[k], f[k] / g) < 1.046 for g in neighbours)
