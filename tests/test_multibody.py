"""Several struts on one mechanics: the multibody vehicle, built as data from outside the package.

A half car (body heave and pitch, two wheels, a front and a rear LFD of different design, the rear
wheel meeting the road a wheelbase later) is described here as a ``Multibody``, the way a user adds a
vehicle without touching the compiled code (docs/kinds.md). It is checked against the compiled
quarter car (the same physics written as a different mechanics), its own energy balance, and
finite differences of its analytic Jacobian.
"""

import numpy as np
import pytest

from airspring.excitation import Sampled, Tracks
from airspring.numerics.kernels import (
    MULTIBODY,
    QUARTER_CAR,
    pack_system,
    system_derivatives,
    system_output,
    system_rhs,
)
from airspring.numerics.mechanics import spec
from airspring.numerics.mechanics.multibody import Multibody
from airspring.numerics.solve import advance, rest_state, state_scales
from airspring.physics.elements import Maxwell, Spring
from airspring.vehicle.car import STANDARD_GRAVITY, QuarterCar
from helpers_models import reference

M, MW, KT, CT = 600.0, 55.0, 2.8e5, 150.0  # quarter car: body, wheel [kg], tire [N/m], [N s/m]


def _road(duration=2.0, n=401, seed=4):
    """A smooth synthetic road height [m] over time [s]: a few sines (amplitudes 2-5 mm, 1.1-9 Hz)."""
    t = np.linspace(0.0, duration, n)
    rng = np.random.default_rng(seed)
    u = sum(
        a * np.sin(2 * np.pi * f * t + p)
        for a, f, p in zip((5e-3, 3e-3, 2e-3), (1.1, 4.3, 9.0), rng.uniform(0, 2 * np.pi, 3))
    )
    return t, u - u[0]


def _quarter_car_multibody(car):
    """The quarter car as a Multibody: z = x_w - x_b, d = u - x_w, gravity as the load."""
    g = car.gravity
    return Multibody(
        dofs=("body", "wheel"),
        mass=[car.body_mass, car.wheel_mass],
        struts=[[-1.0, 1.0]],
        contacts=[[0.0, 1.0]],
        preload=[car.static_wheel_load],
        contact_stiffness=[car.tire_stiffness],
        contact_damping=[car.tire_damping],
        load=[-car.body_mass * g, -car.wheel_mass * g],
    )


