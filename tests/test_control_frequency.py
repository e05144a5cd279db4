"""The frequency-selective valve controller (airspring.physics.control.FrequencySelective): its band-pass of the
stroke rate as engine states, its envelope, its switching, and its configuration."""

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import butter, freqs, lsim

import airspring as asp
from airspring.physics.control import (
    CONTROL_KINDS,
    FrequencySelective,
    band_pass,
    register_control_kind,
    unregister_control_kind,
)
from test_control import _bad

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "quarter_car.toml"
JUDDER = (
    '\n[control]\nkind = "frequency_selective"\nvalve = 0\non_area = "40 mm^2"\noff_area = "4 mm^2"\n'
    'time_constant = "10 ms"\nband = ["8 Hz", "20 Hz"]\nthreshold = "0.05 m/s"\n'
)


@pytest.fixture(scope="module")
def car():
    return asp.load_quarter_car(CAR)


def _controlled(car, controller):
    return car.replace(lfd=car.lfd.replace(controls=(controller,)))


def _fs(**kw):
    args = dict(valve=0, on_area=40e-6, off_area=4e-6, time_constant=0.01, band=(8.0, 20.0), threshold=0.05)
    return FrequencySelective(**{**args, **kw})


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("band", [(8.0, 20.0), (0.5, 40.0)])
def test_the_sections_are_the_butterworth_band_pass(order, band):
    """The cascade of sections is scipy's analog Butterworth band-pass (transfer function form): equal to round-off
    (1e-12 of the peak gain 1) from 0.1 to 1000 Hz; the wide band of order 1 and 3 has real poles."""
    gain, sections = band_pass(*band, order)
    assert len(sections) == order
    w = 2 * np.pi * np.logspace(-1, 3, 200)
    _, h = freqs(*butter(order, [2 * np.pi * band[0], 2 * np.pi * band[1]], "bandpass", analog=True), w)
    np.testing.assert_allclose(_fs(band=band, order=order).filter().response(w), h, rtol=0, atol=1e-12)


def _driven(P, y0, lay, omega, periods_after_settling):
    """The engine's filter states (system_rhs) driven by the stroke rate sin(omega t): the quarter car's
    compression rate is v_w - v_b, so the wheel moves at sin(omega t) and the body rests."""
    from airspring.numerics.kernels import system_rhs

    fil = lay["filter"]
    iw = lay["mechanics.wheel_velocity"]
    hist = np.zeros(P.nj + 1)
    y = y0.copy()
    dy = np.empty_like(y)

    def rhs(t, x):
        y[fil] = x
        y[iw] = np.sin(omega * t)
        system_rhs(t, y, P, hist, dy)
        return dy[fil].copy()

    # the slowest decays: the envelope's lag tau_e = 0.125 s (e^-24 ~ 4e-11 left of the start) and the sections'
    # poles, Re p = -17.8 1/s for 8-20 Hz (e^-53)
    t_settle = 3.0
    period = 2 * np.pi / omega
    t_end = t_settle + periods_after_settling * period
    t = t_settle + np.linspace(0.0, periods_after_settling * period, 400 * periods_after_settling, endpoint=False)
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(fil.stop - fil.start), "DOP853", t_eval=t, rtol=1e-11, atol=1e-14)
    assert sol.success
    return t, sol.y


@pytest.mark.parametrize("f_hz", [1.5, 5.0, 8.0, 12.6, 20.0, 40.0])
def test_the_engine_filter_states_have_the_butterworth_response(car, f_hz):
    """Driving the engine's filter states (its right-hand side, integrated by scipy at rtol 1e-11) with the stroke
    rate sin(2 pi f t): after the transient has decayed the last section's output is Re H sin + Im H cos with H the
    analog Butterworth band-pass of scipy.signal (butter, freqs), to 1e-7 (integration error and the remaining
    transient, both below 1e-9, and the 400-samples-a-period least-squares fit); the envelope's mean over whole periods
    is the output's mean square |H|^2 / 2 (a first-order lag has the gain 1 at zero frequency; 1e-7 of the peak's
    mean square 0.5)."""
    ctl = _fs()
    lfd = car.lfd.replace(controls=(ctl,))
    P = car.replace(lfd=lfd).pack(asp.sine(20.0, 1e-3, 100.0).excitation(10.0))
    lay = P.layout
    assert lay["filter"].stop - lay["filter"].start == 2 * 2 + 1  # two sections of two states, the envelope
    from airspring.numerics.solve import rest_state

    omega = 2 * np.pi * f_hz
    t, x = _driven(P, rest_state(lfd, P), lay, omega, 4)
    out, env = x[3], x[4]
    fit, *_ = np.linalg.lstsq(np.c_[np.sin(omega * t), np.cos(omega * t)], out, rcond=None)
    _, (h,) = freqs(*butter(2, [2 * np.pi * 8, 2 * np.pi * 20], "bandpass", analog=True), [omega])
    assert abs(complex(fit[0], fit[1]) - h) < 1e-7
    assert abs(env.mean() - abs(h) ** 2 / 2) < 1e-7 * 0.5


