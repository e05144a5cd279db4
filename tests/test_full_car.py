"""The full car: four LFDs on a body in heave, pitch and roll (examples/full_car.toml), against exact limits."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from airspring.io.errors import ConfigError
from airspring.numerics.kernels import system_output
from airspring.vehicle.car import QuarterCar
from airspring.vehicle.config import load_full_car
from airspring.vehicle.full_car import FullCar
from airspring.vehicle.full_ride import full_ride
from airspring.vehicle.road import iso8608

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "full_car.toml"


def test_the_example_rests_at_zero_on_levelled_struts():
    car = load_full_car(EXAMPLE)
    M, g, L, a = car.body_mass, car.gravity, car.wheelbase, car.a
    front, rear = car.corner_loads
    assert front == pytest.approx(M * g * (L - a) / L / 2, rel=1e-15)
    assert 2 * front + 2 * rear == pytest.approx(M * g, rel=1e-14)  # the body's weight
    assert 2 * front * a == pytest.approx(2 * rear * (L - a), rel=1e-14)  # no pitching moment
    sysm = car.pack(None, delay=L / 15.0, right_track=0)  # a flat road
    row = np.empty(sysm.n_outputs)
    system_output(0.0, sysm.rest_state(), sysm.P, sysm.history(0.0), row)
    names = sysm.output_names()
    for s, load in enumerate((front, front, rear, rear)):
        assert row[names.index(f"strut{s}.force")] == pytest.approx(load, rel=1e-9)  # levelled: LEVEL_RTOL
    for dof in ("heave", "pitch", "roll", "wheel_fl", "wheel_rr"):
        assert abs(row[names.index(f"{dof}_accel")]) < 1e-9 * g


def test_with_pitch_inertia_m_a_b_the_front_corner_is_a_quarter_car():
    # I_pitch = M a b and no anti-roll bars: the body is two point masses at the axles, M b / L at the front,
    # and with both tracks alike each front corner carries a quarter car of body mass M b / (2 L) on the same
    # front LFD, wheel and tire (exact: the rear struts' forces cancel in the front corner's acceleration)
    car = load_full_car(EXAMPLE)
    a, b, M = car.a, car.b, car.body_mass
    dec = FullCar(
        body_mass=M,
        pitch_inertia=M * a * b,
        roll_inertia=car.roll_inertia,
        wheelbase=car.wheelbase,
        cg_to_front_axle=a,
        front=_replace(car.front, anti_roll_stiffness=0.0),
        rear=_replace(car.rear, anti_roll_stiffness=0.0),
    )
    road = iso8608("B", 60.0, seed=5)
    speed = 15.0
    r, q, corner, n = front_corner_rides(dec, road, speed)
    o = r.outputs
    assert np.ptp(q.body) > 5e-3  # the road moves the body (m)
    # measured at rtol 1e-8: the body corner within 8.0e-8 of its range, the tire force within 1.1e-7 of its range
    # (1.8e-5 and 3.1e-5 at rtol 1e-6: the two integrations' own errors); 1e-6 asserted
    assert np.max(np.abs(corner[:n] - q.body[:n])) < 1e-6 * np.ptp(q.body)
    assert np.max(np.abs(o["tire_force.fl"][:n] - q.wheel_load[:n])) < 1e-6 * np.ptp(q.wheel_load)
    assert np.max(np.abs(o["roll"])) < 1e-12  # both tracks alike: no roll


def front_corner_rides(dec, road, speed, rtol=1e-8):
    """The ride of a decoupled full car (pitch inertia M a b, no anti-roll bars) and of the quarter car of its
    front corner (body mass M b / (2 L), the front LFD, wheel and tire) on ``road`` at ``speed`` -> (full ride,
    quarter-car ride, the front-left body corner's height [m], the number of common samples)."""
    from airspring.vehicle.dynamics import ride

    r = full_ride(dec, road, speed, rtol=rtol)
    qc = QuarterCar(
        dec.front.lfd,
        body_mass=dec.body_mass * dec.b / (2 * dec.wheelbase),
        wheel_mass=dec.front.wheel_mass,
        tire_stiffness=dec.front.tire_stiffness,
        tire_damping=dec.front.tire_damping,
    )
    q = ride(qc, road, speed, rtol=rtol)
    o = r.outputs
    corner = o["heave"] + dec.a * o["pitch"] + dec.front.track / 2 * o["roll"]
    n = min(len(q.time), len(r.time))
    assert np.allclose(q.time[:n], r.time[:n])
    return r, q, corner, n


def _replace(axle, **kw):
    import dataclasses

    return dataclasses.replace(axle, **kw)


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("pitch_inertia", '"-2500 kg*m^2"', "vehicle.pitch_inertia"),
        ("cg_to_front_axle", '"3.1 m"', "vehicle.cg_to_front_axle"),
        ("track", '"0 m"', "vehicle.front.track"),
        ("lfd", '"missing_lfd.toml"', "vehicle.front.lfd"),
        ("kind", '"half"', "vehicle.kind"),
    ],
)
def test_bad_full_car_configurations_name_their_key(tmp_path, key, value, message):
    for f in ("full_car_front_lfd.toml", "full_car_rear_lfd.toml"):
        shutil.copy(ROOT / "examples" / f, tmp_path / f)
    lines = EXAMPLE.read_text().splitlines()
    in_front, out = False, []
    for line in lines:
        if line.startswith("["):
            in_front = line.strip() == "[vehicle.front]"
        body_key = key in ("pitch_inertia", "cg_to_front_axle", "kind")
        if line.split("=")[0].strip() == key and (in_front or body_key) and not (body_key and in_front):
            line = f"{key} = {value}"
        out.append(line)
    cfg = tmp_path / "car.toml"
    cfg.write_text("\n".join(out) + "\n")
    with pytest.raises(ConfigError, match=message.replace(".", r"\.")):
        load_full_car(cfg)


