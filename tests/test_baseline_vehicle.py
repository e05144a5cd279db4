"""The scipy peer of the quarter car (benchmarks/baseline_vehicle.py) against airspring.vehicle.

The peer is an independent formulation (Python right-hand side, LSODA, its own shooting, its
own TOML reader; it does not import airspring): where both describe the same car, the compiled
engine and the peer must agree to the integration and shooting tolerances.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "quarter_car.toml"


@pytest.fixture(scope="module")
def peer():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location(
            "airspring_benchmark_baseline_vehicle", ROOT / "benchmarks" / "baseline_vehicle.py"
        )
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


def test_peer_levels_the_lfd_on_the_body(peer):
    cfg = peer.load_config(EXAMPLE)
    # p0 = p_a + M g / sum A_T = 1 bar + 600 * 9.80665 / 80 cm^2
    assert cfg["p0"] == pytest.approx(1e5 + 600 * 9.80665 / 80e-4, rel=1e-12)
    assert cfg["levelled"] and cfg["M"] == 600.0 and cfg["kt"] == 280e3


def test_harmonic_response_agrees_with_the_peer(peer):
    from airspring.vehicle import load_quarter_car, response

    cfg = peer.load_config(EXAMPLE)
    car = load_quarter_car(EXAMPLE)
    rows = response(car, [1e-3], [1.0, 8.0], workers=1, progress=False).table
    for (_, row), f in zip(rows.iterrows(), (1.0, 8.0)):
        ref = peer.harmonic_point(cfg, 1e-3, f, rtol=1e-9, tol=1e-7)
        assert row["converged"] and ref["converged"]
        # both periodic states converge to ~1e-7 of the state scales; first harmonics agree to 1e-5
        for key in ("body_gain", "wheel_gain", "stroke_gain", "wheel_load_ratio", "body_accel_m_s2"):
            assert row[key] == pytest.approx(ref[key], rel=1e-5), (f, key)


def test_ride_agrees_with_the_peer(peer):
    from airspring.vehicle import load_quarter_car, ride
    from airspring.vehicle.road import iso8608

    cfg = peer.load_config(EXAMPLE)
    car = load_quarter_car(EXAMPLE)
    v = 15.0
    road = iso8608("B", 30.0, seed=4)  # 2 s at 54 km/h, synthetic
    r = ride(car, road, v)
    (t, acc, ft, z, xb, xw, u), _ = peer.ride(cfg, road.distance / v, road.elevation, rtol=1e-10, fs=1000.0)
    assert np.allclose(t, r.time)
    # the same cubic spline of the road, the same model: histories agree to the integration
    # tolerance (airspring rtol 1e-8): 1e-5 of the static wheel load, 1e-4 of the acceleration range
    W = car.static_wheel_load
    assert np.max(np.abs(r.wheel_load - ft)) < 1e-5 * W
    assert np.max(np.abs(r.body_accel - acc)) < 1e-4 * np.ptp(acc)
    assert np.max(np.abs(r.stroke - z)) < 1e-4 * np.ptp(z)


SKYHOOK = (
    '\n[control]\nkind = "skyhook"\nvalve = 0\non_area = "1.5 mm^2"\noff_area = "40 mm^2"\ntime_constant = "10 ms"\n'
)


def test_skyhook_ride_agrees_with_the_peer(peer, tmp_path):
    """The on/off skyhook car against the peer's own controller (its area a state of LSODA's, the switches left
    to its step control): the same road, 2 s at 54 km/h (synthetic). Measured: the rms of the body acceleration,
    the wheel-load change and the stroke within 4e-6 of the peer's, the histories within 1.1e-5 of their range
    (the peer at rtol 1e-8); asserted 1e-4 and 1e-4. The valve does switch: both areas are reached."""
    from airspring.vehicle import load_quarter_car, ride
    from airspring.vehicle.road import iso8608

    path = tmp_path / "skyhook.toml"
    path.write_text(EXAMPLE.read_text() + SKYHOOK)
    cfg, car = peer.load_config(path), load_quarter_car(path)
    v, road = 15.0, iso8608("B", 30.0, seed=4)
    r = ride(car, road, v)
    (t, acc, ft, z, xb, xw, u), _ = peer.ride(cfg, road.distance / v, road.elevation, rtol=1e-8, fs=1000.0)
    assert np.allclose(t, r.time)
    area = r.valve_area[:, 0]
    assert area.min() < 2e-6 and area.max() > 39e-6  # on (1.5 mm^2) and off (40 mm^2) both reached
    W = car.static_wheel_load
    for ours, theirs in ((r.body_accel, acc), (r.wheel_load - W, ft - W), (r.stroke, z)):
        assert np.sqrt(np.mean(ours**2)) == pytest.approx(np.sqrt(np.mean(theirs**2)), rel=1e-4)
        assert np.max(np.abs(ours - theirs)) < 1e-4 * np.ptp(theirs)
