"""Level control (airspring.physics.level): the fill and bleed flows, their balances, their switches, the held height.

The heated state is made cheaply and exactly: the car rests on a flat road with the ambient 40 K above the gas's
initial temperature, so the gas warms towards the ambient through its walls (time constant m c_v/(h A_W), about
6 s) and lifts the body as the dissipation of a drive would, to a known final temperature.
"""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import airspring as asp
from airspring.excitation import Sampled
from airspring.physics.level import LevelControl
from airspring.vehicle.car import settled_masses
from test_control import _bad

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "quarter_car.toml"
RIG = ROOT / "examples" / "lfd_2chamber.toml"
LEVEL = (
    '\n[level_control]\nheight = "0 mm"\ndead_band = "2 mm"\nfill_rate = "1 g/s"\nbleed_rate = "1 g/s"\ndelay = "1 s"\n'
)
CONTROLLER = LevelControl(fill_rate=1e-3, bleed_rate=1e-3, delay=1.0, height=0.0, dead_band=2e-3)


class _Flat:
    """A flat road of 60 m (60 s at 1 m/s)."""

    length = 60.0

    def excitation(self, v):
        x = np.linspace(0.0, self.length, 61)
        return Sampled(x / v, np.zeros_like(x))


@pytest.fixture(scope="module")
def car():
    return asp.load_quarter_car(CAR)


def _hot(car, level=None):
    lfd = car.lfd
    return car.replace(
        lfd=dataclasses.replace(lfd, ambient_temperature=lfd.initial_temperature + 40.0, level_control=level)
    )


@pytest.fixture(scope="module")
def heated(car):
    """The heated car without and with the level controller (60 s; the latter at 1 kHz output)."""
    return asp.ride(_hot(car), _Flat(), 1.0, fs=100.0), asp.ride(_hot(car, CONTROLLER), _Flat(), 1.0, fs=1000.0)


def _static_pressure(car) -> float:
    """The chambers' pressure at the cold static equilibrium [Pa] (the pressure that carries the body)."""
    lfd, z = car.lfd, car.equilibrium_compression
    m = settled_masses(lfd, z)
    return float(m[0] * lfd.gas.gas_constant * lfd.initial_temperature / lfd.chambers[0].volume_at(z))


def test_air_mass_and_energy_balances_close(car, heated):
    """The air mass changes by the air fed, sum m_i - m_fed = m_0, and the gas's energy by the volume work, the
    heat and the enthalpy fed, Delta U = W_pV + Q_in + H_fed: both are linear invariants of the equations, so the
    integrator keeps them to round-off (measured 1.6e-13 of the mass and 6e-14 of Delta U; asserted 1e-11) over a
    ride that bleeds 3.5 g of 29.8 g; m_fed is the integral of the commanded flow (checked switch by switch in
    test_the_switches_land_on_the_band)."""
    _, r = heated
    m0 = car.lfd.initial_masses().sum()
    assert np.max(np.abs(r.air_mass - m0 - r.air_fed)) < 1e-11 * m0
    e = r.energy_balance()
    assert e["air_fed_kg"] < -3e-3  # it bled air: the balances are not trivially met
    du = e["gas_energy_change_j"]
    assert du == pytest.approx(e["volume_work_j"] + e["heat_in_j"] + e["enthalpy_in_j"], abs=1e-11 * abs(du))
    # the bled air carries the chamber's enthalpy, c_p T m: between c_p T_0 and c_p T_a per kg
    cp = car.lfd.gas.cp
    h_per_kg = e["enthalpy_in_j"] / e["air_fed_kg"]
    assert cp * car.lfd.initial_temperature < h_per_kg < cp * (car.lfd.initial_temperature + 40.0)
    assert abs(r.summary()["energy_residual_rel"]) < 1e-5 or e["road_work_j"] == 0.0
    assert abs(e["residual_j"]) < 1e-6  # the mechanical balance on a flat road (no road work): to 1e-6 J


