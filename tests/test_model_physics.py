"""Physical invariants and closed forms of the simulated LFD (docs/model.md; paper eqs. (1)-(6), (7)-(18))."""

import math

import numpy as np
import pytest

from airspring.analysis.harmonic import characterize
from airspring.excitation import Harmonic
from airspring.model import SolverOptions
from airspring.numerics.kernels import layout, pack
from airspring.numerics.solve import advance, rest_state, state_scales
from helpers_models import KAPPA, T0, c0_closed, cinf_closed, linear_reference, reference

TIGHT = SolverOptions(rtol=1e-10, atol=1e-12, shooting_tol=1e-11)


def _run_from_rest(model, amplitude, frequency, cycles, rtol=1e-9):
    exc = Harmonic(amplitude, frequency)
    P = pack(model, exc)
    y0 = rest_state(model, P)
    atol = 1e-11 * state_scales(model, P)
    T = cycles / frequency
    hist = np.zeros(P.nj + 1)
    y1, _, _ = advance(P, hist, y0, 0.0, T, rtol, atol, 1e-3 / frequency, 0.25 / frequency, exc.stops(0, T))
    return P, y0, y1


def test_mass_is_conserved_to_round_off():
    model = reference()
    P, y0, y1 = _run_from_rest(model, 3e-3, 5.0, cycles=4)
    lay = layout(P.n, P.nq)
    m0, m1 = y0[lay["mass"]].sum(), y1[lay["mass"]].sum()
    # (m, U) states: Rodas preserves the linear invariant exactly in exact arithmetic; what is left is
    # the round-off of ~2000 steps (each ~1e-16 relative)
    assert abs(m1 - m0) / m0 < 1e-12
    # and mass did move between the chambers (the test is not vacuous)
    assert abs(y1[0] - y0[0]) / y0[0] > 1e-4


def test_first_law_closes_over_cycles():
    # work of the gas force = change of internal energy + heat given to the wall
    model = reference(h=20.0)
    P, y0, y1 = _run_from_rest(model, 2e-3, 3.0, cycles=3)
    lay = layout(P.n, P.nq)
    work_in = y1[lay["w_gas"]]  # integral of F_gas dz over the cycles (eq. (17))
    du = y1[lay["energy"]].sum() - y0[lay["energy"]].sum()
    heat_out = -y1[lay["q_in"]]
    assert work_in > 0 and heat_out > 0
    assert abs(work_in - (du + heat_out)) / work_in < 1e-6


def test_loop_integral_equals_work_quadrature():
    r = characterize(reference(), 2e-3, 2.0)
    # periodic trapezoid of F zdot over 200 samples vs the integrator's quadrature of the same power
    assert r.wd_loop == pytest.approx(r.wd, rel=1e-6)


def test_wd_equals_first_harmonic_work():
    # W_d = pi zhat F1 sin(delta): only the first harmonic of F does work (docs/model.md, section 7)
    r = characterize(reference(), 3e-3, 2.0)
    n = len(r.force)
    f1 = abs(2.0 / n * np.sum(r.force * np.exp(-2j * np.pi * np.arange(n) / n)))
    assert r.wd == pytest.approx(math.pi * 3e-3 * f1 * math.sin(r.loss_angle), rel=1e-6)


def zener(f, f0=1.0):
    c0, ci = c0_closed(), cinf_closed()
    wt = f / f0
    return c0 + (ci - c0) * 1j * wt / (1 + 1j * wt)


@pytest.mark.parametrize("ratio", [0.01, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0])
def test_linear_valve_matches_zener(ratio):
    # Linear valve, adiabatic, 0.1 mm (Delta V / V = 1.3e-3, nonlinear corrections ~ 1e-6):
    # c_dyn = |K|, W_d = pi a^2 Im K to 0.2 % (docs/model.md, section 9).
    a, f0 = 1e-4, 1.0
    model = linear_reference(f0=f0, h=0.0, solver=TIGHT)
    r = characterize(model, a, ratio * f0, protocol="fixed_energy")  # adiabatic: the cycle at the energy at rest
    K = zener(ratio * f0, f0)
    assert r.converged
    assert r.cdyn == pytest.approx(abs(K), rel=2e-3)
    assert r.wd == pytest.approx(math.pi * a * a * K.imag, rel=2e-3)
    assert r.loss_angle == pytest.approx(np.angle(K), rel=2e-3)


@pytest.mark.parametrize(
    "make", [lambda: linear_reference(f0=1.0, h=0.0), lambda: reference(h=0.0)], ids=["linear", "orifice"]
)
def test_open_and_closed_valve_limits(make):
    # f << f0: one soft spring, c0 (1); f >> f0: two parallel springs, c_inf (5); within 0.5 %
    model = make()
    slow = characterize(model, 1e-3, 1e-3, protocol="fixed_energy")  # adiabatic: no periodic state,
    fast = characterize(model, 1e-3, 1e3, protocol="fixed_energy")  # the cycle at the energy at rest
    assert slow.cdyn == pytest.approx(c0_closed(), rel=5e-3)
    assert fast.cdyn == pytest.approx(cinf_closed(), rel=5e-3)


def test_very_slow_excitation_with_heat_transfer_is_isothermal():
    # Thermal time constant m c_v/(h A_W) ~ 7 s; at 1e-4 Hz the gas is isothermal: c -> c0/kappa
    r = characterize(reference(h=20.0), 1e-3, 1e-4)
    assert r.cdyn == pytest.approx(c0_closed() / KAPPA, rel=5e-3)
    assert np.allclose(r.mean_temperature, T0, atol=0.01)


def test_self_heating_reaches_a_thermal_balance_at_high_frequency():
    # At 10 Hz the dissipation (0.39 J per cycle, ~3.9 W) balances h A_W (T - T_a) over both walls:
    # T_mean - T_a ~ 3.9 / (20 * 0.16) ~ 1.2 K. Cycle-to-cycle stepping from rest is far from it after 20 cycles.
    model = reference(h=20.0)
    pss = characterize(model, 1e-3, 10.0)
    rig = characterize(model, 1e-3, 10.0, protocol="cycles", cycles=20)
    power = pss.wd * 10.0
    dT = power / (20.0 * 0.16)
    assert pss.mean_temperature.mean() - T0 == pytest.approx(dT, rel=0.05)
    assert rig.mean_temperature.mean() - T0 < 0.5 * dT
    assert pss.cdyn > rig.cdyn  # warmer gas is stiffer


def test_position_dependent_area_volume_is_exact_integral():
    from airspring.physics.geometry import AreaTable

    t = AreaTable(np.array([-0.04, 0.0, 0.04]), np.array([0.0108, 0.0110, 0.0112]))
    # integral of 0.0110 + 0.005 z from 0 to z = 0.011 z + 0.0025 z^2
    for z in (-0.03, 0.01, 0.04, 0.05):
        zz = min(z, 0.04)
        exact = 0.011 * zz + 0.0025 * zz * zz + (0.0112 * (z - 0.04) if z > 0.04 else 0.0)
        assert t.integral(z) == pytest.approx(exact, rel=1e-12)
