"""Rides of the quarter car: energy balance, agreement with the rig (prescribed) and mass-on-base runs."""

import numpy as np
import pytest

from airspring.analysis.coupled import mass_on_base
from airspring.analysis.history import simulate
from airspring.excitation import Harmonic, Sampled
from airspring.physics.elements import Jenkins, Maxwell, Spring
from airspring.vehicle import QuarterCar, ride
from helpers_models import reference


class Bump:
    """A 1 - cos bump of ``height`` [m] and ``width`` [m] at 2 m on a flat road of ``length`` [m] (synthetic)."""

    def __init__(self, height=0.02, width=0.5, length=8.0):
        self.height, self.width, self.length = height, width, length

    def excitation(self, speed):
        x = np.linspace(0.0, self.length, 4001)
        s = (x - 2.0) / self.width
        h = np.where((s > 0) & (s < 1), 0.5 * self.height * (1 - np.cos(2 * np.pi * s)), 0.0)
        return Sampled(x / speed, h)


class HarmonicRoad:
    """u(t) = a sin(2 pi f t) as a road of the duration ``length / speed`` (a stand-in for airspring.vehicle.road)."""

    def __init__(self, amplitude, frequency, duration):
        self.a, self.f, self.duration = amplitude, frequency, duration
        self.length = duration * 10.0

    def excitation(self, speed):
        return Harmonic(self.a, self.f)


def _car(elements=(), **kw):
    kw = {"body_mass": 600.0, "wheel_mass": 55.0, "tire_stiffness": 2.8e5, **kw}
    return QuarterCar.levelled(reference(elements=elements), **kw)


def _tire_energy(car, delta):
    """Spring energy [J] of a tire that lifts off, at the deflection delta = u - x_w from equilibrium."""
    f = np.maximum(car.static_wheel_load + car.tire_stiffness * delta, 0.0)
    return f**2 / (2 * car.tire_stiffness)


def test_energy_balance_of_a_ride_over_a_bump_with_lift_off():
    car = _car(elements=[Spring(4e3)])
    r = ride(car, Bump(height=0.06, width=0.4), speed=15.0, rtol=1e-8)
    assert (~r.tire_contact).any(), "the bump must lift the wheel off (tests the lift-off branch)"
    e = r.energy_balance()
    # identity of the mechanics: W_road = dE_kin + dE_grav + W_tire + W_LFD, to the integration error
    # (rtol 1e-8 on each state; 1e-6 of the road work leaves a margin of 100)
    assert abs(e["residual_j"]) < 1e-6 * abs(e["road_work_j"])
    # the quadratures against state functions: the tire spring (c_t = 0) ...
    u_end = r.road[-1]
    d_tire = _tire_energy(car, u_end - r.wheel[-1]) - _tire_energy(car, 0.0)
    assert e["tire_work_j"] == pytest.approx(d_tire, rel=1e-5, abs=1e-6 * abs(e["road_work_j"]))
    # ... the gas: W_gas = dU + p_a dV - Q_in (bearing = displacement areas), the spring: k (z1^2 - z0^2)/2
    lfd = car.lfd
    z1 = r.stroke[-1]
    dv = sum(c.volume_at(z1) - c.volume for c in lfd.chambers)
    assert e["gas_work_j"] == pytest.approx(
        e["gas_energy_change_j"] + lfd.ambient_pressure * dv - e["heat_in_j"], abs=1e-6 * abs(e["road_work_j"])
    )
    assert e["elements_work_j"] == pytest.approx(0.5 * 4e3 * z1**2, rel=1e-5, abs=1e-9)


def test_quarter_car_stroke_replayed_on_the_rig_gives_the_same_force():
    # a ride with friction (Jenkins) and Maxwell elements; its stroke history z(t) prescribed on the rig
    # (airspring.analysis.history.simulate) must give the LFD force the body feels, M (a_b + g)
    elements = [Jenkins(2e5, 40.0), Maxwell((3e4,), (0.005,)), Spring(2e3)]
    car = _car(elements=elements)
    r = ride(car, Bump(height=0.02, width=0.6), speed=8.0, fs=2000.0, rtol=1e-8)
    rig = simulate(car.lfd, Sampled(r.time, r.stroke), t_out=r.time)
    f_body = car.body_mass * (r.body_accel + car.gravity)
    span = np.ptp(f_body)
    # the stroke is resampled at 2 kHz and spline-interpolated for the rig: ~1e-4 of the force swing
    assert np.max(np.abs(rig.force - f_body)) < 2e-3 * span