def test_the_heated_lift_and_the_height_the_controller_holds(car, heated):
    """Without the controller the warmed gas lifts the body by the closed form of a closed LFD at the static
    pressure p_s: sum_i (V_i(0) - A_i z)/T_i = m_0 R/p_s (-z = V_0 (T/T_0 - 1)/(A_1 + A_2) at one temperature),
    measured 50.81 mm against 50.82 mm at the final temperatures (asserted 0.1 %: the gas is 0.4 K short of the
    ambient). With it the height ends within the band (1.35 mm of 2 mm), and the air mass is the one that
    carries the load there at the warm temperatures, sum_i p_s V_i(z)/(R T_i), to 2.5e-6 (asserted 1e-4: the
    body still settles by micrometres)."""
    free, held = heated
    lfd = car.lfd
    R, ps = lfd.gas.gas_constant, _static_pressure(car)
    T = free.temperature[-1]
    assert np.all(T > lfd.initial_temperature + 39.0)
    m0 = lfd.initial_masses().sum()
    A = np.array([c.bearing_area(0.0) for c in lfd.chambers])
    V = np.array([c.volume_at(0.0) for c in lfd.chambers])
    z = (np.sum(V / T) - m0 * R / ps) / np.sum(A / T)
    assert -free.stroke[-1] == pytest.approx(-z, rel=1e-3)
    assert -free.stroke[-1] > 0.05
    h, b = -held.stroke[-1], CONTROLLER.dead_band
    assert abs(h - CONTROLLER.height) < b
    assert abs(held.level_height[-1] - CONTROLLER.height) < b
    zh = held.stroke[-1] + car.equilibrium_compression
    T = held.temperature[-1]
    expected = sum(ps * c.volume_at(zh) / (R * t) for c, t in zip(lfd.chambers, T))
    assert held.air_mass[-1] == pytest.approx(expected, rel=1e-4)
    assert held.air_mass[-1] < 0.9 * m0  # it gave off more than a tenth of its air


def test_the_switches_land_on_the_band(heated):
    """Between switches the air fed is linear in time (a constant flow), so across each change of the commanded
    flow the air fed over the sample interval locates the switch: it sits where the filtered height crosses the
    band's edge (cubic interpolation of the 1 kHz samples) within 20 us (measured 2e-5 s: the height's
    integration error over its rate, 1e-8 m at 1e-3 m/s; asserted 1e-4 s), while a switch taken at a step's end
    would be off by up to a step (60 s in 7104 steps: 8 ms on average)."""
    _, r = heated
    flow, t, h = r.level_flow, r.time, r.level_height
    changes = np.nonzero(np.diff(flow))[0]
    assert len(changes) >= 8  # it bleeds in pulses as the gas warms
    assert set(np.round(flow * 1e3, 12)) == {0.0, -1.0}  # it bleeds only: the height rises
    miss = []
    for k in changes:
        edge = CONTROLLER.height + CONTROLLER.dead_band
        c = np.polyfit(t[k - 1 : k + 3] - t[k], h[k - 1 : k + 3] - edge, 3)
        roots = [x.real for x in np.roots(c) if abs(x.imag) < 1e-12 and 0.0 <= x.real <= t[k + 1] - t[k]]
        assert len(roots) == 1
        ts = t[k] + roots[0]
        fed = flow[k] * (ts - t[k]) + flow[k + 1] * (t[k + 1] - ts)
        miss.append((r.air_fed[k + 1] - r.air_fed[k] - fed) / CONTROLLER.bleed_rate)
    assert np.max(np.abs(miss)) < 1e-4


