"""Semi-active control of a valve (airspring.physics.control): the area state, its switching and the controlled car."""

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd
import pytest

import airspring as asp
from airspring.physics.control import CONTROL_KINDS, Controller, Skyhook, register_control_kind, unregister_control_kind

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "quarter_car.toml"
RIG = ROOT / "examples" / "lfd_2chamber.toml"
SKYHOOK = (
    '\n[control]\nkind = "skyhook"\nvalve = 0\non_area = "1.5 mm^2"\noff_area = "40 mm^2"\ntime_constant = "10 ms"\n'
)


def _controlled(car, controller):
    return car.replace(lfd=car.lfd.replace(controls=(controller,)))


def _with_area(car, area):
    return car.replace(lfd=car.lfd.replace(valves=(car.lfd.valves[0].with_area(area),)))


@pytest.fixture(scope="module")
def car():
    return asp.load_quarter_car(CAR)


@pytest.fixture(scope="module")
def road():
    return asp.iso8608("B", 60.0, seed=3)


@dataclass(frozen=True)
class _BodyMoving(Controller):
    """A kind from outside the package: on while the body moves, s = v_b^2 (> 0 but at isolated instants)."""

    kind: ClassVar[str] = "body_moving_test"

    def weights(self):
        return (1.0, 0.0, 0.0)


@pytest.fixture
def body_moving():
    register_control_kind(_BodyMoving)
    yield _BodyMoving
    unregister_control_kind(_BodyMoving.kind)


def test_equal_areas_give_the_passive_ride(car, road):
    """A controller whose on and off areas are the valve's own area leaves the ride as it is: its area state
    stays at that area (A' = 0; to round-off), only the integrator's steps differ (an extra state in the error norm,
    steps landing on the signal's sign changes), so the rms figures agree to the ride's tolerance (rtol 1e-6:
    the global error is some 1e-5 of the figures; measured 3e-7)."""
    a = car.lfd.valves[0].area
    passive = asp.ride(car, road, speed=60 / 3.6)
    ctl = asp.ride(_controlled(car, Skyhook(valve=0, on_area=a, off_area=a, time_constant=0.01)), road, speed=60 / 3.6)
    np.testing.assert_allclose(ctl.valve_area, a, rtol=1e-9)  # A' = 0; the stages' LU solve adds round-off
    sp, sc = passive.summary(), ctl.summary()
    for key in ("body_accel_rms_m_s2", "wheel_load_ratio_rms", "stroke_dynamic_rms_mm"):
        assert sc[key] == pytest.approx(sp[key], rel=1e-4), key
    assert np.max(np.abs(ctl.body_accel - passive.body_accel)) < 1e-3 * np.max(np.abs(passive.body_accel))


def test_skyhook_lowers_the_body_resonance_against_the_passive_soft_valve(car):
    """On/off skyhook (Karnopp): the valve closes (1.5 mm^2) only while the LFD's force opposes the body's
    motion in space and stays open (40 mm^2, soft) otherwise, so it damps the body's resonance: the body
    acceleration in the band of the body mode (0.5-2 Hz, Welch) falls below that of the passive car with the
    soft valve (measured -21 %; asserted -10 %), and far below that of the passive car with the hard valve in
    total (measured 0.92 against 4.2 m/s^2; asserted half). Its total rms stays above the soft passive car's
    (0.92 against 0.52 m/s^2): each switch jumps the force (the on/off skyhook's known harshness), and a closed
    LFD valve stiffens the spring (the chambers decouple) as much as it damps."""
    from scipy.signal import welch

    road = asp.iso8608("B", 200.0, seed=3)

    def band(r):
        f, p = welch(r.body_accel, r.fs, nperseg=4096)
        m = (f >= 0.5) & (f < 2.0)
        return np.sqrt(np.trapezoid(p[m], f[m]))

    sky = asp.ride(
        _controlled(car, Skyhook(valve=0, on_area=1.5e-6, off_area=40e-6, time_constant=0.01)), road, speed=60 / 3.6
    )
    soft = asp.ride(_with_area(car, 40e-6), road, speed=60 / 3.6)
    hard = asp.ride(_with_area(car, 1.5e-6), road, speed=60 / 3.6)
    assert band(sky) < 0.9 * band(soft)
    assert sky.summary()["body_accel_rms_m_s2"] < 0.5 * hard.summary()["body_accel_rms_m_s2"]
    assert abs(sky.summary()["energy_residual_rel"]) < 1e-4  # the energy balance still closes


