"""The analytic Jacobian of the kernels against forward differences, in every flow regime."""

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics.kernels import (
    MASS_ON_BASE,
    QUARTER_CAR,
    fd_jacobian_columns,
    jacobian_signs,
    pack,
    system_derivatives,
    system_jacobian,
    system_output,
    system_rhs,
)
from airspring.numerics.solve import rest_state, state_scales
from airspring.physics.elements import Coulomb, Damper, Masing, Maxwell, Spring
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import LinearValve, PressureLimitingValve
from helpers_models import A1, A2, AW, V1, V2, reference


def _state(model, P, dp_ratio, dT=0.0):
    """A state with chamber 1 at p0 * (1 + dp_ratio) and T0 + dT (chamber 2 at p0, T0), Maxwell forces non-zero."""
    y = rest_state(model, P)
    n = P.n
    y[0] *= (1 + dp_ratio) * 293.15 / (293.15 + dT)  # mass for the pressure at the higher temperature
    y[n] *= 1 + dp_ratio
    lay = P.layout
    y[lay["maxwell"]] = np.linspace(5.0, -3.0, P.nq) if P.nq else y[lay["maxwell"]]
    return y


VALVES = {
    "orifice": None,
    "linear": LinearValve(between=("upper", "lower"), conductance=3e-9),
    "limiting": PressureLimitingValve(
        between=("upper", "lower"), opening_pressure=2e3, area_resilience=2e-11, max_area=5e-6, leak_area=1e-7
    ),
}


MODES = {
    "prescribed": {},
    "mass": {"mode": MASS_ON_BASE, "mass": 600.0, "weight": 6400.0},
    "quarter_car": {
        "mode": QUARTER_CAR,
        "body_mass": 600.0,
        "wheel_mass": 55.0,
        "tire_stiffness": 2.8e5,
        "tire_damping": 200.0,
    },
}


def _derivatives(model, P, y, hist, t, analytic, rtol=1e-8):
    """(jac, fx, right-hand sides used) of system_derivatives; forward differences where ``analytic`` is False."""
    n = len(y)
    atol = rtol * state_scales(model, P)  # steps 1.5e-8 of the state scales: rounding ~1e-8, truncation ~1e-7
    f0 = np.empty(n)
    system_rhs(t, y, P, hist, f0)
    jac, fx = np.zeros((n, n)), np.zeros(n)
    used = system_derivatives(
        t, y, P, hist, f0, jac, fx, np.empty(n), np.empty(n), atol, rtol, np.ones(n), 1.5e-8 * max(t, 1e-3), analytic
    )
    return jac, fx, used


def _assert_columns_close(P, ja, jf, tol):
    """Every column of the dynamic states within ``tol`` of the largest entry of its difference column."""
    nd = P.layout["n_dynamic"]
    scale = np.maximum(np.abs(jf[:, :nd]).max(axis=0, keepdims=True), 1e-300)
    worst = np.max(np.abs(ja[:, :nd] - jf[:, :nd]) / scale)
    assert worst < tol, worst


def _assert_analytic_jacobian(model, P, y, hist, tol=2e-5):
    """Every column and df/dt of the analytic derivatives within ``tol`` of forward differences, no right-hand side
    used (forward differences with step 1.5e-8 relative: error ~1e-7 of the column scale)."""
    ja, fa, used = _derivatives(model, P, y, hist, 0.03, True)
    jf, ff, _ = _derivatives(model, P, y, hist, 0.03, False)
    assert used == 0
    _assert_columns_close(P, ja, jf, tol)
    assert np.max(np.abs(fa - ff)) < tol * np.abs(ff).max()
    return ja


@pytest.mark.parametrize("valve", list(VALVES))
@pytest.mark.parametrize("dp_ratio", [-0.6, -0.2, -2e-4, 1e-4, 0.05, 0.9], ids=lambda x: f"dp{x}")
@pytest.mark.parametrize("mode", list(MODES))
def test_analytic_jacobian_matches_finite_differences(valve, dp_ratio, mode):
    # dp_ratio covers reverse and forward choked (|dp| > 47 %), subsonic and laminar (|dp| < 0.1 %) flow; every
    # column (gas, Maxwell, and the mechanical ones by the chain rule through z and zdot) and df/dt
    model = reference(valve=VALVES[valve], elements=[Spring(8e3), Maxwell((6e3, 2e3), (0.002, 0.2))])
    P = pack(model, Harmonic(2e-3, 3.0), **MODES[mode])
    y = _state(model, P, dp_ratio, dT=4.0)
    if mode == "quarter_car":
        y[P.layout["mechanics"]] = [1e-3, -0.05, 3e-3, 0.12]
    hist = np.zeros(P.nj + 1)
    ja, fa, used = _derivatives(model, P, y, hist, 0.03, True)
    jf, ff, _ = _derivatives(model, P, y, hist, 0.03, False)
    assert used == 0  # no right-hand side: all analytic
    # forward differences with step 1.5e-8 relative: error ~1e-7 of the column scale
    _assert_columns_close(P, ja, jf, 2e-5)
    assert np.max(np.abs(fa - ff)) < 2e-5 * np.abs(ff).max()


