"""The variational equation carried by the integrator: the Jacobian of the shooting (numerics/shooting.py).

Every period integration can carry :math:`\\dot M = J M` (one step of the two-stage L-stable SDIRK
stability function per integrator step, ``linalg.propagate_variational``), so the one-period map
comes with its Jacobian. Checked here: the step is that rational function of :math:`hJ` exactly,
the function is second order and L-stable, the accumulated monodromy matrix converges to the
central-difference Jacobian of tightly integrated periods as the steps shrink, and it conserves the
total mass exactly as the flow does.
"""

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics.kernels import pack
from airspring.numerics.linalg import VARIATIONAL_GAMMA, propagate_variational
from airspring.numerics.solve import advance, rest_state, state_scales
from airspring.vehicle.dynamics import _rest, load_quarter_car
from helpers_models import reference


def _r_closed_form(hj):
    g, eye = VARIATIONAL_GAMMA, np.eye(len(hj))
    a = np.linalg.inv(eye - g * hj)
    return a @ a @ (eye + (1 - 2 * g) * hj)


def test_one_step_is_the_sdirk2_stability_function_of_hj():
    # the leading m x m block of a larger Jacobian (the quadrature rows/columns are not used)
    rng = np.random.default_rng(3)
    m, n, h = 6, 9, 1e-3
    jac = rng.normal(scale=300.0, size=(n, n))
    mono0 = rng.normal(size=(m, m))
    mono = mono0.copy()
    ok = propagate_variational(jac, h, mono, np.empty((m, m)), np.empty(m, dtype=np.int64), np.empty((m, m)))
    assert ok
    np.testing.assert_allclose(mono, _r_closed_form(h * jac[:m, :m]) @ mono0, rtol=0, atol=1e-12 * np.abs(mono).max())


def test_the_step_is_second_order_and_l_stable():
    def r(z):
        return _r_closed_form(np.array([[z]]))[0, 0]

    # local error C z^3: halving z divides it by 8 (to 2 %)
    e1, e2 = abs(r(-0.02) - np.exp(-0.02)), abs(r(-0.01) - np.exp(-0.01))
    assert e1 / e2 == pytest.approx(8.0, rel=0.02)
    # a lightly damped mode (z = i omega h) keeps its amplitude to O((omega h)^4): 1 - |R| = 0.0037 y^4
    y = 0.035
    lam = np.linalg.eigvals(_r_closed_form(np.array([[0.0, y], [-y, 0.0]])))
    assert 1 - np.abs(lam).max() == pytest.approx(0.0037 * y**4, rel=0.05)
    # a stiff mode (the laminar region of a valve) is damped, not reflected as by the trapezoidal rule
    assert abs(r(-1e8)) < 1e-7


def _monodromy_error(P, y0, hist, exc, scales, rtol):
    """Largest entry of (variational - central-difference Jacobian), scaled variables, over the largest entry."""
    nd, T, stops = P.layout["n_dynamic"], exc.period, exc.stops(0.0, exc.period)
    mono = np.eye(nd)
    advance(P, hist.copy(), y0, 0.0, T, rtol, 1e-2 * rtol * scales, T / 50, T / 4, stops, mono=mono)
    fd = np.empty((nd, nd))
    for j in range(nd):
        d = 1e-5 * scales[j]
        ends = []
        for sign in (1, -1):
            y = y0.copy()
            y[j] += sign * d
            ends.append(advance(P, hist.copy(), y, 0.0, T, 1e-12, 1e-14 * scales, T / 50, T / 4, stops)[0][:nd])
        fd[:, j] = (ends[0] - ends[1]) / (2 * d)
    s = scales[:nd]
    ms, fs = mono * s[None, :] / s[:, None], fd * s[None, :] / s[:, None]
    return np.abs(ms - fs).max() / np.abs(fs).max(), mono