def test_a_kind_from_outside_and_the_exact_lag(car, road, body_moving):
    """With a signal positive once the body moves (v_b^2) the command is the on area from the start, so the
    area follows the closed form A(t) = A_on + (A_off - A_on) exp(-t/tau) over the whole ride; the integrator
    holds it to its tolerance (rtol 1e-6 of the area scale: 1e-4 of the span allowed for the dense output)."""
    tau, on, off = 0.05, 2e-6, 30e-6
    assert CONTROL_KINDS["body_moving_test"] is body_moving
    r = asp.ride(
        _controlled(car, body_moving(valve=0, on_area=on, off_area=off, time_constant=tau)),
        road,
        speed=60 / 3.6,
        fs=2000.0,
    )
    exact = on + (off - on) * np.exp(-r.time / tau)
    assert np.max(np.abs(r.valve_area[:, 0] - exact)) < 1e-4 * (off - on)
    assert np.all(r.valve_command[1:, 0] == on)


def test_a_short_time_constant_follows_the_command(car, road):
    """tau = 0.1 ms against 0.5 ms between output samples: one sample after a switch the area is within
    exp(-5) ~ 0.7 % of the command, so all but the samples right after a switch sit on it (< 1 % of the span)."""
    on, off = 1.5e-6, 40e-6
    r = asp.ride(
        _controlled(car, Skyhook(valve=0, on_area=on, off_area=off, time_constant=1e-4)),
        road,
        speed=60 / 3.6,
        fs=2000.0,
    )
    a, cmd = r.valve_area[:, 0], r.valve_command[:, 0]
    close = np.abs(a - cmd) < 0.01 * (off - on)
    switched = np.r_[True, cmd[1:] != cmd[:-1]]
    assert np.all(close | switched | np.r_[True, switched[:-1]])
    assert 0.2 < np.mean(cmd == on) < 0.8  # the skyhook switches back and forth on a road


def test_the_lag_is_exact_between_switches_and_the_switches_land_on_the_signal(car):
    """From the output at 20 kHz (the engine's measured velocities and its area state), independently of the
    engine's switching functions:

    * between two samples with the same command the area follows the lag's closed form,
      A(t + dt) = A_cmd + (A(t) - A_cmd) exp(-dt/tau), to 1e-6 of the span (the integrator's tolerance;
      measured in 99.97 % of the pairs, asserted 99.9 %);
    * across a sign change of the signal v_b (v_b - v_w) (located between the samples by linear
      interpolation, error ~ dt^2) the area's kink, inferred from the closed form on both sides, sits within
      1 us of the zero in 90 % of the switches (measured median 0.07 us, 90th percentile 0.22 us; a switch
      misplaced by a step of 1 ms would show as 1000 us). The exceptions are a pulse of the signal shorter
      than a step (0.35 ms, at a body velocity of 1e-4 m/s) that the integrator passes over: its switching
      functions see sign changes at the steps' ends only."""
    tau, on, off = 0.01, 1.5e-6, 40e-6
    road = asp.iso8608("B", 20.0, seed=5)
    r = asp.ride(
        _controlled(car, Skyhook(valve=0, on_area=on, off_area=off, time_constant=tau)),
        road,
        speed=60 / 3.6,
        fs=20000.0,
    )
    t, a, vb = r.time, r.valve_area[:, 0], r.body_velocity
    s = vb * (vb - r.wheel_velocity)
    cmd = np.where(s > 0, on, off)
    np.testing.assert_array_equal(cmd, r.valve_command[:, 0])
    flip = cmd[1:] != cmd[:-1]
    assert flip.sum() > 20  # it switches many times on the road
    lag = cmd[:-1] + (a[:-1] - cmd[:-1]) * np.exp(-np.diff(t) / tau)
    assert np.mean(np.abs(a[1:] - lag)[~flip] < 1e-6 * (off - on)) > 0.999
    miss = []
    for k in np.nonzero(flip)[0]:
        ts = t[k] + s[k] / (s[k] - s[k + 1]) * (t[k + 1] - t[k])
        a_s = cmd[k] + (a[k] - cmd[k]) * np.exp(-(ts - t[k]) / tau)
        a1 = cmd[k + 1] + (a_s - cmd[k + 1]) * np.exp(-(t[k + 1] - ts) / tau)
        miss.append((a[k + 1] - a1) * tau / (cmd[k + 1] - cmd[k]))  # dA = (A_new - A_old)/tau * shift
    assert np.percentile(np.abs(miss), 90) < 1e-6


