"""Verification of the compiled engine (Rodas4 integrator, Newton-Broyden shooting) against scipy.

scipy's ``solve_ivp(method="Radau")`` integrates the *same* compiled right-hand side
(:func:`airspring.numerics.kernels.system_rhs`, wrapped in a Python function), so these tests
check the integrator and the periodic-steady-state solver, not the physics (the physics has
its own tests and an independent baseline in ``benchmarks/baseline.py``).

Numbers measured when this file was written (2-core box, docs/engine.md):

* (a) 3 cycles from rest, 2 mm / 3 Hz: final states agree to 1.5e-10 relative (masses,
  energies) and 1e-8 (work/heat quadratures).
* (b) the periodic state of ``characterize`` integrated once more by Radau: c_dyn to < 4e-8,
  W_d to < 4e-9 (work quadrature) and < 6e-8 (200-sample loop) at 0.1 / 3 / 50 Hz, 1 mm;
  Radau returns to the start state to < 1.1e-10 of the state scale.
* (c) error of the state after 4 cycles vs rtol: least-squares slope 0.82 ... 1.06 over
  rtol = 1e-5 ... 1e-10 (tolerance proportionality); steps grow like rtol^-(0.23 ... 0.41),
  i.e. the error falls like (steps)^-(2.6 ... 3.9) -- close to the order 4 of Rodas4 at 3 and
  50 Hz, lowered at 0.05 Hz where the orifice law's kinks (laminar branch, flow reversal)
  are crossed slowly.
* (d) a finely sampled sine (2000 samples per period, through a CSV file) reproduces the
  harmonic run to 3e-11 in the states (cubic-spline interpolation of ``Sampled``; 1e-8 with
  the earlier linear interpolation); 12 -> 48 samples per period gain ~400x.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from airspring.analysis.harmonic import characterize
from airspring.analysis.loops import loop_characteristics
from airspring.excitation import Harmonic, Sampled
from airspring.model import SolverOptions
from airspring.numerics.kernels import layout, n_outputs, pack, system_output, system_rhs
from airspring.numerics.solve import Stats, advance, rest_state, state_scales
from airspring.physics.elements import Jenkins, Masing, Maxwell
from helpers_models import reference

TIGHT = SolverOptions(rtol=1e-10, atol=1e-12, shooting_tol=1e-10)


def scipy_rhs(P, hist):
    """The compiled right-hand side as a ``fun(t, y)`` for scipy (Jenkins histories frozen)."""

    def fun(t, y):
        dydt = np.empty_like(y)
        system_rhs(t, y, P, hist, dydt)
        return dydt

    return fun


def radau(P, hist, y0, t1, scales, dense=False):
    sol = solve_ivp(
        scipy_rhs(P, hist), (0.0, t1), y0, method="Radau", rtol=1e-10, atol=1e-13 * scales, dense_output=dense
    )
    assert sol.status == 0, sol.message
    return sol


def outputs(P, hist, t, states):
    """:func:`system_output` rows at times ``t`` for states given column-wise (scipy's dense output)."""
    out = np.empty((len(t), n_outputs(P.n)))
    row = np.empty(out.shape[1])
    for k in range(len(t)):
        system_output(t[k], np.ascontiguousarray(states[:, k]), P, hist, row)
        out[k] = row
    return out


# -- (a) one integration from rest ------------------------------------------------------------------


@pytest.mark.parametrize(
    "elements", [(), (Maxwell(stiffness=(2e4, 1e4), relaxation_time=(0.01, 0.3)),)], ids=["gas", "gas+maxwell"]
)
def test_integration_from_rest_matches_scipy_radau(elements):
    model = reference(elements=elements)
    a, f, cycles = 2e-3, 3.0, 3
    exc = Harmonic(a, f)
    P = pack(model, exc)
    scales = state_scales(model, P)
    y0 = rest_state(model, P)
    hist = np.zeros(P.nj + 1)
    t1 = cycles / f
    y1, _, _ = advance(P, hist.copy(), y0, 0.0, t1, 1e-10, 1e-12 * scales, 1e-3 / f, 0.25 / f, exc.stops(0.0, t1))
    ref = radau(P, hist, y0, t1, scales).y[:, -1]
    lay = layout(P.n, P.nq)
    nd = lay["n_dynamic"]
    # the states really moved (the comparison is not of two copies of the rest state)
    assert np.max(np.abs(ref[: 2 * P.n] - y0[: 2 * P.n]) / y0[: 2 * P.n]) > 1e-3
    np.testing.assert_allclose(y1[:nd], ref[:nd], rtol=1e-7, atol=0.0)
    # quadratures: W_pV, Q_in, W_gas (+ W_elements with the Maxwell element); rtol relative to |value|
    for key in ("w_pv", "q_in", "w_gas", "w_elements"):
        assert y1[lay[key]] == pytest.approx(ref[lay[key]], rel=1e-7, abs=1e-9)


# -- (b) periodic steady state ----------------------------------------------------------------------


@pytest.mark.parametrize("frequency", [0.1, 3.0, 50.0])
def test_periodic_state_matches_scipy_radau(frequency):
    model = reference().replace(solver=TIGHT)
    a = 1e-3
    r = characterize(model, a, frequency)
    assert r.converged and r.protocol == "periodic"
    exc = Harmonic(a, frequency)
    P = pack(model, exc)
    lay = layout(P.n, P.nq)
    nd = lay["n_dynamic"]
    scales = state_scales(model, P)
    y0 = rest_state(model, P)
    y0[:nd] = r.state
    y0[nd:] = 0.0
    hist = np.zeros(P.nj + 1)
    T = exc.period
    sol = radau(P, hist, y0, T, scales, dense=True)
    # Radau's one-period map returns to the product's periodic state
    assert np.max(np.abs(sol.y[:nd, -1] - y0[:nd]) / scales[:nd]) < 1e-8
    n = len(r.time)
    t = np.arange(n) * T / n
    out = outputs(P, hist, t, sol.sol(t))
    loop = loop_characteristics(out[:, 0], out[:, 2], out[:, 1] * T, a)
    assert loop.cdyn == pytest.approx(r.cdyn, rel=1e-6)
    assert loop.wd == pytest.approx(r.wd_loop, rel=1e-6)  # same 200-sample definition
    assert sol.y[lay["w_gas"], -1] == pytest.approx(r.wd, rel=1e-6)  # the work quadrature over the period
    np.testing.assert_allclose(out[:, 2], r.force, rtol=0, atol=1e-6 * np.ptp(r.force))


# -- (c) convergence with the tolerance -------------------------------------------------------------


@pytest.mark.parametrize(
    "amplitude, frequency, friction",
    [(2e-3, 3.0, False), (1e-3, 50.0, False), (3e-3, 0.3, False), (1e-3, 0.05, False), (2e-3, 3.0, True)],
)
def test_error_is_proportional_to_rtol(amplitude, frequency, friction):
    """Global error after 4 cycles from rest vs rtol, against an rtol = 1e-13 run.

    A step-size controller that keeps the *local* error per step below rtol gives a global
    error proportional to rtol only on average: the accepted step sequence changes
    discretely with rtol and errors of different steps partly cancel, so a single pair
    (rtol, rtol/100) can gain anything from ~8x to ~200x. A least-squares slope over six
    decades is the robust statement. With the steps landing on the kinks of the valve law
    (flow reversal, laminar boundary) it lies at 1.03 ... 1.14, every error is below 0.092 rtol,
    and the error falls with the number of steps at an order 2.5 ... 5.0 (Rodas4 is order 4;
    the low end at 0.05 Hz). Without the landing the slopes were 0.90 ... 1.02, the errors up
    to 1.9 rtol (50 Hz, rtol 1e-5) and the orders 2.4 ... 4.2: a step across a kink has a
    local error of low order. With friction (a Jenkins element and a two-element Masing bellows,
    their slip onsets predicted and aimed at): errors 6.1e-8 ... 2.3e-13, within 0.006 rtol.
    """
    model = reference(elements=[Jenkins(3e5, 60.0), Masing((2e5, 1e5), (20.0, 40.0))] if friction else ())
    exc = Harmonic(amplitude, frequency)
    P = pack(model, exc)
    scales = state_scales(model, P)
    y0 = rest_state(model, P)
    nd = layout(P.n, P.nq)["n_dynamic"]
    t1 = 4.0 / frequency

    def run(rtol):
        st = Stats()
        y, _, _ = advance(
            P,
            np.zeros(P.nj + 1),
            y0,
            0.0,
            t1,
            rtol,
            1e-2 * rtol * scales,
            1e-3 / frequency,
            0.25 / frequency,
            exc.stops(0.0, t1),
            stats=st,
        )
        return y[:nd], st.accepted

    y_ref, _ = run(1e-13)
    rtols = 10.0 ** np.arange(-5, -11, -1)
    errs, steps = [], []
    for rtol in rtols:
        y, n = run(rtol)
        errs.append(np.max(np.abs(y - y_ref) / np.abs(y_ref)))
        steps.append(n)
    slope = np.polyfit(np.log10(rtols), np.log10(errs), 1)[0]
    order = -np.polyfit(np.log10(steps), np.log10(errs), 1)[0]
    assert slope > 0.9, (slope, errs)  # no floor over six decades
    assert all(e < 0.2 * r for e, r in zip(errs, rtols)), errs  # the tolerance is kept with margin
    assert order > 2.3, (order, steps, errs)
    assert errs[-1] < 1e-9
    assert errs[0] / errs[-1] > 1e3  # five decades of rtol buy at least three of accuracy


# -- (d) sampled excitation -------------------------------------------------------------------------


def test_finely_sampled_excitation_matches_harmonic(tmp_path):
    model = reference()
    a, f, cycles = 2e-3, 3.0, 3
    exc = Harmonic(a, f)
    P = pack(model, exc)
    scales = state_scales(model, P)
    y0 = rest_state(model, P)
    lay = layout(P.n, P.nq)
    nd = lay["n_dynamic"]
    t1 = cycles / f
    t_out = np.linspace(0.0, t1, 301)
    kw = dict(rtol=1e-10, atol=1e-12 * scales, h0=1e-3 / f, hmax=0.25 / f, t_out=t_out)
    y_h, out_h, _ = advance(P, np.zeros(1), y0, 0.0, t1, tstops=exc.stops(0.0, t1), **kw)

    def sampled(per_period):
        t = np.linspace(0.0, t1, per_period * cycles + 1)
        path = tmp_path / f"z_{per_period}.csv"  # a CSV record, as a user would give it
        np.savetxt(
            path, np.column_stack([t, a * np.sin(2 * np.pi * f * t)]), delimiter=",", header="time_s,z_m", fmt="%.17g"
        )
        data = np.loadtxt(path, delimiter=",")
        s = Sampled(data[:, 0], data[:, 1])
        Ps = pack(model, s)
        y, out, _ = advance(Ps, np.zeros(1), y0, 0.0, t1, tstops=s.stops(0.0, t1), **kw)
        return np.max(np.abs(y[:nd] - y_h[:nd]) / np.abs(y_h[:nd])), y, out

    e_fine, y_s, out_s = sampled(2000)
    assert e_fine < 1e-7
    assert y_s[lay["w_gas"]] == pytest.approx(y_h[lay["w_gas"]], rel=1e-5)
    assert np.max(np.abs(out_s[:, 2] - out_h[:, 2])) < 2e-6 * np.ptp(out_h[:, 2])
    # the interpolation converges: 4x the samples gain > 8x (a linear interpolant gives 16x,
    # the cubic spline of Sampled ~400x: 1.7e-6 -> 4e-9 from 12 to 48 samples per period)
    e12, _, _ = sampled(12)
    e48, _, _ = sampled(48)
    assert e12 / e48 > 8.0, (e12, e48)