def _rich_model():
    """The reference LFD with tabulated areas (knots inside the stroke) and every element kind, Jenkins ones
    included."""
    zk = np.array([-0.02, -0.004, 0.003, 0.02])
    up = AreaTable(zk, A1 * np.array([0.9, 0.97, 1.02, 1.1]))
    lo = AreaTable(zk, A2 * np.array([1.1, 1.0, 0.96, 0.9]))
    chambers = [
        Chamber("upper", V1, up, AreaTable(zk, A1 * np.array([0.95, 0.99, 1.0, 1.05])), AW),
        Chamber("lower", V2, lo, lo, AW),
    ]
    elements = [
        Spring(8e3),
        Maxwell((6e3,), (0.01,)),
        Coulomb(150.0, 2e5),
        Masing((1e5, 3e4), (80.0, 200.0)),
        Damper(300.0, velocity=(0.0, 0.1, 0.5), force=(0.0, 50.0, 120.0)),
    ]
    return reference(elements=elements).replace(chambers=chambers)


@pytest.mark.parametrize("direction", [1, -1], ids=["compressing", "extending"])
@pytest.mark.parametrize("mode", list(MODES))
def test_jacobian_with_friction_tables_and_dampers(mode, direction):
    # the Jenkins elements at the start of a step: one slipping at +F_s, one at -F_s, one sticking (tangent
    # 0 moving on in the slip direction, k moving back: one-sided, as the directed differences see it); the
    # area tables' slopes and the damper table's; in both directions of motion
    model = _rich_model()
    P = pack(model, Harmonic(2e-3, 3.0), **MODES[mode])
    y = _state(model, P, 0.03, dT=2.0)
    lay = P.layout
    t = 0.03 if direction > 0 else 0.1  # udot > 0 at 0.03 s, < 0 at 0.1 s
    if mode == "mass":
        y[lay["mechanics"]] = [1e-4, 0.0]
    if mode == "quarter_car":
        y[lay["mechanics"]] = [1e-3, -0.03 * direction, 2.5e-3, 0.09 * direction]
    f0 = np.empty(len(y))
    system_rhs(t, y, P, np.zeros(P.nj + 1), f0)
    z, zdot = _compression(P, y, t)
    assert np.sign(zdot) == direction
    slip = [fs for _, fs in model.primitives.jenkins]
    hist = np.array([slip[0], -slip[1], 0.3 * slip[2], z])
    ja, fa, used = _derivatives(model, P, y, hist, t, True)
    jf, ff, _ = _derivatives(model, P, y, hist, t, False)
    assert used == 0
    _assert_columns_close(P, ja, jf, 2e-5)
    assert np.max(np.abs(fa - ff)) < 2e-5 * np.abs(ff).max()


def _compression(P, y, t):
    """(z, zdot) of the state (the first two output columns)."""
    row = np.empty(P.n_outputs)
    system_output(t, y, P, np.zeros(P.nj + 1), row)
    return row[0], row[1]


#: the quarter car of the two tests below: the reference tire with damping
QUARTER = dict(mode=QUARTER_CAR, body_mass=600.0, wheel_mass=55.0, tire_stiffness=2.8e5, tire_damping=900.0)


def _moving_quarter_car(model, exc, wheel, dp_ratio, dT=0.0):
    """Packed quarter car and a state with the body and wheel moving, the wheel ``wheel`` [m] above its rest."""
    P = pack(model, exc, **QUARTER)
    y = _state(model, P, dp_ratio, dT)
    im = P.layout["mechanics"].start
    y[im : im + 4] = [1e-3, -0.05, wheel + 2e-3, 0.12]
    return P, y, im