def test_a_stiff_tire_makes_the_quarter_car_a_mass_on_base():
    # k_t -> infinity: the wheel follows the road, z = u - x_b as in mass_on_base with the body mass
    a, f, t_end = 1e-3, 1.5, 2.0
    car = _car(elements=[Maxwell((2e4,), (0.02,))], tire_stiffness=1e9, wheel_mass=1.0)
    t = np.linspace(0.0, t_end, 2001)
    r = ride(car, HarmonicRoad(a, f, t_end), speed=10.0, t_out=t, rtol=1e-8)
    mb = mass_on_base(car.lfd, Harmonic(a, f), t_end, t_out=t, mass=car.body_mass, weight=car.body_weight)
    # the tire deflects by F_dyn / k_t ~ 1e3 N / 1e9 N/m = 1e-6 m: 1e-3 of the road amplitude
    assert np.max(np.abs(r.body - mb.x)) < 3e-3 * a
    assert np.max(np.abs(r.wheel - r.road)) < 3e-3 * a


def test_ride_rejects_bad_input():
    car = _car()
    with pytest.raises(ValueError, match="speed"):
        ride(car, Bump(), speed=0.0)
    with pytest.raises(ValueError, match="cannot carry"):
        _ = QuarterCar(reference().replace(initial_pressure=1.2e5), 600.0, 55.0, 2.8e5).equilibrium_compression


def test_explicit_pressure_finds_the_static_equilibrium():
    # 9 bar in the reference LFD carries 6400 N at z = 0; a 700 kg body compresses it until F(z) = M g
    car = QuarterCar(reference(elements=[Spring(3e3)]), 700.0, 55.0, 2.8e5)
    z = car.equilibrium_compression
    assert z > 0 and car.static_force(z) == pytest.approx(700.0 * car.gravity, rel=1e-12)
    r = ride(car, Bump(height=1e-9), speed=10.0)  # a flat road: the car stays at rest at equilibrium
    assert np.max(np.abs(r.body)) < 1e-9 and np.max(np.abs(r.body_accel)) < 1e-6


def test_periodic_response_with_friction_is_the_end_of_a_long_ride():
    # the shooting (with the Jenkins histories iterated to their periodic loop) against brute force:
    # 60 s of a harmonic road from equilibrium, the last period's first harmonics
    from airspring.vehicle import first_harmonic, response

    a, f = 1e-3, 6.0
    car = _car(elements=[Jenkins(2e5, 30.0), Maxwell((3e4,), (0.005,))])
    row = response(car, [a], [f], workers=1, progress=False).table.iloc[0]
    assert row["converged"]
    T, n = 1 / f, 128
    t_end = 360 * T
    t = t_end - T + np.arange(n) * T / n
    r = ride(car, HarmonicRoad(a, f, t_end), speed=10.0, t_out=np.concatenate(([0.0], t)), rtol=1e-8)
    body = abs(first_harmonic(r.body[1:])) / a
    wlr = abs(first_harmonic(r.wheel_load[1:])) / car.static_wheel_load
    # the thermal transient decays slowly: the body gain of the ride's last period moves by 1.3e-3 from
    # 20 to 40 s and by 1.9e-4 from 40 to 60 s (a time constant of ~10 s), so after 60 s ~3e-5 of it is
    # left; the friction ride itself is accurate to 1.3e-5 (rtol 1e-8 against 1e-9). Measured: 1.2e-5 in
    # the body gain; agreement asserted to 1e-4 (at 40 s it was 2.0e-4, the transient)
    assert body == pytest.approx(row["body_gain"], rel=1e-4)
    assert wlr == pytest.approx(row["wheel_load_ratio"], rel=1e-4)