def _linear_valves(lfd):
    """The LFD with each orifice replaced by the linear valve of its small-signal conductance at rest."""
    from airspring.physics.valves import LinearValve

    names = [c.name for c in lfd.chambers]
    valves = [
        LinearValve(
            between=(names[v.between[0]], names[v.between[1]]),
            conductance=v.small_signal_conductance(lfd.gas, lfd.initial_pressure, lfd.initial_temperature),
        )
        for v in lfd.valves
    ]
    return lfd.replace(valves=valves)


@pytest.mark.parametrize("tracks", ["parallel", "opposite"])
def test_small_amplitude_response_is_the_exact_linear_full_car(tracks):
    # with linear valves the periodic state at 0.01 mm is the linear car (each strut's exact complex stiffness,
    # the 7-DOF frequency response); the nonlinearity left (the gas law at 0.01 mm) is far below the 0.3 % asserted
    from airspring.vehicle.full_response import full_linear_response, full_response

    car = load_full_car(EXAMPLE)
    lin = FullCar(
        **{
            **{
                k: getattr(car, k)
                for k in ("body_mass", "pitch_inertia", "roll_inertia", "wheelbase", "cg_to_front_axle")
            },
            "front": _replace(car.front, lfd=_linear_valves(car.front.lfd)),
            "rear": _replace(car.rear, lfd=_linear_valves(car.rear.lfd)),
        }
    )
    freqs = [1.2, 3.0, 9.0, 14.0]
    speed = 20.0
    r = full_response(lin, [1e-5], freqs, speed=speed, tracks=tracks, workers=1).table
    ex = full_linear_response(lin, freqs, speed=speed, tracks=tracks)
    assert r["converged"].all() and r["valid"].all()
    # parallel tracks move heave and pitch (no roll); opposite ones roll (no heave, no pitch)
    checks = (
        [("body_heave_gain", "heave"), ("body_pitch_gain_rad_per_m", "pitch")]
        if tracks == "parallel"
        else [("body_roll_gain_rad_per_m", "roll")]
    )
    for column, dof in checks:
        np.testing.assert_allclose(r[column], np.abs(ex[dof]), rtol=3e-3)
    for s, c in enumerate(("fl", "fr", "rl", "rr")):
        np.testing.assert_allclose(
            r[f"wheel_load_ratio_{c}"], np.abs(ex["tire_forces"][:, s]) * 1e-5 / lin.static_wheel_loads[s], rtol=3e-3
        )
        np.testing.assert_allclose(r[f"stroke_gain_{c}"], np.abs(ex["strokes"][:, s]), rtol=3e-3)


@pytest.fixture(scope="module")
def opposite_response():
    from airspring.vehicle.full_response import full_response

    car = load_full_car(EXAMPLE)
    return car, full_response(car, [3e-4], [5.0, 8.0, 12.0, 16.0, 20.0, 25.0], speed=14.0, tracks="opposite", workers=1)


