"""Steps land on the kinks of the valve laws and of the friction elements (kernels.system_switches, the
integrator's ``switches``).

The orifice law's laminar branch (pi > pi_lam) has twice the slope in pi of the orifice law at pi_lam,
the enthalpy a valve carries switches chambers where the flow reverses, and a pressure-limiting valve's
area has kinks where it opens and where it is fully open. A Rodas4
step across such a kink has a local error of low order that its embedded estimate misjudges. These
tests integrate one period from the periodic state of a tight solve (rtol 1e-12) at the default
rtol 1e-8 and compare the end state and the gas work with the tight period.
"""

import dataclasses

import numpy as np
import pytest

from airspring.analysis.harmonic import _setup, characterize
from airspring.excitation import Harmonic
from airspring.numerics.solve import advance
from airspring.physics.valves import PressureLimitingValve
from helpers_models import reference


def _period_errors(model, amplitude, frequency):
    """{switches: (relative error of W_gas, largest error of the dynamic states over their scales)} at rtol 1e-8."""
    tight = model.replace(solver=dataclasses.replace(model.solver, rtol=1e-12, atol=1e-14, shooting_tol=1e-11))
    x = characterize(tight, amplitude, frequency).state
    exc = Harmonic(amplitude, frequency)
    P, sc, y_rest = _setup(model, exc)
    T, nd, lay = exc.period, P.layout["n_dynamic"], P.layout
    y0 = y_rest.copy()
    y0[:nd], y0[nd:] = x, 0.0

    def period(rtol, switches):
        return advance(
            P,
            np.zeros(P.nj + 1),
            y0,
            0.0,
            T,
            rtol,
            rtol / 100 * sc,
            T / 50,
            T / 4,
            exc.stops(0.0, T),
            switches=switches,
        )[0]

    ref = period(1e-12, True)
    out = {}
    for switches in (True, False):
        y = period(1e-8, switches)
        out[switches] = (abs(y[lay["w_gas"]] / ref[lay["w_gas"]] - 1), np.max(np.abs(y[:nd] - ref[:nd]) / sc[:nd]))
    return out


def test_laminar_boundary_is_landed_on():
    # the reference LFD at 2 mm, 3.98 Hz: its pressure ratio crosses pi_lam = 0.999 four times a period;
    # measured W_gas 7.7e-9 and states 6.5e-11 with the landing, 9.0e-6 and 6.0e-7 across the kinks
    err = _period_errors(reference(), 2e-3, 3.981071705534973)
    assert err[True][0] < 5e-8 and err[True][1] < 1e-9
    assert err[False][0] > 1e-6  # what the landing removes (the test can tell the two apart)


@pytest.mark.parametrize("resilience, frequency", [(1e-9, 5.0), (3e-10, 2.0)])
def test_pressure_limiting_kinks_are_landed_on(resilience, frequency):
    # a pressure-limiting valve opening at 5 kPa and fully open 4 kPa or 13 kPa later: measured state errors
    # 2.0e-10 and 3.7e-11 with the landing (2.8e-8 and 9.9e-10 across the kinks)
    plv = PressureLimitingValve(
        between=("upper", "lower"), opening_pressure=5e3, area_resilience=resilience, max_area=4e-6, leak_area=2e-7
    )
    err = _period_errors(reference(valve=plv), 2e-3, frequency)
    assert err[True][1] < 3e-9
    assert err[True][1] < 0.3 * err[False][1]


def test_a_friction_car_lands_on_the_turning_points_of_the_stroke(monkeypatch):
    # the Jenkins histories are updated exactly at the end of each step, which needs a monotone stroke
    # within a step; on the quarter car the turning points are not known in advance, so zdot is a switching
    # function (and each element's slip onset). 3 s of a 1 mm, 6 Hz road from rest, body against rtol 1e-11:
    # measured at the ride's default rtol 1e-6 (Rodas5P) 1.4e-6 of the road amplitude with the landing (2.3e-6
    # before the friction kinks were predicted, rosenbrock._predicted_switch), 1.0e-3
    # without (Rodas4: 5.2e-7 and 1.5e-4; without the landing rtol 1e-11 is still 4.8e-7 and rtol 1e-12 1.2e-7
    # from the landed solution; landed, the two agree to 1.2e-11)
    import airspring.numerics.solve as solve
    from airspring.physics.elements import Jenkins, Maxwell, Spring
    from airspring.vehicle import QuarterCar, ride
    from test_vehicle_ride import HarmonicRoad

    car = QuarterCar.levelled(
        reference(elements=[Jenkins(2e5, 40.0), Maxwell((3e4,), (0.005,)), Spring(2e3)]),
        body_mass=600.0,
        wheel_mass=55.0,
        tire_stiffness=2.8e5,
    )
    road, t = HarmonicRoad(1e-3, 6.0, 3.0), np.linspace(0.0, 3.0, 3001)

    def body_error():
        ref = ride(car, road, speed=10.0, t_out=t, rtol=1e-11).body
        return np.max(np.abs(ride(car, road, speed=10.0, t_out=t).body - ref)) / 1e-3

    landed = body_error()
    integrator = solve.integrator

    def straddling(mode, method):  # the integrator of that mechanics and method, told not to land on switches
        integrate = integrator(mode, method)
        return lambda *a: integrate(*a[:-2], True, False)

    monkeypatch.setattr(solve, "integrator", straddling)
    straddled = body_error()
    assert landed < 4e-6
    assert straddled > 100 * landed


