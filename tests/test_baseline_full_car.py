"""Smoke test of the scipy peer of the full car (benchmarks/baseline_full_car.py).

The peer does not import airspring; it is loaded from its file path. Its physics is checked against
what is exact: the levelled rest state, the left/right mirror symmetry of the car, the quasi-static
limit of a slow road, and the decoupling of the axles at pitch inertia M a b, where each corner is
the quarter car of the quarter-car peer (an independent right-hand side).
"""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "full_car.toml"
V = 60 / 3.6  # [m/s]


def _load(name, file):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / file)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


@pytest.fixture(scope="module")
def peer():
    return _load("airspring_benchmark_baseline_full_car", "baseline_full_car.py")


@pytest.fixture(scope="module")
def car(peer):
    return peer.load_config(EXAMPLE)


def test_each_lfd_is_levelled_on_its_corner(car):
    M, g, L, a = 1700.0, 9.80665, 2.9, 1.3
    # p0 = p_a + W / sum A_T with sum A_T = 200 - 120 cm^2 and W = M g b / L / 2 (front), M g a / L / 2 (rear)
    assert car["front"]["lfd"]["p0"] == pytest.approx(1e5 + M * g * (L - a) / L / 2 / 80e-4, rel=1e-12)
    assert car["rear"]["lfd"]["p0"] == pytest.approx(1e5 + M * g * a / L / 2 / 80e-4, rel=1e-12)
    assert car["front"]["P"] == pytest.approx(M * g * (L - a) / L / 2 + 48 * g, rel=1e-12)
    assert car["rear"]["k_arb"] == 10e3 and car["front"]["ct"] == 0.0 and car["rear"]["ct"] == 0.0


def test_at_rest_it_stays_at_rest(peer, car):
    rhs, outputs = peer.make_rhs(car, lambda t: ([0.0] * 4, [0.0] * 4))
    y, scale = peer.rest_state(car)
    d = np.asarray(rhs(0.0, y))
    # levelled: the struts carry M g and the tires M g + wheels exactly but for rounding
    # (~1e-16 of 5 kN over 45 kg: 1e-13 m/s^2); the gas at T_a with equal pressures: no flow, no heat
    assert np.max(np.abs(d[-14:])) < 1e-12
    assert np.max(np.abs(d[:-14]) / scale[:-14]) < 1e-10
    sol = solve_ivp(rhs, (0.0, 1.0), y, method="LSODA", rtol=1e-8, atol=1e-10 * scale, t_eval=np.linspace(0, 1, 11))
    o = outputs(sol.t, sol.y)
    for key in ("heave_accel", "pitch_accel", "roll_accel"):
        assert np.max(np.abs(o[key])) < 1e-10, key
    assert np.max(np.abs(o["stroke"])) < 1e-12


def _decoupled_toml(tmp_path, car):
    """The example car with pitch inertia M a b, no anti-roll bars, damped tires (LFD files by absolute path)."""
    M, a, b = car["M"], car["a"], car["b"]
    text = f"""
[vehicle]
kind = "full"
body_mass = "{M} kg"
pitch_inertia = "{M * a * b!r} kg*m^2"
roll_inertia = "600 kg*m^2"
wheelbase = "{car["L"]} m"
cg_to_front_axle = "{a} m"
[vehicle.front]
lfd = "{(ROOT / "examples" / "full_car_front_lfd.toml").as_posix()}"
wheel_mass = "48 kg"
tire_stiffness = "270 kN/m"
tire_damping = "150 N*s/m"
track = "1.62 m"
[vehicle.rear]
lfd = "{(ROOT / "examples" / "full_car_rear_lfd.toml").as_posix()}"
wheel_mass = "45 kg"
tire_stiffness = "260 kN/m"
tire_damping = "150 N*s/m"
track = "1.60 m"
"""
    path = tmp_path / "decoupled.toml"
    path.write_text(text)
    return path


