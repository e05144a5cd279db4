"""One valve controller per corner of the full car (airspring.physics.control on the multibody mechanics)."""

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from airspring.numerics.kernels import MULTIBODY, pack_system
from airspring.numerics.mechanics import spec
from airspring.numerics.mechanics.multibody import Multibody
from airspring.physics.control import Skyhook
from airspring.vehicle.config import load_full_car
from airspring.vehicle.full_car import CORNERS
from airspring.vehicle.full_ride import full_ride
from airspring.vehicle.road import iso8608
from test_full_car import front_corner_rides

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "full_car.toml"
ON, OFF, TAU = 1.5e-6, 40e-6, 0.01
SKYHOOK = (
    '\n[control]\nkind = "skyhook"\nvalve = 0\non_area = "1.5 mm^2"\noff_area = "40 mm^2"\ntime_constant = "10 ms"\n'
)


@pytest.fixture(scope="module")
def car():
    return load_full_car(EXAMPLE)


def _controlled(axle, controller, **changes):
    return dataclasses.replace(axle, lfd=axle.lfd.replace(controls=(controller,)), **changes)


def _every_corner(car, controller, **changes):
    return dataclasses.replace(
        car, front=_controlled(car.front, controller, **changes), rear=_controlled(car.rear, controller, **changes)
    )


def test_equal_areas_give_the_passive_full_car_ride(car):
    """Controllers whose on and off areas are the valve's own area leave the ride as it is (the anti-roll bars
    on, a two-track road: every corner different): the areas stay there (A' = 0, to round-off) and only the
    integrator's steps differ (four more states in the error norm, steps landing on the signals' sign changes),
    so the figures agree to the ride's tolerance (rtol 1e-6: the global error is some 1e-5 of them)."""
    front, rear = (axle.lfd.valves[0].area for axle in (car.front, car.rear))
    road = iso8608("B", 60.0, seed=4, tracks=2)
    passive = full_ride(car, road, 15.0)
    same = full_ride(
        dataclasses.replace(
            car,
            front=_controlled(car.front, Skyhook(valve=0, on_area=front, off_area=front, time_constant=TAU)),
            rear=_controlled(car.rear, Skyhook(valve=0, on_area=rear, off_area=rear, time_constant=TAU)),
        ),
        road,
        15.0,
    )
    for s, a in enumerate((front, front, rear, rear)):
        np.testing.assert_allclose(same.outputs[f"strut{s}.valve_area.0"], a, rtol=1e-9)
    sp, sc = passive.summary(), same.summary()
    keys = ["seat_accel_wk_rms_m_s2", "pitch_accel_rms_rad_s2", "roll_accel_rms_rad_s2"]
    keys += [f"wheel_load_ratio_rms_{c}" for c in CORNERS] + [f"stroke_dynamic_rms_mm_{c}" for c in CORNERS]
    for key in keys:
        assert sc[key] == pytest.approx(sp[key], rel=1e-4), key
    seat_p, seat_c = passive.seat_acceleration(), same.seat_acceleration()
    assert np.max(np.abs(seat_c - seat_p)) < 1e-3 * np.max(np.abs(seat_p))


def test_the_decoupled_front_corner_is_the_controlled_quarter_car(car):
    """The exact limit of the passive test (I_pitch = M a b, no anti-roll bars, both tracks alike): the front
    corner is a quarter car of body mass M b / (2 L) on the same LFD, and with a skyhook at every corner the
    front corner's controller measures that quarter car's body and wheel velocities. Measured at rtol 1e-8: the
    body corner within 1.4e-7 of its range, the tire force within 1.8e-7 of its range, the valve area within
    1.9e-6 of the span on-off, the commands equal at every output sample (it is on 57 % of the time); asserted
    1e-6, 1e-6 and 1e-5 (the area's lag turns a switch's timing error into an area error over tau)."""
    a, b, M = car.a, car.b, car.body_mass
    sky = Skyhook(valve=0, on_area=ON, off_area=OFF, time_constant=TAU)
    dec = dataclasses.replace(_every_corner(car, sky, anti_roll_stiffness=0.0), pitch_inertia=M * a * b)
    road = iso8608("B", 60.0, seed=5)
    speed = 15.0
    r, q, corner, n = front_corner_rides(dec, road, speed)
    o = r.outputs
    assert 0.2 < np.mean(q.valve_command[:, 0] == ON) < 0.8  # the skyhook switches back and forth
    assert np.max(np.abs(corner[:n] - q.body[:n])) < 1e-6 * np.ptp(q.body)
    assert np.max(np.abs(o["tire_force.fl"][:n] - q.wheel_load[:n])) < 1e-6 * np.ptp(q.wheel_load)
    assert np.max(np.abs(o["strut0.valve_area.0"][:n] - q.valve_area[:n, 0])) < 1e-5 * (OFF - ON)
    np.testing.assert_array_equal(o["strut0.valve_command.0"][:n], q.valve_command[:n, 0])