def _band_amplitude(r, band, order=2):
    """The band-passed stroke rate's amplitude sqrt(2 mean(y^2)) over the ride's second half, from its output
    samples by scipy (lsim of the Butterworth band-pass): independent of the engine's filter states."""
    zdot = r.wheel_velocity - r.body_velocity
    b, a = butter(order, [2 * np.pi * band[0], 2 * np.pi * band[1]], "bandpass", analog=True)
    _, y, _ = lsim((b, a), zdot, r.time)
    half = r.time > r.time[-1] / 2
    return float(np.sqrt(2 * np.mean(y[half] ** 2)))


@pytest.mark.parametrize("f_hz, on", [(12.0, True), (1.2, False), (60.0, False)])
def test_on_in_the_band_and_off_outside(car, f_hz, on):
    """A sine road whose stroke rate has one amplitude (about 0.1 m/s) at 1.2 Hz (the body's mode, below the band),
    12 Hz (in the band 8-20 Hz) and 60 Hz (above): with the threshold at half the stroke rate's amplitude the
    controller is on in the band and off outside it for every sample after the envelope has settled (five of its lags,
    5 x 0.125 s); the band-passed amplitude measured independently from the ride's output (scipy lsim) sits on the
    side of the threshold the command says, by a margin (the Butterworth gain is 0.06 at 1.2 Hz, 0.09 at 60 Hz)."""
    speed = 20.0
    lam = speed / f_hz
    amplitude = {1.2: 0.05, 12.0: 2e-3, 60.0: 7e-3}[f_hz]  # gives a stroke rate of some 0.1 m/s at each
    road = asp.sine(lam, amplitude, speed * 2.0)
    passive = asp.ride(car, road, speed=speed, fs=1000.0)
    zdot = passive.wheel_velocity - passive.body_velocity
    amp = float(np.sqrt(2 * np.mean(zdot[passive.time > 1.0] ** 2)))
    assert 0.05 < amp < 0.3
    ctl = _fs(threshold=0.5 * amp)
    r = asp.ride(_controlled(car, ctl), road, speed=speed, fs=1000.0)
    settled = r.time > 5 * ctl.filter().envelope_time
    cmd = r.valve_command[settled, 0]
    assert np.all(cmd == (ctl.on_area if on else ctl.off_area))
    band = _band_amplitude(r, ctl.band)
    assert (band > 1.2 * ctl.threshold) if on else (band < 0.5 * ctl.threshold)


def test_equal_areas_give_the_passive_ride(car):
    """With on and off areas equal to the valve's own area the filter states change nothing of the ride: the area
    stays at it (A' = 0, to round-off), and only the integrator's steps differ (five more states in the error norm,
    steps landing on the envelope's crossings), so the rms figures agree to the ride's tolerance (rtol 1e-6: the
    global error is some 1e-5 of the figures; 1e-4 allowed, as for the skyhook)."""
    a = car.lfd.valves[0].area
    road = asp.iso8608("B", 60.0, seed=3)
    passive = asp.ride(car, road, speed=60 / 3.6)
    ctl = asp.ride(_controlled(car, _fs(on_area=a, off_area=a, threshold=0.02)), road, speed=60 / 3.6)
    assert len(set(ctl.valve_command[:, 0])) == 1  # ... which is a
    np.testing.assert_allclose(ctl.valve_area, a, rtol=1e-9)
    sp, sc = passive.summary(), ctl.summary()
    for key in ("body_accel_rms_m_s2", "wheel_load_ratio_rms", "stroke_dynamic_rms_mm"):
        assert sc[key] == pytest.approx(sp[key], rel=1e-4), key
    assert np.max(np.abs(ctl.body_accel - passive.body_accel)) < 1e-3 * np.max(np.abs(passive.body_accel))


def test_the_jacobian_of_the_filter_states_matches_finite_differences():
    """The filter states' columns (the sections' constant coefficients, the envelope's 2 w_2 / tau_e) and their
    rows' chain rule through the stroke rate (the first section's input) against forward differences (step 1.5e-8
    relative: error ~1e-7 of the column scale), with the filter states off zero."""
    from airspring.excitation import Harmonic
    from airspring.numerics.kernels import pack
    from helpers_models import reference
    from test_jacobian import MODES, _assert_analytic_jacobian, _state

    model = reference().replace(controls=(_fs(on_area=1.5e-6, off_area=40e-6, order=3),))
    P = pack(model, Harmonic(2e-3, 3.0), **MODES["quarter_car"])
    lay = P.layout
    y = _state(model, P, 0.05, dT=4.0)
    y[lay["mechanics"]] = [1e-3, -0.05, 3e-3, 0.12]
    y[lay["control"]] = 7e-6
    y[lay["filter"]] = [1e-4, 0.03, -2e-4, -0.02, 3e-5, 0.04, 1e-3]
    _assert_analytic_jacobian(model, P, y, np.zeros(P.nj + 1))