@pytest.mark.parametrize("wheel, label", [(0.0, "in contact"), (0.05, "lifted off")])
def test_quarter_car_columns_by_the_chain_rule(wheel, label):
    # the body's and the wheel's columns from the LFD's partials by z and zdot plus the tire (own_jacobian);
    # against forward differences of every column, with tire damping, in contact and with the wheel 50 mm
    # above the road (F_t = 0: no tire terms, but W_tire still depends on v_w through F_t = 0)
    model = reference(elements=[Spring(8e3), Maxwell((6e3,), (0.01,))])
    P, y, im = _moving_quarter_car(model, Harmonic(2e-3, 3.0), wheel, 0.02, dT=2.0)
    n, nd = len(y), P.layout["n_dynamic"]
    hist = np.zeros(P.nj + 1)
    atol = 1e-10 * state_scales(model, P)
    signs = np.ones(n)
    t = 0.02
    jacobian_signs(t, y, P, signs)
    f0 = np.empty(n)
    system_rhs(t, y, P, hist, f0)
    ja, jf = np.zeros((n, n)), np.zeros((n, n))
    used = system_jacobian(t, y, P, hist, f0, ja, np.empty(n), np.empty(n), atol, 1e-8, signs)
    fd_jacobian_columns(t, y, P, hist, f0, jf, np.empty(n), np.empty(n), atol, 1e-8, signs, 0, nd)
    assert used == 0  # no right-hand side (four before the chain rule)
    scale = np.maximum(np.abs(jf[:, im : im + 4]).max(axis=0, keepdims=True), 1e-300)
    assert np.max(np.abs(ja[:, im : im + 4] - jf[:, im : im + 4]) / scale) < 2e-5


@pytest.mark.parametrize("road", ["harmonic", "sampled"])
@pytest.mark.parametrize("wheel", [0.0, 0.05], ids=["contact", "lifted"])
def test_quarter_car_time_derivative_is_the_tires(road, wheel):
    # the quarter car's df/dt (system_derivatives: the road enters through the tire only) against a
    # central difference in time, over a harmonic road and a sampled one (a spline's second derivative);
    # with a valve area schedule the gas depends on time too (schedule_rate: the orifice flow is
    # proportional to its area), still without an evaluation
    from airspring.excitation import Sampled
    from airspring.physics.valves import OrificeValve

    model = reference(elements=[Spring(8e3)])
    tt = np.linspace(0.0, 0.2, 41)
    exc = Harmonic(2e-3, 7.0) if road == "harmonic" else Sampled(tt, 2e-3 * np.sin(40 * tt) + 1e-3 * np.cos(95 * tt))
    P, y, im = _moving_quarter_car(model, exc, wheel, 0.01)
    n, t, hist = len(y), 0.0523, np.zeros(P.nj + 1)
    scheduled = model.replace(
        valves=[
            OrificeValve(between=("upper", "lower"), area=4e-6, schedule=(np.array([0.0, 0.1]), np.array([4e-6, 1e-6])))
        ]
    )
    Ps = pack(scheduled, exc, **QUARTER)
    for m, PP in ((model, P), (scheduled, Ps)):
        _, fx, used = _derivatives(m, PP, y, hist, t, True)
        assert used == 0  # analytic: no evaluation
        d = 1e-6
        fp, fm = np.empty(n), np.empty(n)
        system_rhs(t + d, y, PP, hist, fp)
        system_rhs(t - d, y, PP, hist, fm)
        central = (fp - fm) / (2 * d)
        scale = max(np.abs(central).max(), 1e-300)
        assert np.max(np.abs(fx - central)) / scale < 1e-6
        if wheel > 0 and m is model:
            assert np.all(fx[: im + 3] == 0) and fx[im + 3] == 0  # lifted off: the road does not reach the wheel
        if m is scheduled:  # the closing valve's rate is a visible part of the gas rows
            assert np.max(np.abs(fx[:4] - _derivatives(model, P, y, hist, t, True)[1][:4])) > 0.1 * np.abs(fx[:4]).max()


@pytest.mark.parametrize("mode", ["prescribed", "mass"])
def test_time_derivative_through_the_compression(mode):
    # on the rig (z = u(t)) and the carried mass (z = u - x) the gas sees time through z and zdot:
    # df/dt = f_z udot + f_zdot uddot (compression_rate), against a central difference in time
    model = _rich_model()
    P = pack(model, Harmonic(2e-3, 3.0), **MODES[mode])
    y = _state(model, P, 0.03, dT=2.0)
    n, t = len(y), 0.03
    z, _ = _compression(P, y, t)
    hist = np.zeros(P.nj + 1)
    hist[-1] = z
    _, fx, used = _derivatives(model, P, y, hist, t, True)
    assert used == 0
    d = 1e-7
    fp, fm = np.empty(n), np.empty(n)
    system_rhs(t + d, y, P, hist, fp)
    system_rhs(t - d, y, P, hist, fm)
    central = (fp - fm) / (2 * d)
    assert np.max(np.abs(fx - central)) < 1e-6 * np.abs(central).max()


def test_mechanics_declares_both_chain_rule_entry_points():
    from types import SimpleNamespace

    from airspring.numerics.mechanics import _spec

    half = SimpleNamespace(
        NAME="half",
        CODE=9,
        STATES=(),
        FLOATS=(),
        DEFAULTS={},
        QUADRATURES=(),
        OUTPUTS=(),
        compression_gradient=lambda *a: (0.0, 0.0),
    )
    with pytest.raises(TypeError, match="compression_gradient and compression_rate"):
        _spec(half)
