"""The analytic Jacobian of the kernels against forward differences, in every flow regime."""
import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics.kernels import MASS_ON_BASE, QUARTER_CAR, fd_jacobian_columns, jacobian_signs, pack, system_jacobian, system_rhs
from airspring.numerics.solve import rest_state, state_scales
from airspring.physics.elements import Maxwell, Spring
from airspring.physics.valves import LinearValve, PressureLimitingValve

from helpers_models import reference


def _state(model, P, dp_ratio, dT=0.0):
    """A state with chamber 1 at p0 * (1 + dp_ratio) and T0 + dT (chamber 2 at p0, T0), Maxwell forces non-zero."""
    y = rest_state(model, P)
    n = P.n
    y[0] *= (1 + dp_ratio) * 293.15 / (293.15 + dT)   # mass for the pressure at the higher temperature
    y[n] *= (1 + dp_ratio)
    lay = P.layout
    y[lay["maxwell"]] = np.linspace(5.0, -3.0, P.nq) if P.nq else y[lay["maxwell"]]
    return y


VALVES = {"orifice": None,
          "linear": LinearValve(between=("upper", "lower"), conductance=3e-9),
          "limiting": PressureLimitingValve(between=("upper", "lower"), opening_pressure=2e3, area_resilience=2e-11,
                                            max_area=5e-6, leak_area=1e-7)}


@pytest.mark.parametrize("valve", list(VALVES))
@pytest.mark.parametrize("dp_ratio", [-0.6, -0.2, -2e-4, 1e-4, 0.05, 0.9], ids=lambda x: f"dp{x}")
@pytest.mark.parametrize("mode", ["prescribed", "mass", "quarter_car"])
def test_analytic_jacobian_matches_finite_differences(valve, dp_ratio, mode):
    # dp_ratio covers reverse and forward choked (|dp| > 47 %), subsonic and laminar (|dp| < 0.1 %) flow
    model = reference(valve=VALVES[valve], elements=[Spring(8e3), Maxwell((6e3, 2e3), (0.002, 0.2))])
    kw = {"prescribed": {}, "mass": {"mode": MASS_ON_BASE, "mass": 600.0, "weight": 6400.0},
          "quarter_car": {"mode": QUARTER_CAR, "body_mass": 600.0, "wheel_mass": 55.0, "tire_stiffness": 2.8e5,
                          "tire_damping": 200.0}}[mode]
    P = pack(model, Harmonic(2e-3, 3.0), **kw)
    y = _state(model, P, dp_ratio, dT=4.0)
    n = len(y)
    nd = P.layout["n_dynamic"]
    hist = np.zeros(P.nj + 1)
    atol = 1e-10 * state_scales(model, P)
    signs = np.ones(n)
    t = 0.03
    jacobian_signs(t, y, P, signs)
    f0 = np.empty(n)
    system_rhs(t, y, P, hist, f0)
    ja, jf = np.zeros((n, n)), np.zeros((n, n))
    system_jacobian(t, y, P, hist, f0, ja, np.empty(n), np.empty(n), atol, 1e-8, signs)
    fd_jacobian_columns(t, y, P, hist, f0, jf, np.empty(n), np.empty(n), atol, 1e-8, signs, 0, nd)
    # forward differences with step 1.5e-8 relative: error ~1e-7 of the column scale
    scale = np.maximum(np.abs(jf[:, :nd]).max(axis=0, keepdims=True), 1e-300)
    assert np.max(np.abs(ja[:, :nd] - jf[:, :nd]) / scale) < 2e-5


#: the quarter car of the two tests below: the reference tire with damping
QUARTER = dict(mode=QUARTER_CAR, body_mass=600.0, wheel_mass=55.0, tire_stiffness=2.8e5, tire_damping=900.0)


def _moving_quarter_car(model, exc, wheel, dp_ratio, dT=0.0):
    """Packed quarter car and a state with the body and wheel moving, the wheel ``wheel`` [m] above its rest."""
    P = pack(model, exc, **QUARTER)
    y = _state(model, P, dp_ratio, dT)
    im = P.layout["mechanics"].start
    y[im:im + 4] = [1e-3, -0.05, wheel + 2e-3, 0.12]
    return P, y, im


@pytest.mark.parametrize("wheel, label", [(0.0, "in contact"), (0.05, "lifted off")])
def test_quarter_car_wheel_columns_from_the_body_columns(wheel, label):
    # the wheel's columns are derived (complete_jacobian: the LFD sees z and zdot only, plus the tire); against
    # forward differences of every column, with the body and wheel moving, tire damping, in contact and with
    # the wheel 50 mm above the road (F_t = 0: no tire terms, but W_tire still depends on v_w through F_t = 0)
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
    assert used == 2                                      # two right-hand sides, not four
    scale = np.maximum(np.abs(jf[:, im:im + 4]).max(axis=0, keepdims=True), 1e-300)
    assert np.max(np.abs(ja[:, im:im + 4] - jf[:, im:im + 4]) / scale) < 2e-5


@pytest.mark.parametrize("road", ["harmonic", "sampled"])
@pytest.mark.parametrize("wheel", [0.0, 0.05], ids=["contact", "lifted"])
def test_quarter_car_time_derivative_is_the_tires(road, wheel):
    # the quarter car's df/dt (system_time_partial: the road enters through the tire only) against a
    # central difference in time, over a harmonic road and a sampled one (a spline's second derivative);
    # with a valve area schedule the gas depends on time too and the difference is used (one evaluation)
    from airspring.excitation import Sampled
    from airspring.numerics.kernels import system_time_partial
    model = reference(elements=[Spring(8e3)])
    tt = np.linspace(0.0, 0.2, 41)
    exc = Harmonic(2e-3, 7.0) if road == "harmonic" else Sampled(tt, 2e-3 * np.sin(40 * tt) + 1e-3 * np.cos(95 * tt))
    P, y, im = _moving_quarter_car(model, exc, wheel, 0.01)
    n, t, hist = len(y), 0.0523, np.zeros(P.nj + 1)
    f0, fx = np.empty(n), np.empty(n)
    system_rhs(t, y, P, hist, f0)
    assert system_time_partial(t, y, P, hist, f0, fx, np.empty(n), 1e-7) == 0     # analytic: no evaluation
    d = 1e-6
    fp, fm = np.empty(n), np.empty(n)
    system_rhs(t + d, y, P, hist, fp)
    system_rhs(t - d, y, P, hist, fm)
    central = (fp - fm) / (2 * d)
    scale = max(np.abs(central).max(), 1e-300)
    assert np.max(np.abs(fx - central)) / scale < 1e-6
    if wheel > 0:
        assert np.all(fx[:im + 3] == 0) and fx[im + 3] == 0          # lifted off: the road does not reach the wheel
    from airspring.physics.valves import OrificeValve
    scheduled = model.replace(valves=[OrificeValve(between=("upper", "lower"), area=4e-6,
                                                   schedule=(np.array([0.0, 1.0]), np.array([4e-6, 2e-6])))])
    Ps = pack(scheduled, exc, **QUARTER)
    system_rhs(t, y, Ps, hist, f0)
    assert system_time_partial(t, y, Ps, hist, f0, fx, np.empty(n), 1e-7) == 1
