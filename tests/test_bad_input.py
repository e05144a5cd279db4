"""Bad input that gets through: each case as the user met it, on the CLI and in Python.

Every user mistake: exit status 2, one ``error: ...`` line on stderr naming the key or option, the
value and what was expected, no traceback, nothing computed or written.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

from airspring import LFD
from airspring.analysis import linear as L
from airspring.io.config import ConfigError, build_model, load_toml
from airspring.io.quantities import format_toml
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import LinearValve, OrificeValve, PressureLimitingValve


@pytest.fixture
def reference(reference_config_path):
    return load_toml(reference_config_path)


def _write(tmp_path, data, name="bad.toml"):
    path = tmp_path / name
    path.write_text(format_toml(data))
    return path


def _set(data, path, value):
    d = data
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return data


def _one_error_line(r):
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


# -- inf in any quantity -------------------------------------------------------------------------

INF_CASES = [
    (("ambient", "pressure"), "inf bar", "ambient.pressure"),
    (("initial", "pressure"), "inf bar", "initial.pressure"),
    (("initial", "pressure"), "-inf bar", "initial.pressure"),
    (("ambient", "temperature"), "inf K", "ambient.temperature"),
    (("initial", "temperature"), "inf degC", "initial.temperature"),
    (("heat_transfer", "coefficient"), "inf W/(m^2*K)", "heat_transfer.coefficient"),
    (("gas", "kappa"), math.inf, "gas.kappa"),
    (("gas", "kappa"), "inf", "gas.kappa"),
    (("gas", "gas_constant"), "inf J/(kg*K)", "gas.gas_constant"),
    (("chamber", 0, "volume"), "inf L", "chamber[0].volume"),
    (("chamber", 1, "wall_area"), "inf cm^2", "chamber[1].wall_area"),
    (("chamber", 0, "displacement_area"), "-inf cm^2", "chamber[0].displacement_area"),
    (
        ("chamber", 0, "bearing_area"),
        {"z": ["0 mm", "10 mm"], "value": ["200 cm^2", "inf cm^2"]},
        "chamber[0].bearing_area.value[1]",
    ),
    (("valve", 0, "area"), "inf mm^2", "valve[0].area"),
    (("valve", 0, "discharge_coefficient"), math.inf, "valve[0].discharge_coefficient"),
    (("valve", 0, "schedule"), {"time": ["0 s", "1 s"], "area": ["1 mm^2", "inf mm^2"]}, "valve[0].schedule.area[1]"),
    (("element",), [{"kind": "spring", "stiffness": "inf N/mm"}], "element[0].stiffness"),
    (
        ("element",),
        [{"kind": "maxwell", "stiffness": ["1 N/mm"], "relaxation_time": ["inf s"]}],
        "element[0].relaxation_time[0]",
    ),
    (("solver",), {"rtol": math.inf}, "solver.rtol"),
]


@pytest.mark.parametrize("path, value, key", INF_CASES, ids=[c[2] + "=" + str(c[1]) for c in INF_CASES])
def test_inf_is_rejected_at_load_with_the_key(reference, path, value, key):
    data = _set(copy.deepcopy(reference), path, value)
    if path[-1] == "schedule":
        del data["valve"][0]["area"]
    with pytest.raises(ConfigError) as err:
        build_model(data, source="my.toml")
    msg = str(err.value)
    assert msg.startswith(f"my.toml: {key} = "), msg
    assert "finite" in msg, msg


@pytest.mark.parametrize("command", [("check",), ("linear",), ("harmonic", "-a", 1, "-f", 2)])
def test_inf_on_the_cli(cli, reference, tmp_path, command):
    # today: "configuration OK" with NaN results, "array must not contain infs or NaNs", or a traceback
    for path, value, key in [
        (("ambient", "pressure"), "inf bar", "ambient.pressure"),
        (("chamber", 0, "volume"), "inf L", "chamber[0].volume"),
        (("gas", "kappa"), math.inf, "gas.kappa"),
    ]:
        cfg = _write(tmp_path, _set(copy.deepcopy(reference), path, value))
        out = tmp_path / "out"
        extra = ("--out", out) if command[0] == "harmonic" else ()
        line = _one_error_line(cli(command[0], cfg, *command[1:], *extra))
        assert f"{key} = " in line and "finite" in line, line
        assert not out.exists()


# -- valve coefficients --------------------------------------------------------------------------


def _pressure_limiting(reference, **extra):
    data = copy.deepcopy(reference)
    data["valve"] = [
        {
            "between": ["upper", "lower"],
            "kind": "pressure_limiting",
            "opening_pressure": "0.2 bar",
            "area_resilience": "2e-11 m^2/Pa",
            "max_area": "5 mm^2",
            "leak_area": "0.5 mm^2",
            **extra,
        }
    ]
    return data


@pytest.mark.parametrize(
    "ratio, words", [(1.5, "and 1"), (1.0, "and 1"), (0.3, "critical ratio (0.5283 for kappa = 1.4)"), (-0.1, "and 1")]
)
def test_pressure_limiting_laminar_ratio_is_validated(cli, reference, tmp_path, ratio, words):
    # today 1.5 passes `check`, then `harmonic` crashes
    cfg = _write(tmp_path, _pressure_limiting(reference, laminar_pressure_ratio=ratio))
    for command in (("check",), ("harmonic", "-a", 1, "-f", 2)):
        line = _one_error_line(cli(*command[:1], cfg, *command[1:]))
        assert "valve[0]" in line and f"laminar_pressure_ratio = {ratio}" in line and words in line, line


def test_laminar_ratio_against_the_critical_ratio_of_the_models_gas(reference):
    # pi* = (2/(kappa+1))^(kappa/(kappa-1)): 0.5283 for air, 0.4871 for a monatomic gas (kappa = 5/3);
    # pi_lam = 0.5 suits the second gas but not the first
    data = _set(copy.deepcopy(reference), ("valve", 0, "laminar_pressure_ratio"), 0.5)
    with pytest.raises(ConfigError, match=r"critical ratio \(0\.5283 for kappa = 1\.4\)"):
        build_model(data)
    assert build_model(_set(data, ("gas", "kappa"), 5 / 3)).valves[0].laminar_pressure_ratio == 0.5
    # the same check in Python, where the network (and so kappa) is known
    ch = [Chamber("a", 1e-3, AreaTable.constant(0.01), AreaTable.constant(0.01))] * 1 + [
        Chamber("b", 1e-3, AreaTable.constant(0.0), AreaTable.constant(0.0))
    ]
    with pytest.raises(ValueError, match="critical ratio"):
        LFD(ch, [OrificeValve(("a", "b"), area=1e-6, laminar_pressure_ratio=0.5)])


@pytest.mark.parametrize("kind", ["orifice", "pressure_limiting"])
def test_discharge_coefficient_above_one_is_not_physical(cli, reference, tmp_path, kind):
    data = (
        _set(copy.deepcopy(reference), ("valve", 0, "discharge_coefficient"), 1.2)
        if kind == "orifice"
        else _pressure_limiting(reference, discharge_coefficient=1.2)
    )
    line = _one_error_line(cli("check", _write(tmp_path, data)))
    assert "valve[0]" in line and "discharge_coefficient = 1.2" in line and "not physical" in line, line
    with pytest.raises(ValueError, match="not physical"):
        (OrificeValve if kind == "orifice" else PressureLimitingValve)((0, 1), discharge_coefficient=1.01)
    # 1 is the ideal nozzle
    assert OrificeValve((0, 1), area=1e-6, discharge_coefficient=1.0).discharge_coefficient == 1.0


# -- a chamber joined to nothing -----------------------------------------------------------------

A3, V3 = 0.005, 0.5e-3  # the closed chamber: 50 cm^2, 0.5 L


def _with_closed_chamber(reference):
    data = copy.deepcopy(reference)
    data["chamber"].append(
        {"name": "closed", "volume": "0.5 L", "displacement_area": "50 cm^2", "wall_area": "100 cm^2"}
    )
    return data


def test_closed_chamber_c0_per_group(reference):
    m = build_model(_with_closed_chamber(reference))
    kp = 1.4 * 9e5
    c0_groups = kp * (0.02 - 0.012) ** 2 / 3e-3 + kp * A3**2 / V3  # upper+lower joined, closed alone
    lumped = kp * (0.02 - 0.012 + A3) ** 2 / (3e-3 + V3)  # the old, wrong value: 60.84 N/mm
    assert c0_groups == pytest.approx(89880.0, rel=1e-12)
    assert L.c0(m) == pytest.approx(c0_groups, rel=1e-12)  # closed forms, rounding only
    assert L.c0(m) / lumped > 1.47
    assert list(L.chamber_groups(m)) == [0, 0, 1]
    # c0 is the f -> 0 limit of the exact linearization (adiabatic, so no isothermal drift)
    adiabatic = m.replace(heat_transfer_coefficient=0.0)
    assert L.complex_stiffness(adiabatic, 1e-7, elements=False).real == pytest.approx(c0_groups, rel=1e-9)


def test_closed_chamber_c0_against_a_simulation(reference):
    from airspring.analysis.harmonic import characterize

    data = _with_closed_chamber(reference)
    data["heat_transfer"]["coefficient"] = "0 W/(m^2*K)"
    data["valve"] = [{"between": ["upper", "lower"], "kind": "linear", "conductance": "4e-7 kg/(s*Pa)"}]
    m = build_model(data)
    f = 0.05  # f0 of the valve ~10 Hz: f/f0 = 0.005
    k = L.complex_stiffness(m, f, elements=False)
    # 1e-3: the open-valve limit is reached up to (f/f0)^2 (c_inf/c0) ~ 2e-4 and the phase lag (~3e-4)
    assert abs(k) == pytest.approx(L.c0(m), rel=1e-3)
    # adiabatic with a valve: no periodic state; the rig protocol and the cycle at the energy at rest
    for r in (characterize(m, 1e-4, f, protocol="cycles", cycles=3), characterize(m, 1e-4, f, protocol="fixed_energy")):
        # 0.1 mm: the gas nonlinearity (kappa A z/V ~ 2e-3) enters c_dyn at second order (~4e-6), the
        # integrator and shooting tolerances below 1e-5 (measured: 6e-6 and 2e-5 off |K|)
        assert r.converged
        assert r.cdyn == pytest.approx(abs(k), rel=1e-4)
        assert r.cdyn == pytest.approx(L.c0(m), rel=1e-3)  # the lumped c0 (60.84 N/mm) is 32 % off


def test_check_says_the_chamber_is_closed(cli, reference, tmp_path):
    r = cli("check", _write(tmp_path, _with_closed_chamber(reference)))
    assert r.exit_code == 0, r.stderr
    assert "closed chamber" in r.stdout and "'closed'" in r.stdout
    assert "89.88" in r.stdout  # c0 per group of joined chambers [N/mm]


# -- --out that cannot be created -----------------------------------------------------------------


def test_out_that_cannot_be_created_is_found_before_computing(cli, reference_config_path, tmp_path):
    # a name of 250 characters is allowed, but the temporary directory next to it (".<name>.tmp-...")
    # is not: today the computation runs and the message names the temporary path
    out = tmp_path / ("x" * 250)
    r = cli("harmonic", reference_config_path, "-a", 1, "-f", 2, "--out", out)
    line = _one_error_line(r)
    assert f"--out {out}" in line and ".tmp-" not in line, line
    assert "computing" not in r.stderr  # nothing computed
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_out_under_a_name_too_long(cli, reference_config_path, tmp_path):
    out = tmp_path / ("y" * 300) / "sub"
    r = cli("sweep", reference_config_path, "-a", 1, "-f", 1, "--out", out)
    line = _one_error_line(r)
    assert f"--out {out}" in line and "cannot be created" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_out_probe_leaves_nothing_behind(cli, reference_config_path, tmp_path):
    out = tmp_path / "a" / "b" / "c"
    # 5 cycles from rest: converged (2 are not, and an unconverged result exits with status 3)
    r = cli("harmonic", reference_config_path, "-a", 1, "-f", 2, "--cycles", 5, "--out", out)
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["loop.csv", "loop.png", "summary.json"]
    assert sorted(p.name for p in (tmp_path / "a" / "b").iterdir()) == ["c"]  # no probe left


def test_check_out_dir_removes_what_it_made(tmp_path):
    from airspring.cli.support import check_out_dir

    check_out_dir(tmp_path / "p" / "q" / "r")
    assert list(tmp_path.iterdir()) == []


# -- amplitudes beyond the linear theory ------------------------------------------------------------


@pytest.mark.parametrize("command", ["check", "linear"])
def test_amplitude_beyond_the_linear_theory(cli, reference_config_path, command):
    line = _one_error_line(cli(command, reference_config_path, "-a", 100))
    # the linear pressure-difference amplitude at the tuning frequency, kappa p0 |A1/V1 - A2/V2| z/sqrt(2),
    # reaches 2 p0 = 18 bar at z = 2 sqrt(2)/(1.4 * 21.33 /m) = 94.70 mm
    assert "--amplitude = 100 mm" in line and "2 p0 = 18 bar" in line and "94.70 mm" in line, line
    assert "harmonic" in line and "75 mm" in line, line  # the stroke: upper chamber empty at 75 mm
    r = cli(command, reference_config_path, "-a", 90)  # below the limit: fine
    assert r.exit_code == 0, r.stderr


def test_amplitude_limit_in_python(reference_config_path):
    from airspring.analysis.scaling import equivalent_tuning_frequency
    from airspring.io.config import load_config

    m = load_config(reference_config_path)
    with pytest.raises(ValueError, match="up to 94.70 mm") as err:
        equivalent_tuning_frequency(m, 0.1)
    assert err.value.amplitude == 0.1
    assert math.isfinite(equivalent_tuning_frequency(m, 0.0946))
    # a linear valve has no such limit (its conductance does not depend on the amplitude)
    lin = m.replace(valves=[LinearValve((0, 1), conductance=1e-7)])
    assert json.dumps(L.linear_summary(lin, [0.1])["f0_equivalent"]) == "null"


def test_inf_in_the_python_api():
    from airspring.physics.gas import Gas

    c = AreaTable.constant
    with pytest.raises(ValueError, match="gas.kappa = inf"):
        Gas(kappa=math.inf)
    with pytest.raises(ValueError, match="volume = inf"):
        Chamber("a", math.inf, c(0.01), c(0.01))
    with pytest.raises(ValueError, match="wall_area = inf"):
        Chamber("a", 1e-3, c(0.01), c(0.01), math.inf)
    ch = [Chamber("a", 1e-3, c(0.01), c(0.01))]
    for key in ("initial_pressure", "ambient_temperature"):
        with pytest.raises(ValueError, match=f"{key} = inf"):
            LFD(ch, **{key: math.inf})
    with pytest.raises(ValueError, match="heat_transfer_coefficient = inf"):
        LFD(ch, heat_transfer_coefficient=math.inf)


# -- errors under their own key ------------------------------------------------------------------

CAR_PATH = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml"

VEHICLE_CASES = [
    ("tire_stiffness", "0 kN/m", "positive stiffness"),
    ("gravity", "-9.81 m/s^2", "positive acceleration"),
    ("wheel_mass", "55 N", "got a force"),
    ("body_mass", "-600 kg", "positive mass"),
    ("tire_damping", "-1 N*s/m", "non-negative damping coefficient"),
]


@pytest.mark.parametrize("key, value, words", VEHICLE_CASES, ids=[c[0] for c in VEHICLE_CASES])
def test_a_vehicle_value_is_named_under_its_own_key(cli, tmp_path, key, value, words):
    # the car is levelled on its body (no initial pressure): the weight M g is read before the LFD is built,
    # and a bad value of any [vehicle] key is named under that key, not under vehicle.body_mass
    path = _write(tmp_path, _set(load_toml(CAR_PATH), ("vehicle", key), value))
    line = _one_error_line(cli("vehicle", "response", path, "-a", 1, "-f", 1))
    assert line.startswith(f'error: {path}: vehicle.{key} = "{value}": ') and words in line
    assert line.count("vehicle.") == 1


@pytest.mark.parametrize("length_m, speed", [(0.003, 50), (20.0, 1e9)], ids=["3 mm road", "speed 1e9"])
def test_a_ride_shorter_than_one_output_interval_names_the_road_and_the_speed(cli, tmp_path, length_m, speed):
    road = tmp_path / "road.csv"
    road.write_text("distance_m,height_mm\n" + "".join(f"{length_m * k / 3:.9g},{k % 2}\n" for k in range(4)))
    line = _one_error_line(cli("vehicle", "ride", CAR_PATH, "--road", road, "--speed", speed, "--out", tmp_path / "o"))
    assert f"--road {road}" in line and f"--speed {speed:g} km/h" in line and "t_out" not in line
    assert "shorter than one output interval (1 ms at 1000 Hz)" in line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("kappa", [100, 1.0, 0.5, 1.67, 1.7])
def test_kappa_outside_the_ideal_gas_range_is_named(cli, reference, tmp_path, kappa):
    # an ideal gas has 1 < kappa <= 5/3 (monatomic: c_p/c_v = (5/2)/(3/2)); 1.67 is above 5/3 = 1.6667
    path = _write(tmp_path, _set(reference, ("gas", "kappa"), kappa))
    line = _one_error_line(cli("check", path))
    assert line.startswith(f"error: {path}: gas.kappa = {float(kappa)!r}: ") and "1 < kappa <= 5/3" in line
    assert "--amplitude" not in line


def test_kappa_at_the_limits_of_the_ideal_gas(reference):
    from airspring.physics.gas import KAPPA_MAX, Gas

    assert KAPPA_MAX == 5 / 3
    assert build_model(_set(reference, ("gas", "kappa"), 5 / 3)).gas.kappa == 5 / 3
    assert build_model(_set(reference, ("gas", "kappa"), 1.0001)).gas.kappa == 1.0001
    with pytest.raises(ValueError, match="1 < kappa <= 5/3"):
        Gas(kappa=math.nextafter(5 / 3, 2.0))


def _road_with_gap(path, gap_steps, step=0.05, n=200):
    """A flat road sampled every ``step`` m with one step ``gap_steps`` times longer after row 100."""
    x = [k * step for k in range(n)]
    x = x[:100] + [v + (gap_steps - 1) * step for v in x[100:]]
    path.write_text("distance_m,height_mm\n" + "".join(f"{v:.9g},0\n" for v in x))
    return path


def test_a_road_gap_longer_than_100_median_steps_is_refused(cli, tmp_path):
    from airspring.vehicle.road import MAX_GAP_STEPS, read_road

    assert MAX_GAP_STEPS == 100
    road = _road_with_gap(tmp_path / "gap.csv", 10000)  # a 500 m gap in a road sampled every 5 cm
    line = _one_error_line(cli("vehicle", "ride", CAR_PATH, "--road", road, "--speed", 50))
    assert f"{road}: a gap of 500 m" in line and "(rows 100 and 101)" in line
    assert "1e+04 times the median step of 0.05 m" in line and "no step longer than 100 median steps" in line
    # the limit itself: 100 median steps are read, 101 refused
    # 199 steps of 5 cm, one of them 100 times as long: (198 + 100) x 0.05 m (1e-9: the 9 digits of the file)
    assert read_road(_road_with_gap(tmp_path / "ok.csv", 100)).length == pytest.approx((198 + 100) * 0.05, 1e-9)
    with pytest.raises(ValueError, match="101 times the median step"):
        read_road(_road_with_gap(tmp_path / "bad.csv", 101))


def test_a_utf8_bom_in_a_toml_file_is_accepted(cli, reference_config_path, tmp_path):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + reference_config_path.read_bytes())
    plain = cli("check", reference_config_path)
    r = cli("check", bom)
    assert r.exit_code == 0, r.stderr
    assert r.stdout.replace(str(bom), "X") == plain.stdout.replace(str(reference_config_path), "X")


@pytest.mark.parametrize(
    "command",
    [("harmonic", "-a", 1, "-f", 1), ("sweep", "-a", 1, "-f", 1, "--workers", 1), ("vehicle ride",)],
    ids=["harmonic", "sweep", "vehicle ride"],
)
def test_an_integration_out_of_steps_names_solver_max_steps(cli, tmp_path, command):
    # three steps cannot integrate a period: the run ends with no result (exit 3) and says which key limits it
    data = _set(load_toml(CAR_PATH), ("solver",), {"max_steps": 3})
    path = _write(tmp_path, data)
    if command[0] == "vehicle ride":
        road = _road_with_gap(tmp_path / "road.csv", 1)
        r = cli("vehicle", "ride", path, "--road", road, "--speed", 50)
    else:
        r = cli(command[0], path, *command[1:])
    assert r.exit_code == 3, r.stderr
    assert "too many steps (more than solver.max_steps = 3 steps in one integration" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "command",
    [
        ("sweep", "REF", "-a", 1, "-f", 1),
        ("vehicle", "response", "CAR", "-a", 1, "-f", 1),
        (
            "vehicle",
            "optimize",
            "CAR",
            "--vary",
            "valve[0].area=1mm^2:20mm^2",
            "--road",
            "ROAD",
            "--speed",
            50,
            "--out",
            "OUT",
        ),
    ],
    ids=["sweep", "vehicle response", "vehicle optimize"],
)
def test_workers_with_a_scheduler_is_one_rule(cli, reference_config_path, tmp_path, command):
    road = _road_with_gap(tmp_path / "road.csv", 1)
    subst = {"REF": reference_config_path, "CAR": CAR_PATH, "ROAD": road, "OUT": tmp_path / "o"}
    args = [subst.get(a, a) if isinstance(a, str) else a for a in command]
    line = _one_error_line(cli(*args, "--workers", 2, "--scheduler", "tcp://127.0.0.1:1"))
    assert line == (
        "error: --workers = 2 and --scheduler tcp://127.0.0.1:1: give one of them (--workers starts "
        "local workers; with --scheduler the dask cluster's workers compute)"
    )
    assert not (tmp_path / "o").exists()