def test_each_corner_switches_on_its_own_body_point_and_wheel(car):
    """On a two-track road with the anti-roll bars every corner moves differently; each corner's command is the
    skyhook's on v_b (v_b - v_w) of that corner, recomputed here from the output coordinates' velocities
    (v_b = heave' + lever pitch' + half-track roll', left +; v_w the wheel's), independently of the engine's
    measured velocities: equal at every sample but those where the signal is within 1e-9 m^2/s^2 of its zero
    (a sample on a switch)."""
    road = iso8608("C", 40.0, seed=2, tracks=2)
    r = full_ride(_every_corner(car, Skyhook(valve=0, on_area=ON, off_area=OFF, time_constant=TAU)), road, 15.0)
    o = r.outputs
    levers = {"fl": (car.a, 1), "fr": (car.a, -1), "rl": (-car.b, 1), "rr": (-car.b, -1)}
    commands = []
    for s, c in enumerate(CORNERS):
        lever, side = levers[c]
        half = (car.front if c[0] == "f" else car.rear).track / 2
        vb = o["heave_velocity"] + lever * o["pitch_velocity"] + side * half * o["roll_velocity"]
        sig = vb * (vb - o[f"wheel_{c}_velocity"])
        cmd = o[f"strut{s}.valve_command.0"]
        clear = np.abs(sig) > 1e-9
        np.testing.assert_array_equal(cmd[clear], np.where(sig[clear] > 0, ON, OFF))
        assert np.mean(clear) > 0.99
        commands.append(cmd)
    assert np.mean(commands[0] != commands[1]) > 0.05 and np.mean(commands[0] != commands[2]) > 0.05


def test_a_multibody_that_measures_no_velocities_refuses_a_controller(car):
    """The kernels cannot tell a body from a wheel in a general Multibody: without strut_body and strut_wheel a
    controlled LFD is refused, naming what to give; giving one of the two is refused as well."""
    sky = Skyhook(valve=0, on_area=ON, off_area=OFF, time_constant=TAU)
    controlled = _every_corner(car, sky)
    mb = car.multibody()
    bare = dataclasses.replace(mb, strut_body=None, strut_wheel=None)
    with pytest.raises(ValueError, match="strut_body and strut_wheel"):
        pack_system(controlled.lfds, None, spec(MULTIBODY).block(system=bare))
    with pytest.raises(ValueError, match="strut_body, strut_wheel: expected both"):
        dataclasses.replace(mb, strut_wheel=None)
    with pytest.raises(ValueError, match="strut_body: shape"):
        dataclasses.replace(mb, strut_body=np.zeros((4, 3)))
    pack_system(car.lfds, None, spec(MULTIBODY).block(system=bare))  # passive: nothing to measure, nothing asked


def test_the_full_car_kinematics_split_into_body_and_wheel_points(car):
    """z_s = x_wheel - x_corner: the strut's compression rate is its wheel's velocity less its body point's
    (G = W - B exactly), and at rest on a flat road each corner's controller sits at its off area."""
    mb = car.multibody()
    assert isinstance(mb, Multibody)
    np.testing.assert_array_equal(mb.strut_wheel - mb.strut_body, mb.struts)
    sysm = _every_corner(car, Skyhook(valve=0, on_area=ON, off_area=OFF)).pack(None)
    y = sysm.rest_state()
    for s in range(4):
        assert y[sysm.layout[f"strut{s}.control"]].tolist() == [OFF]


# -- configuration and command line ------------------------------------------------------------------------


def _car_files(tmp_path, front=SKYHOOK, rear=SKYHOOK):
    for name in ("full_car.toml", "full_car_front_lfd.toml", "full_car_rear_lfd.toml"):
        shutil.copy(ROOT / "examples" / name, tmp_path / name)
    for name, extra in (("full_car_front_lfd.toml", front), ("full_car_rear_lfd.toml", rear)):
        p = tmp_path / name
        p.write_text(p.read_text() + extra)
    return tmp_path / "full_car.toml"


def test_the_full_car_ride_csv_carries_each_corners_valve_area(cli, tmp_path, road_csv):
    """Each axle's LFD file carries its [control]: every corner gets its own controller, and ride.csv its area
    and command per corner; a front-only control leaves the rear passive (no rear columns)."""
    out = tmp_path / "ride"
    r = cli("vehicle", "ride", _car_files(tmp_path), "--road", road_csv, "--speed", "50", "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "ride.csv")
    for c in CORNERS:
        assert df[f"valve0_area_{c}_mm2"].between(1.5 - 1e-9, 40 + 1e-9).all()
        assert set(np.round(df[f"valve0_command_{c}_mm2"], 9)) == {1.5, 40.0}
    front_only = tmp_path / "front_only"
    front_only.mkdir()
    r = cli("vehicle", "ride", _car_files(front_only, rear=""), "--road", road_csv, "--speed", "50", "--out", out / "f")
    assert r.exit_code == 0, r.stderr
    cols = set(pd.read_csv(out / "f" / "ride.csv").columns)
    assert {"valve0_area_fl_mm2", "valve0_area_fr_mm2"} <= cols and not any("_rl_" in k and "valve" in k for k in cols)


@pytest.mark.parametrize(
    "change, match",
    [
        (("valve = 0", "valve = 3"), "control.valve = 3"),
        (('on_area = "1.5 mm^2"', 'on_area = "0 mm^2"'), "control.on_area"),
        (('"skyhook"', '"skyhok"'), "did you mean 'skyhook'"),
    ],
)
def test_a_bad_control_table_of_an_axle_is_refused(cli, tmp_path, road_csv, change, match):
    path = _car_files(tmp_path, front=SKYHOOK.replace(*change))
    out = tmp_path / "out"
    r = cli("vehicle", "ride", path, "--road", road_csv, "--speed", "50", "--out", out)
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert match in lines[0] and "full_car_front_lfd.toml" in lines[0], lines[0]
    assert not out.exists()