def test_opposite_tracks_move_the_car_mirror_symmetrically(opposite_response):
    # the car is left-right symmetric: under opposite tracks the right side moves as the mirror image of the
    # left, the body only rolls. Measured: left and right 2.3e-8 apart, heave and pitch gains below 1.1e-9
    # (the shootings' residuals, tolerance 3e-7, in a state whose scale is the road's 0.3 mm); 1e-6 asserted
    _, r = opposite_response
    t = r.table
    assert t["converged"].all() and t["valid"].all()
    for left, right in (("fl", "fr"), ("rl", "rr")):
        for q in ("wheel_load_ratio", "stroke_gain"):
            np.testing.assert_allclose(t[f"{q}_{left}"], t[f"{q}_{right}"], rtol=1e-6)
    assert (t["body_heave_gain"] < 1e-6 * t["stroke_gain_fl"]).all()
    assert (t["body_pitch_gain_rad_per_m"] < 1e-6 * t["body_roll_gain_rad_per_m"]).all()


@pytest.mark.parametrize("how", [{"workers": 2}, {"workers": 1, "direction": "down"}, {"workers": 1, "cycles": 0}])
def test_response_on_a_pool_or_swept_down_is_the_same_state(opposite_response, how):
    # a local pool of two splits the frequencies into chains with other warm starts, a sweep down starts them
    # from the top, no warm-up periods start the shooting from rest: the same periodic states where the response
    # is single-valued. Measured 7e-7 (pool) and 9e-7 (down), the spread of states each converged to the shooting
    # tolerance 3e-7; 1e-5 asserted
    from airspring.vehicle.full_response import full_response

    car, ref = opposite_response
    t = full_response(car, [3e-4], [5.0, 8.0, 12.0, 16.0, 20.0, 25.0], speed=14.0, tracks="opposite", **how).table
    assert list(t["frequency_hz"]) == list(ref.table["frequency_hz"]) and t["converged"].all()
    cols = [c for c in t.columns if c.startswith(("wheel_load_ratio_", "stroke_gain_", "body_roll"))]
    np.testing.assert_allclose(t[cols].to_numpy(float), ref.table[cols].to_numpy(float), rtol=1e-5)


def test_a_parallel_ride_on_two_tracks_is_the_one_track_ride_of_its_left(tmp_path):
    # the left track of a two-track ISO 8608 road is the one-track road of the same seed: with tracks =
    # "parallel" both sides follow it, the same equations on the same excitation values (exactly equal)
    car = load_full_car(EXAMPLE)
    one, two = iso8608("B", 30.0, seed=4), iso8608("B", 30.0, seed=4, tracks=2)
    a, b = full_ride(car, one, 14.0), full_ride(car, two, 14.0, tracks="parallel")
    for key in ("heave", "pitch", "tire_force.fl", "tire_force.rr", "strut3.z"):
        np.testing.assert_array_equal(a.outputs[key], b.outputs[key])
    assert np.max(np.abs(b.outputs["roll"])) < 1e-12  # both sides alike: no roll
    both = full_ride(car, two, 14.0)
    assert np.ptp(both.outputs["roll"]) > 1e-4  # its own two tracks: the body rolls (rad)
    fig = both.plot(tmp_path / "ride_psd.png")
    assert (tmp_path / "ride_psd.png").stat().st_size > 10_000 and len(fig.axes) == 3


def test_bad_response_arguments_are_named():
    from airspring.vehicle.full_response import full_response

    car = load_full_car(EXAMPLE)
    for kw, name in (
        ({"cycles": -1}, "cycles"),
        ({"direction": "sideways"}, "direction"),
        ({"tracks": "crossed"}, "tracks"),
        ({"workers": 0}, "workers"),
    ):
        with pytest.raises((ValueError, TypeError), match=name):
            full_response(car, [1e-3], [2.0], speed=14.0, **kw)


@pytest.mark.parametrize("tracks", ["opposite", "sideways"])
def test_a_ride_refuses_an_opposite_or_unknown_track(tracks):
    with pytest.raises(ValueError, match=f"tracks = '{tracks}'"):
        full_ride(load_full_car(EXAMPLE), iso8608("B", 10.0, seed=1), 14.0, tracks=tracks)


def test_the_response_plot_has_the_body_and_every_corner(opposite_response, tmp_path):
    _, r = opposite_response
    fig = r.plot(tmp_path / "response.png")
    assert (tmp_path / "response.png").stat().st_size > 10_000
    labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
    assert "roll, road 0.3 mm" in labels and "rr, road 0.3 mm" in labels
    assert "heave, road 0.3 mm" not in labels  # zero by symmetry under opposite tracks: its round-off not drawn