def test_fill_from_below_feeds_at_the_supply_temperature(car):
    """A target 10 mm above the static height: the controller fills at once (the filtered height starts at the
    static one), slowly enough (0.1 g/s: 1.3 mm/s, a lag of 1.3 mm) not to overshoot the band, and feeds air at
    the ambient temperature, so the enthalpy fed is c_p T_a per kilogram exactly (the mass and the enthalpy fed
    integrate the same switched flow; to 1e-12)."""
    lc = dataclasses.replace(CONTROLLER, height=0.01, fill_rate=1e-4)
    r = asp.ride(car.replace(lfd=car.lfd.replace(level_control=lc)), _Flat(), 2.0, fs=100.0)
    e = r.energy_balance()
    assert r.level_flow[0] == pytest.approx(1e-4) and e["air_fed_kg"] > 0
    assert np.all(r.level_flow >= 0.0) and r.level_flow[-1] == 0.0  # filled, stopped in the band, never bled
    cp, ta = car.lfd.gas.cp, car.lfd.ambient_temperature
    assert e["enthalpy_in_j"] == pytest.approx(cp * ta * e["air_fed_kg"], rel=1e-12)
    assert abs(-r.stroke[-1] - lc.height) < lc.dead_band  # it reached the raised band


def test_the_jacobian_of_the_level_states_matches_finite_differences():
    """The bled enthalpy's partials by the chamber's mass and energy and the lag's -1/tau (by h_f and, through
    the chain rule, by the body and the wheel), bleeding (h_f above the band), against forward differences
    (step 1.5e-8 relative: error ~1e-7 of the column scale)."""
    from airspring.excitation import Harmonic
    from airspring.numerics.kernels import pack
    from helpers_models import reference
    from test_jacobian import MODES, _assert_columns_close, _derivatives, _state

    model = reference().replace(level_control=CONTROLLER)
    P = pack(model, Harmonic(2e-3, 3.0), **MODES["quarter_car"])
    lay = P.layout
    for dp in (0.05, -2e-4):
        y = _state(model, P, dp, dT=4.0)
        y[lay["mechanics"]] = [1e-3, -0.05, 3e-3, 0.12]
        y[lay["level"].start] = 5e-3  # above the band: bleeding
        hist = np.zeros(P.nj + 1)
        ja, fa, used = _derivatives(model, P, y, hist, 0.03, True)
        jf, ff, _ = _derivatives(model, P, y, hist, 0.03, False)
        assert used == 0
        _assert_columns_close(P, ja, jf, 2e-5)
        i = lay["level"].start
        assert ja[i, i] == -1.0 / CONTROLLER.delay
        assert np.max(np.abs(fa - ff)) < 2e-5 * np.abs(ff).max()


def test_without_a_controller_the_layout_is_unchanged(car):
    """No [level_control]: no level states, no switching functions and no output columns beyond those of the
    LFD without it (the engine's results for such models are bit-identical to before: the golden numbers)."""
    from airspring.excitation import Harmonic

    P = car.pack(Harmonic(1e-3, 1.0))
    with_lc = car.replace(lfd=car.lfd.replace(level_control=CONTROLLER)).pack(Harmonic(1e-3, 1.0))
    lay, lay_lc = P.layout, with_lc.layout
    assert lay["level"] == slice(lay["control"].stop, lay["control"].stop)
    assert lay_lc["size"] == lay["size"] + 3 and with_lc.n_outputs == P.n_outputs + 5
    assert P.n_level == 0 and with_lc.n_level == 1