def test_the_jacobian_of_the_area_state_matches_finite_differences():
    """The controlled valve's columns (flow by its area: the orifice law is proportional to it) and the lag's
    -1/tau against forward differences (step 1.5e-8 relative: error ~1e-7 of the column scale), away from the
    switch (v_b (v_b - v_w) = 8.5e-3 m^2/s^2) and with the flow well off zero."""
    from airspring.excitation import Harmonic
    from airspring.numerics.kernels import pack
    from helpers_models import reference
    from test_jacobian import MODES, _assert_columns_close, _derivatives, _state

    model = reference().replace(controls=(Skyhook(valve=0, on_area=1.5e-6, off_area=40e-6, time_constant=0.01),))
    P = pack(model, Harmonic(2e-3, 3.0), **MODES["quarter_car"])
    lay = P.layout
    for dp in (0.05, -2e-4):
        y = _state(model, P, dp, dT=4.0)
        y[lay["mechanics"]] = [1e-3, -0.05, 3e-3, 0.12]
        y[lay["control"]] = 7e-6
        hist = np.zeros(P.nj + 1)
        ja, fa, used = _derivatives(model, P, y, hist, 0.03, True)
        jf, ff, _ = _derivatives(model, P, y, hist, 0.03, False)
        assert used == 0
        _assert_columns_close(P, ja, jf, 2e-5)
        c = lay["control"].start
        assert ja[c, c] == -1.0 / 0.01
        assert np.max(np.abs(fa - ff)) < 2e-5 * np.abs(ff).max()


def test_the_periodic_response_of_the_controlled_car(car):
    """The periodic state of the skyhook car converges; with equal areas it is the passive response (the
    shooting tolerance 1e-7 of the state scales bounds the difference: 1e-4 relative allowed)."""
    a = car.lfd.valves[0].area
    passive = asp.response(car, [1e-3], [1.5, 12.0], workers=1).table
    same = asp.response(
        _controlled(car, Skyhook(valve=0, on_area=a, off_area=a, time_constant=0.01)), [1e-3], [1.5, 12.0], workers=1
    ).table
    assert same["converged"].all()
    np.testing.assert_allclose(same["body_gain"], passive["body_gain"], rtol=1e-4)
    sky = asp.response(
        _controlled(car, Skyhook(valve=0, on_area=1.5e-6, off_area=40e-6, time_constant=0.01)), [1e-3], [1.5], workers=1
    ).table
    assert sky["converged"].all()


# -- configuration and command line ------------------------------------------------------------------------


def _car_file(tmp_path, extra, base=CAR):
    p = tmp_path / "car.toml"
    p.write_text(base.read_text() + extra)
    return p


def test_the_control_table_is_read_in_units(tmp_path):
    car = asp.load_quarter_car(_car_file(tmp_path, SKYHOOK))
    (c,) = car.lfd.controls
    assert (c.kind, c.valve, c.on_area, c.off_area, c.time_constant) == ("skyhook", 0, 1.5e-6, 40e-6, 0.01)
    two = (
        '\n[[control]]\nkind = "hybrid"\nvalve = 0\nweight = 0.3\non_area = "2 mm^2"\noff_area = "3e-5 m^2"\n'
        'time_constant = "0.02 s"\n'
    )
    (h,) = asp.load_quarter_car(_car_file(tmp_path, two)).lfd.controls
    assert (h.kind, h.weight, h.weights()) == ("hybrid", 0.3, (0.3, -1.0, 0.7))


def _bad(cli, tmp_path, *args, match):
    out = tmp_path / "out"
    r = cli(*args, "--out", out)
    assert r.exit_code == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.stderr, r.stderr
    assert match in lines[0], lines[0]
    assert not out.exists()