@pytest.fixture(scope="module")
def car_period():
    car = load_quarter_car(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml")
    exc = Harmonic(1e-3, 5.0)
    P = car.pack(exc)
    z = car.equilibrium_compression
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = z
    return P, _rest(car, P, z), hist, exc, state_scales(car.lfd, P, 1e-3)


@pytest.fixture(scope="module")
def rig_period():
    model = reference()
    exc = Harmonic(2e-3, 2.0)
    P = pack(model, exc)
    return P, rest_state(model, P), np.zeros(P.nj + 1), exc, state_scales(model, P, 2e-3)


@pytest.mark.parametrize("case, at_1e8", [("car_period", 3e-3), ("rig_period", 5e-4)])
def test_monodromy_converges_to_the_finite_difference_jacobian(case, at_1e8, request):
    # one period from rest (5 Hz, 1 mm road under the reference quarter car; 2 Hz, 2 mm on the rig).
    # The Jacobian is frozen over each step, so the error is first order in the step: measured 1.8e-3 (car)
    # and 2.4e-4 (rig) at rtol 1e-8, 3.5x and 3x smaller at 1e-10 (10^(2/4) ~ 3 times more steps)
    P, y0, hist, exc, sc = request.getfixturevalue(case)
    e8, mono = _monodromy_error(P, y0, hist, exc, sc, 1e-8)
    e10, _ = _monodromy_error(P, y0, hist, exc, sc, 1e-10)
    assert e8 < at_1e8
    assert e10 < e8 / 2.5
    # the total mass is conserved by the flow, and by its linearization exactly: sum_i dm_i(T)/dx_j = [j is a mass]
    n = P.n
    np.testing.assert_allclose(mono[:n].sum(axis=0), (np.arange(len(mono)) < n).astype(float), rtol=0, atol=1e-10)


def test_floquet_multipliers_in_the_linear_limit_are_exp_of_the_eigenvalues_times_t():
    # 0.01 mm road at 5 Hz under the reference quarter car: the periodic state is the static
    # equilibrium plus a small oscillation, so its multipliers are exp(lambda T) of the system
    # Jacobian at rest (the mass-conservation eigenvalue 0 left out, as floquet_multipliers leaves
    # out the multiplier 1). Moduli agree to 1.9e-3 (measured; the variational Jacobian is first order
    # in the step, 1.8e-3 of its largest entry, test above); the thermal pair splits under excitation
    from dataclasses import replace

    from airspring.numerics.kernels import jacobian_signs, system_jacobian, system_rhs
    from airspring.numerics.shooting import floquet_multipliers, periodic_steady_state
    from airspring.vehicle.dynamics import _Origin

    car = load_quarter_car(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml")
    a, f = 1e-5, 5.0
    exc = Harmonic(a, f)
    P = car.pack(exc)
    opts = replace(car.lfd.solver, shooting_tol=1e-8)
    sc = state_scales(car.lfd, P, a)
    z = car.equilibrium_compression
    y_rest = _rest(car, P, z)
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = z
    T = exc.period
    sh = periodic_steady_state(
        P,
        hist,
        y_rest,
        T,
        exc.stops(0.0, T),
        sc,
        opts,
        np.arange(64) * T / 64,
        origin=_Origin(z, P.layout["mechanics"].start),
    )
    assert sh.converged
    mu = floquet_multipliers(sh.jacobian, P.n)
    n, nd = len(y_rest), P.layout["n_dynamic"]
    jac, f0, sgn = np.zeros((n, n)), np.empty(n), np.ones(n)
    system_rhs(0.0, y_rest, P, hist, f0)
    jacobian_signs(0.0, y_rest, P, sgn)
    system_jacobian(0.0, y_rest, P, hist, f0, jac, np.empty(n), np.empty(n), opts.atol * sc, opts.rtol, sgn)
    lam = np.linalg.eigvals(jac[:nd, :nd])
    lam = lam[np.argsort(np.abs(lam))][1:]
    assert len(mu) == nd - 1
    np.testing.assert_allclose(np.sort(np.abs(mu)), np.sort(np.abs(np.exp(lam * T))), rtol=0, atol=5e-3)
    assert np.abs(mu).max() < 1  # stable: the car settles into it