def test_the_table_is_read_in_units_and_written_back(tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(CAR.read_text() + LEVEL + 'chamber = "lower"\n')
    lc = asp.load_quarter_car(p).lfd.level_control
    assert (lc.height, lc.dead_band, lc.fill_rate, lc.bleed_rate, lc.delay, lc.chamber) == (
        0.0,
        2e-3,
        1e-3,
        1e-3,
        1.0,
        1,
    )
    p.write_text(CAR.read_text() + LEVEL)
    car = asp.load_quarter_car(p)
    assert car.lfd.level_control.chamber == 0  # by default the chamber with the largest bearing area: "upper"
    from airspring.io.config import model_to_dict

    assert model_to_dict(car.lfd)["level_control"]["chamber"] == "upper"


@pytest.fixture
def road_csv(tmp_path):
    x = np.arange(0.0, 20.0, 0.05)
    p = tmp_path / "road.csv"
    p.write_text("distance_m,height_mm\n" + "".join(f"{a:.3f},{1.0 * np.sin(a):.5f}\n" for a in x))
    return p


@pytest.mark.parametrize(
    "change, match",
    [
        (('fill_rate = "1 g/s"', 'fill_rate = "0 g/s"'), "level_control.fill_rate"),
        (('bleed_rate = "1 g/s"', 'bleed_rate = "-1 g/s"'), "level_control.bleed_rate"),
        (('delay = "1 s"', 'delay = "0 s"'), "level_control.delay"),
        (('dead_band = "2 mm"', 'dead_band = "-1 mm"'), "level_control.dead_band"),
        (('dead_band = "2 mm"', 'dead_band = "2 g/s"'), "level_control.dead_band"),
        (('delay = "1 s"', 'delai = "1 s"'), "did you mean 'delay'"),
        (('delay = "1 s"', 'delay = "1 s"\nchamber = "uper"'), "did you mean 'upper'"),
        (('fill_rate = "1 g/s"\n', ""), "level_control.fill_rate: missing"),
    ],
)
def test_bad_level_control_tables_are_refused(cli, tmp_path, road_csv, change, match):
    p = tmp_path / "car.toml"
    p.write_text(CAR.read_text() + LEVEL.replace(*change))
    _bad(cli, tmp_path, "vehicle", "ride", p, "--road", road_csv, "--speed", "50", match=match)


def test_a_level_controller_without_a_body_is_refused(cli, tmp_path):
    """The rig's prescribed stroke has no body whose height could be held (an LFD-only configuration); the
    periodic response has no periodic state with air fed or bled; the engine refuses the rig too."""
    p = tmp_path / "rig.toml"
    p.write_text(RIG.read_text() + LEVEL)
    _bad(cli, tmp_path, "harmonic", p, "--amplitude", "1", "--frequency", "2", match="level_control")
    q = tmp_path / "car.toml"
    q.write_text(CAR.read_text() + LEVEL)
    _bad(cli, tmp_path, "vehicle", "response", q, "--amplitude", "1", "--frequency", "2", match="level_control")
    with pytest.raises(ValueError, match="level_control"):
        asp.characterize(asp.load_config(RIG).replace(level_control=CONTROLLER), 1e-3, 2.0)


def test_ride_and_drive_report_the_air_mass(cli, tmp_path, road_csv):
    """ride.csv and duty.csv gain the air mass columns with a controller; the summaries its start and end."""
    p = tmp_path / "car.toml"
    p.write_text(CAR.read_text() + LEVEL)
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", p, "--road", road_csv, "--speed", "50", "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "ride.csv")
    assert {"level_height_mm", "level_flow_g_s", "air_mass_g", "air_fed_g"} <= set(df.columns)
    assert df["air_mass_g"].iloc[0] == pytest.approx(asp.load_quarter_car(p).lfd.initial_masses().sum() * 1e3)
    s = json.loads((out / "summary.json").read_text())
    assert s["air_mass_end_g"] == pytest.approx(df["air_mass_g"].iloc[-1])
    out = tmp_path / "drive"
    r = cli("vehicle", "ride", p, "--road", road_csv, "--speed", "50", "--duration", "0.5", "--every", "15")
    assert r.exit_code == 0, r.stderr
    r = cli(
        "vehicle", "ride", p, "--road", road_csv, "--speed", "50", "--duration", "0.5", "--every", "15", "--out", out
    )
    duty = pd.read_csv(out / "duty.csv")
    assert list(duty.columns[-4:-2]) == ["air_mass_g", "air_fed_g"]
    assert len(duty) == 2
    s = json.loads((out / "summary.json").read_text())
    assert s["level_control"] and s["air_mass_final_g"] == pytest.approx(duty["air_mass_g"].iloc[-1])