def test_at_pitch_inertia_mab_each_corner_is_the_quarter_car(peer, car, tmp_path):
    # with I_pitch = M a b the body's front point accelerates by F_front L / (M b): each front corner is
    # a quarter car of body mass M b / (2 L) (the rear M a / (2 L), its road L / v later); without bars and
    # on one track the sides stay equal. The quarter-car peer is an independent right-hand side.
    qc = peer._qc
    full = peer.load_config(_decoupled_toml(tmp_path, car))
    x = np.arange(0.0, 40.0, 0.05)
    h = np.where((x > 3.0) & (x < 3.5), 0.02 * (1 - np.cos(2 * np.pi * (x - 3.0) / 0.5)), 0.0)  # a bump [m]
    (t, o), _ = peer.ride(full, x, h, h, V, seconds=1.2, rtol=1e-10, fs=200.0)
    track = peer._track(x, h)
    for k, axle, share, shift in ((0, "front", full["b"], 0.0), (2, "rear", full["a"], full["L"])):
        ax = full[axle]
        cfg = dict(ax["lfd"], M=full["M"] * share / full["L"] / 2, m=ax["m"], kt=ax["kt"], ct=ax["ct"], g=full["g"])

        def road(tt, shift=shift):
            u, du = track(V * tt - shift)
            return u, V * du

        rhs, outputs = qc.make_rhs(cfg, road)
        y, scale = qc.rest_state(cfg)
        sol = solve_ivp(rhs, (0.0, t[-1]), y, method="LSODA", rtol=1e-10, atol=1e-12 * scale, t_eval=t)
        acc, ft, z, *_ = outputs(t, sol.y)
        # the same equations in other coordinates, both at rtol 1e-10: histories agree to ~1e-8 of the
        # static wheel load (the tolerance 1e-6 leaves room for the different step sequences)
        assert np.max(np.abs(o["tire_force"][k] - ft)) < 1e-6 * ax["P"], axle
        assert np.max(np.abs(o["tire_force"][k + 1] - ft)) < 1e-6 * ax["P"], axle
        assert np.max(np.abs(o["stroke"][k] - z)) < 1e-6 * np.ptp(z), axle
    assert np.ptp(o["tire_force"][2]) > 0.1 * full["rear"]["P"]  # the rear wheels did meet the bump
    assert np.max(np.abs(o["roll_accel"])) < 1e-9 * np.max(np.abs(o["pitch_accel"]))


def test_slow_parallel_road_lifts_the_car_rigidly(peer, car):
    # 0.1 Hz, far below the body modes: the struts stay near z = 0 and the body follows the road as a
    # rigid line through both axles: heave |b/L + a/L e^{-i w L/v}|, pitch |1 - e^{-i w L/v}| / L.
    f = 0.1
    r = peer.harmonic_point(car, 1e-3, f, V, "parallel", rtol=1e-6)
    assert r["converged"]
    ph = 2 * math.pi * f * car["L"] / V
    heave = abs(car["b"] / car["L"] + car["a"] / car["L"] * np.exp(-1j * ph))
    pitch = abs(1 - np.exp(-1j * ph)) / car["L"]
    # the dynamic correction is ~(f / f_n)^2 with f_n >= 0.86 Hz (isothermal gas stiffness): <= 1.4 %
    assert 0.0 < r["body_heave_gain"] - heave < 0.02
    assert r["body_pitch_gain_rad_per_m"] == pytest.approx(pitch, rel=0.03)
    assert r["stroke_gain_fl"] < 0.02
    # parallel tracks on a mirror-symmetric car: no roll; left and right corners equal (rounding only)
    assert r["body_roll_gain_rad_per_m"] < 1e-9
    assert r["stroke_gain_fr"] == pytest.approx(r["stroke_gain_fl"], rel=1e-9)
    assert r["wheel_load_ratio_rr"] == pytest.approx(r["wheel_load_ratio_rl"], rel=1e-9)


def test_opposite_tracks_roll_without_heave_or_pitch(peer, car):
    # u_R = -u_L: the periodic state is mirror-symmetric half a period later, so heave and pitch have
    # only even harmonics (first harmonic zero) and left and right strokes have equal amplitudes; the
    # shooting tolerance 1e-5 of the state scales bounds the numerical first harmonic
    r = peer.harmonic_point(car, 1e-3, 1.0, V, "opposite", rtol=1e-6)
    assert r["converged"]
    assert r["body_roll_gain_rad_per_m"] > 0.5
    assert r["body_heave_gain"] < 1e-4 and r["body_pitch_gain_rad_per_m"] < 1e-4
    assert r["stroke_gain_fr"] == pytest.approx(r["stroke_gain_fl"], rel=1e-4)
    assert r["wheel_load_ratio_rr"] == pytest.approx(r["wheel_load_ratio_rl"], rel=1e-4)