def half_car(front_load, rear_load, wheelbase=2.8, a=1.2, pitch_inertia=1100.0, delay=0.0, pitch_stiffness=0.0):
    """A half car (per side of a car): heave x and pitch theta (nose up) of a body of mass M on two wheels.

    The body's corner heights are x + a theta (front) and x - b theta (rear); the body mass follows from the
    two static strut loads [N] (levelled struts); the rear contact meets the road ``delay`` [s] later.
    ``pitch_stiffness`` [N m/rad] adds a spring on pitch to the body (e.g. a stand-in for an anti-pitch link).
    """
    b = wheelbase - a
    g = STANDARD_GRAVITY
    mass = (front_load + rear_load) / g
    # levelled struts carry the loads at z = 0: the static moments balance when front_load * a = rear_load * b
    assert abs(front_load * a - rear_load * b) < 1e-9 * front_load * a
    K = np.zeros((4, 4))
    K[1, 1] = pitch_stiffness
    return Multibody(
        dofs=("heave", "pitch", "wheel_front", "wheel_rear"),
        mass=[mass, pitch_inertia, MW, MW],
        struts=[[-1.0, -a, 1.0, 0.0], [-1.0, b, 0.0, 1.0]],  # z = x_wheel - (corner height)
        contacts=[[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
        preload=[front_load + MW * g, rear_load + MW * g],
        contact_stiffness=[KT, KT],
        contact_damping=[CT, CT],
        load=[-mass * g, 0.0, -MW * g, -MW * g],
        delay=[0.0, delay],
        stiffness=K,
        lengths=[1.0, a, 1.0, 1.0],
        contact_names=("front", "rear"),
        strut_names=("front", "rear"),
    )


def _levelled(model, load):
    return model.replace(
        initial_pressure=model.pressure_for_load(load, model.bearing_area(0.0), model.ambient_pressure)
    )


def _run(system_or_P, y0, hist, t1, rtol, exc_stops, t_out, n_outputs=None, scales=None):
    atol = rtol / 100 * scales
    y, out, _ = advance(
        system_or_P,
        hist,
        y0,
        0.0,
        t1,
        rtol,
        atol,
        1e-4,
        2e-3,
        exc_stops,
        t_out=t_out,
        n_outputs=n_outputs,
        method="rodas5p",
    )
    return y, out


def test_a_multibody_quarter_car_rides_as_the_compiled_quarter_car():
    # the same quarter car through two mechanics: the compiled quarter_car module and the Multibody data
    # (the same equations, summed in another order, so each integration's own error separates them): at
    # rtol 1e-9 the body accelerations agree to 3.4e-9 of their range (5.5e-8 at rtol 1e-6); 3e-8 asserted
    car = QuarterCar.levelled(reference(), M, MW, KT, CT)
    t, u = _road()
    exc = Sampled(t, u)
    t_out = np.linspace(0.0, t[-1], 801)
    stops = exc.breakpoints(0.0, t[-1])
    P = car.pack(exc)
    lay = P.layout
    scales = state_scales(car.lfd, P, 1e-2)
    y0 = rest_state(car.lfd, P)
    hist = np.zeros(P.nj + 1)
    _, out_q = _run(P, y0, hist, t[-1], 1e-9, stops, t_out, scales=scales)
    sysm = pack_system([car.lfd], exc, spec(MULTIBODY).block(system=_quarter_car_multibody(car)))
    names = sysm.output_names()
    ym0 = sysm.rest_state()
    _, out_m = _run(sysm.P, ym0, sysm.history(0.0), t[-1], 1e-9, stops, t_out, sysm.n_outputs, sysm.scales(1e-2))
    a_q = out_q[:, P.n_outputs - 3]  # quarter car's body_accel column
    a_m = out_m[:, names.index("body_accel")]
    assert np.ptp(a_q) > 1.0  # the road shakes the body (m/s^2)
    assert np.max(np.abs(a_m - a_q)) < 3e-8 * np.ptp(a_q)
    z_m = out_m[:, names.index("strut0.z")]
    assert np.max(np.abs(z_m - out_q[:, 0])) < 3e-8 * np.ptp(out_q[:, 0])
    assert lay["mechanics"].stop - lay["mechanics"].start == 4 and sysm.layout["mechanics"].stop == 2 * 2 + 4


def _half_car_system(front, rear, speed=15.0, wheelbase=2.8, **kw):
    t, u = _road(duration=2.5)
    fl, rl = 3300.0, 3300.0 * 1.2 / 1.6
    hc = half_car(fl, rl, wheelbase=wheelbase, delay=wheelbase / speed, **kw)
    models = [_levelled(front, fl), _levelled(rear, rl)]
    road = Tracks(t, [u])
    return pack_system(models, road, spec(MULTIBODY).block(system=hc)), hc, road


def _rear_lfd():
    """A rear LFD unlike the front one: a larger valve, a bellows spring and a Maxwell branch."""
    return reference(area=9e-6, elements=[Spring(6e3), Maxwell((2e4,), (0.01,))])


def test_half_car_closes_its_energy_balance():
    # W_road = d(kinetic + spring + gravity potential) + sum of the struts' work + W_tire + W_damping: each term
    # is integrated with the states (quadratures), so the balance closes to the integration's accuracy:
    # measured 2.4e-10 of the terms' magnitude at rtol 1e-9 (4.2e-9 at rtol 1e-6); 3e-9 asserted
    sysm, hc, road = _half_car_system(reference(), _rear_lfd(), pitch_stiffness=2e4)
    t = road.time
    y0 = sysm.rest_state()
    t_out = np.linspace(0.0, t[-1], 251)
    y1, out = _run(sysm.P, y0, sysm.history(0.0), t[-1], 1e-9, np.zeros(0), t_out, sysm.n_outputs, sysm.scales(1e-2))
    lay = sysm.layout
    x0, x1 = y0[lay["mechanics"]][:4], y1[lay["mechanics"]][:4]
    v0, v1 = y0[lay["mechanics"]][4:], y1[lay["mechanics"]][4:]
    kinetic = 0.5 * hc.mass @ (v1**2 - v0**2)
    potential = 0.5 * (x1 @ hc.stiffness @ x1 - x0 @ hc.stiffness @ x0) - hc.load @ (x1 - x0)
    struts = sum(y1[lay[f"strut{s}.w_gas"]] + y1[lay[f"strut{s}.w_elements"]] for s in range(2))
    w_road, w_tire, w_damp = (y1[lay[k]] for k in ("w_road", "w_tire", "w_damping"))
    residual = w_road - (kinetic + potential + struts + w_tire + w_damp)
    magnitude = abs(w_road) + abs(struts) + abs(w_tire) + abs(w_damp)
    assert abs(w_road) > 1.0 and w_damp == 0.0 and abs(w_tire) > 0  # the road does work; no dampers here
    assert abs(residual) < 3e-9 * magnitude
    names = sysm.output_names()
    # the rear wheel meets the road a wheelbase later: its road input is the front one delayed by L/v
    d = 2.8 / 15.0
    np.testing.assert_allclose(out[:, names.index("road.front")], road.at(t_out), rtol=0, atol=1e-15)
    np.testing.assert_allclose(out[:, names.index("road.rear")], road.at(t_out - d), rtol=0, atol=1e-15)
    assert np.ptp(out[:, names.index("road.rear")]) > 5e-3


def test_half_car_jacobian_and_time_derivative_are_exact():
    # the analytic Jacobian of two struts on the multibody (chain rule per strut) against forward differences,
    # and df/dt (the tires: the road enters through them, the rear one delayed) against a central difference
    sysm, hc, _ = _half_car_system(reference(), _rear_lfd(), pitch_stiffness=2e4)
    P = sysm.P
    y = sysm.rest_state()
    lay = sysm.layout
    rng = np.random.default_rng(3)
    y[lay["mechanics"]] += rng.normal(0, [2e-3, 2e-3, 1e-3, 1e-3, 5e-2, 5e-2, 3e-2, 3e-2])
    for s in range(2):
        y[lay[f"strut{s}.energy"]] *= 1 + rng.normal(0, 0.02, 2)
    y[lay["strut1.maxwell"]] = 7.0
    n, nd, tt = len(y), sysm.n_dynamic, 0.61
    hist = sysm.history(0.0)
    rtol = 1e-8
    atol = rtol * sysm.scales(1e-3)
    f0 = np.empty(n)
    system_rhs(tt, y, P, hist, f0)
    jac, fx, ja, fa = np.zeros((n, n)), np.zeros(n), np.zeros((n, n)), np.zeros(n)
    used = system_derivatives(tt, y, P, hist, f0, ja, fa, np.empty(n), np.empty(n), atol, rtol, np.ones(n), 1e-7, True)
    system_derivatives(tt, y, P, hist, f0, jac, fx, np.empty(n), np.empty(n), atol, rtol, np.ones(n), 1e-7, False)
    assert used == 0  # analytic: no right-hand side
    scale = np.maximum(np.abs(jac[:, :nd]).max(axis=0, keepdims=True), 1e-300)
    assert np.max(np.abs(ja[:, :nd] - jac[:, :nd]) / scale) < 2e-5  # forward differences: truncation ~1e-7
    d = 1e-6
    fp, fm = np.empty(n), np.empty(n)
    system_rhs(tt + d, y, P, hist, fp)
    system_rhs(tt - d, y, P, hist, fm)
    central = (fp - fm) / (2 * d)
    assert np.max(np.abs(fa - central)) < 1e-6 * np.abs(central).max()
    assert np.abs(fa[lay["mechanics"]]).max() > 0  # the tires carry the road's rate


def test_a_system_names_every_span_once():
    sysm, hc, _ = _half_car_system(reference(), _rear_lfd())
    lay = sysm.layout
    taken = np.zeros(sysm.size, int)
    for key, v in lay.items():
        if isinstance(v, slice):
            if key != "mechanics":
                taken[v] += 1
        elif key not in ("n_dynamic", "size") and not key.startswith("mechanics."):
            taken[v] += 1
    taken[lay["mechanics"]] += 1
    assert np.all(taken == 1)  # every state in exactly one named span
    names = sysm.output_names()
    assert len(names) == len(set(names)) == sysm.n_outputs
    row = np.empty(sysm.n_outputs)
    system_output(0.0, sysm.rest_state(), sysm.P, sysm.history(0.0), row)
    # at rest on levelled struts: each strut carries its corner's load, each tire its wheel's share
    assert row[names.index("strut0.force")] == pytest.approx(3300.0, rel=1e-9)
    assert row[names.index("strut1.force")] == pytest.approx(3300.0 * 1.2 / 1.6, rel=1e-9)
    assert row[names.index("heave_accel")] == pytest.approx(0.0, abs=1e-9)
    assert row[names.index("pitch_accel")] == pytest.approx(0.0, abs=1e-9)


def test_a_mechanics_gets_as_many_struts_as_it_carries():
    car = QuarterCar.levelled(reference(), M, MW, KT)
    t, u = _road()
    with pytest.raises(ValueError, match="carries 1 strut"):
        pack_system(
            [car.lfd, car.lfd], Sampled(t, u), spec(QUARTER_CAR).block(body_mass=M, wheel_mass=MW, tire_stiffness=KT)
        )
    with pytest.raises(ValueError, match="multibody mass"):
        Multibody(dofs=("a",), mass=[-1.0], struts=[[1.0]], contacts=[[1.0]], preload=[0.0], contact_stiffness=[1.0])
    with pytest.raises(ValueError, match="multibody struts: shape"):
        Multibody(
            dofs=("a", "b"),
            mass=[1.0, 1.0],
            struts=[[1.0]],
            contacts=[[1.0, 0.0]],
            preload=[0.0],
            contact_stiffness=[1.0],
        )