def test_a_slip_onset_is_predicted_where_it_is():
    # on the rig the stroke is the excitation's, so the Taylor path holds the exact slip onset: a Jenkins
    # element of 2e5 N/m, 40 N from rest under 2 mm at 3 Hz slips at z = 0.2 mm; the prediction is found
    # by scipy's brentq on the switching function itself, to the prediction's 1e-6 of the step
    from scipy.optimize import brentq

    from airspring.numerics.kernels import (
        mechanics_switches,
        pack,
        switch_count,
        switch_floors,
        system_rhs,
        system_switches,
    )
    from airspring.numerics.rosenbrock import _predicted_switch
    from airspring.numerics.solve import rest_state, state_scales
    from airspring.physics.elements import Jenkins

    model = reference(elements=[Jenkins(2e5, 40.0)])
    P = pack(model, Harmonic(2e-3, 3.0))
    y, hist = rest_state(model, P), np.zeros(P.nj + 1)
    n, nsw, k0 = len(y), switch_count(P.i), mechanics_switches(P.i)
    g0, gfloor, gtmp, f0 = np.empty(nsw), np.empty(nsw), np.empty(nsw), np.empty(n)
    system_switches(0.0, y, P, hist, g0)
    switch_floors(P, 1e-8, 1e-10 * state_scales(model, P), gfloor)
    system_rhs(0.0, y, P, hist, f0)
    h, z = 8e-3, np.zeros(n)

    def slip(t):
        system_switches(t, y, P, hist, gtmp)
        return gtmp[k0 + 1]

    exact = brentq(slip, 0.0, h, xtol=1e-15) / h
    assert exact == pytest.approx(np.arcsin(0.1) / (2 * np.pi * 3.0) / h, rel=1e-12)  # z = 2 mm sin(wt) = 0.2 mm
    theta = _predicted_switch(
        P,
        hist,
        0.0,
        h,
        y,
        f0,
        z,
        np.zeros((n, n)),
        P.layout["n_dynamic"],
        np.zeros((3, n)),
        g0,
        gfloor,
        np.empty(nsw),
        gtmp,
        np.empty(n),
        k0,
    )
    assert theta == pytest.approx(exact, abs=1e-6)
    # a step that ends before the onset has nothing predicted
    assert (
        _predicted_switch(
            P,
            hist,
            0.0,
            0.9 * exact * h,
            y,
            f0,
            z,
            np.zeros((n, n)),
            P.layout["n_dynamic"],
            np.zeros((3, n)),
            g0,
            gfloor,
            np.empty(nsw),
            gtmp,
            np.empty(n),
            k0,
        )
        == 1.0
    )


def test_a_ride_with_friction_costs_about_what_it_costs_without():
    # the reference quarter car, 4 s of a synthetic ISO 8608 class B road at 60 km/h, with and without a Jenkins
    # element and a two-element Masing bellows (three elements: per stroke cycle two turning points and up to six
    # slip onsets). The friction kinks are predicted before each step and the step aimed at them: measured
    # 34 713 right-hand sides against 31 272 (1.11x), 392 rejected steps against 422. Before the prediction
    # the steps were rejected across the kinks first: 48 855 (1.56x) and 1 474.
    # Accuracy, body acceleration against rtol 1e-10 (rms over its std): 2.2e-5 with friction and 1.3e-5
    # without at the ride's rtol 1e-6; at rtol 1e-8 2.7e-7 and 2.1e-7 (the aim's margin shrinks with rtol,
    # rosenbrock.SWITCH_AIM; a fixed one of 5e-4 left 7.1e-7 against 2.1e-7 here)
    from pathlib import Path

    from airspring.physics.elements import Jenkins, Masing
    from airspring.vehicle import load_quarter_car, ride
    from airspring.vehicle.road import iso8608

    car = load_quarter_car(Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml")
    friction = car.replace(lfd=car.lfd.replace(elements=(Jenkins(3e5, 60.0), Masing((2e5, 1e5), (20.0, 40.0)))))
    speed = 60 / 3.6
    road = iso8608("B", 4.0 * speed, seed=1)
    runs = {}
    for name, c in (("plain", car), ("friction", friction)):
        ref = ride(c, road, speed, rtol=1e-10).body_accel
        for rtol in (1e-6, 1e-8):
            r = ride(c, road, speed, rtol=rtol)
            runs[name, rtol] = (r, np.sqrt(np.mean((r.body_accel - ref) ** 2)) / np.std(ref))
    plain, fric = runs["plain", 1e-6][0], runs["friction", 1e-6][0]
    assert fric.rhs_evaluations < 1.2 * plain.rhs_evaluations
    assert fric.rejected < 1.1 * plain.rejected
    assert runs["friction", 1e-6][1] < 5e-5
    assert runs["friction", 1e-8][1] < 2.0 * runs["plain", 1e-8][1]