@dataclass(frozen=True)
class _Judder(FrequencySelective):
    """A kind from outside the package: the frequency-selective law with its band fixed at the wheel's mode."""

    kind: ClassVar[str] = "judder_test"
    optional: ClassVar[tuple] = ("band", "order", "envelope_time")

    def __post_init__(self):
        if not self.band:
            object.__setattr__(self, "band", (9.0, 15.0))
        super().__post_init__()


def test_a_kind_from_outside_with_a_filter(car, tmp_path):
    """A subclass registered from outside is read from a configuration (its own defaults) and gives the ride of the
    built-in kind with the same parameters, to the bit (the same packed arrays); the registry takes it back."""
    register_control_kind(_Judder)
    try:
        assert CONTROL_KINDS["judder_test"] is _Judder
        p = tmp_path / "car.toml"
        text = JUDDER.replace('"frequency_selective"', '"judder_test"').replace('band = ["8 Hz", "20 Hz"]\n', "")
        p.write_text(CAR.read_text() + text)
        (c,) = asp.load_quarter_car(p).lfd.controls
        assert isinstance(c, _Judder) and c.band == (9.0, 15.0) and c.threshold == 0.05
        road = asp.iso8608("B", 30.0, seed=4)
        mine = asp.ride(_controlled(car, c), road, speed=60 / 3.6)
        builtin = asp.ride(_controlled(car, _fs(band=(9.0, 15.0))), road, speed=60 / 3.6)
        np.testing.assert_array_equal(mine.body_accel, builtin.body_accel)
    finally:
        unregister_control_kind("judder_test")
    assert "judder_test" not in CONTROL_KINDS


# -- configuration and command line ------------------------------------------------------------------------


def test_the_table_is_read_in_units_and_written_back(tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(CAR.read_text() + JUDDER.replace('"0.05 m/s"', '"50 mm/s"\norder = 3\nenvelope_time = "0.2 s"'))
    car = asp.load_quarter_car(p)
    (c,) = car.lfd.controls
    assert (c.kind, c.band, c.threshold, c.order, c.envelope_time) == ("frequency_selective", (8.0, 20.0), 0.05, 3, 0.2)
    assert c.filter().envelope_time == 0.2
    assert _fs().filter().envelope_time == 1 / 8.0  # default: one period of the band's lower edge
    from airspring.io.config import model_to_dict

    (out,) = model_to_dict(car.lfd)["control"]
    assert out["band"] == ["8.0 Hz", "20.0 Hz"] and out["threshold"] == "0.05 m/s"


@pytest.mark.parametrize(
    "change, match",
    [
        (('"frequency_selective"', '"frequency_selectiv"'), "did you mean 'frequency_selective'"),
        (('band = ["8 Hz", "20 Hz"]', 'band = ["20 Hz", "8 Hz"]'), "0 < low < high"),
        (('band = ["8 Hz", "20 Hz"]', 'band = ["8 Hz", "8 Hz"]'), "0 < low < high"),
        (('band = ["8 Hz", "20 Hz"]', 'band = ["8 Hz"]'), "control.band"),
        (('band = ["8 Hz", "20 Hz"]', 'band = ["8 m", "20 m"]'), "control.band"),
        (('band = ["8 Hz", "20 Hz"]\n', ""), "control.band"),
        (('threshold = "0.05 m/s"', 'threshold = "0 m/s"'), "control.threshold"),
        (('threshold = "0.05 m/s"', 'threshold = "-0.05 m/s"'), "control.threshold"),
        (('threshold = "0.05 m/s"', 'threshold = "0.05 m/s"\norder = 7'), "control.order"),
        (('threshold = "0.05 m/s"', 'threshold = "0.05 m/s"\nenvelope_time = "-1 s"'), "control.envelope_time"),
    ],
)
def test_bad_frequency_selective_tables_are_refused(cli, tmp_path, change, match):
    x = np.arange(0.0, 20.0, 0.05)
    road = tmp_path / "road.csv"
    road.write_text("distance_m,height_mm\n" + "".join(f"{a:.3f},{0.0:.5f}\n" for a in x))
    path = tmp_path / "car.toml"
    path.write_text(CAR.read_text() + JUDDER.replace(*change))
    _bad(cli, tmp_path, "vehicle", "ride", path, "--road", road, "--speed", "50", match=match)