@pytest.mark.parametrize(
    "change, match",
    [
        (('"skyhook"', '"skyhok"'), "did you mean 'skyhook'"),
        (('on_area = "1.5 mm^2"', 'on_area = "-1.5 mm^2"'), "control.on_area"),
        (('off_area = "40 mm^2"', 'off_area = "0 mm^2"'), "control.off_area"),
        (('time_constant = "10 ms"', 'time_constant = "-10 ms"'), "control.time_constant"),
        (("valve = 0", "valve = 3"), "control.valve"),
        (("valve = 0", "speed = 3"), "control.speed"),
    ],
)
def test_bad_control_tables_are_refused(cli, tmp_path, road_csv, change, match):
    path = _car_file(tmp_path, SKYHOOK.replace(*change))
    _bad(cli, tmp_path, "vehicle", "ride", path, "--road", road_csv, "--speed", "50", match=match)


def test_a_controller_on_a_valve_that_is_no_orifice_is_refused(cli, tmp_path, road_csv):
    text = CAR.read_text().replace(
        'kind = "orifice"\narea = "4 mm^2"\ndischarge_coefficient = 1.0\nlaminar_pressure_ratio = 0.999',
        'kind = "linear"\nconductance = "1e-8 kg/(s*Pa)"',
    )
    p = tmp_path / "lin.toml"
    p.write_text(text + SKYHOOK)
    _bad(cli, tmp_path, "vehicle", "ride", p, "--road", road_csv, "--speed", "50", match="control.valve")


def test_a_controller_on_the_rig_is_refused(cli, tmp_path):
    """The rig's prescribed stroke measures no body: the controller has nothing to switch on."""
    p = tmp_path / "rig.toml"
    p.write_text(RIG.read_text() + SKYHOOK)
    _bad(cli, tmp_path, "harmonic", p, "--amplitude", "1", "--frequency", "2", match="control")


def test_the_ride_csv_carries_the_valve_area(cli, tmp_path, road_csv):
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", _car_file(tmp_path, SKYHOOK), "--road", road_csv, "--speed", "50", "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "ride.csv")
    assert {"valve0_area_mm2", "valve0_command_mm2"} <= set(df.columns)
    assert df["valve0_area_mm2"].between(1.5 - 1e-9, 40 + 1e-9).all()
    assert set(np.round(df["valve0_command_mm2"], 9)) == {1.5, 40.0}


def test_the_design_search_varies_the_controller(cli, tmp_path, road_csv):
    """``--vary control.on_area=...`` reaches the controller: the evaluated designs differ in their on area and
    the best design's configuration carries its on area in the [control] table."""
    out = tmp_path / "opt"
    r = cli(
        "vehicle",
        "optimize",
        _car_file(tmp_path, SKYHOOK),
        "--vary",
        "control.on_area=1mm^2:10mm^2",
        "--road",
        road_csv,
        "--speed",
        "50",
        "--objective",
        "comfort",
        "--objective",
        "road_holding",
        "--population",
        "4",
        "--generations",
        "1",
        "--workers",
        "1",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    ev = pd.read_csv(out / "evaluations.csv")
    assert ev["control.on_area_mm2"].iloc[1:].between(1.0, 10.0).all()  # design 0 is the start, 1.5 mm^2
    assert ev["comfort_wk_rms_m_s2"].nunique() > 1  # the on area changes the ride
    best = asp.load_quarter_car(out / "best_comfort.toml").lfd.controls[0]
    row = ev.loc[ev["comfort_wk_rms_m_s2"].idxmin()]
    assert best.on_area * 1e6 == pytest.approx(row["control.on_area_mm2"], rel=1e-12)


def test_a_kind_needs_its_weights_and_valid_parameters():
    """A kind without weights() is refused at registration; bad parameters at construction, naming the key."""

    @dataclass(frozen=True)
    class NoWeights(Controller):
        kind: ClassVar[str] = "no_weights_test"

    with pytest.raises(TypeError, match="weights"):
        register_control_kind(NoWeights)
    assert "no_weights_test" not in CONTROL_KINDS
    with pytest.raises(ValueError, match="time_constant"):
        Skyhook(valve=0, on_area=1e-6, off_area=2e-6, time_constant=0.0)
    with pytest.raises(ValueError, match="weight"):
        asp.Hybrid(valve=0, on_area=1e-6, off_area=2e-6, weight=1.5)
    with pytest.raises(ValueError, match="orifice"):
        car = asp.load_quarter_car(CAR)
        car.lfd.replace(
            valves=(asp.LinearValve(between=(0, 1), conductance=1e-8),),
            controls=(Skyhook(valve=0, on_area=1e-6, off_area=2e-6),),
        )
